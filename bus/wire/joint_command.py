"""JointCommand: the arm's joint targets from the solver (key ``robot/command``)."""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

import numpy as np

from bus.wire.codec import (
    HEADER, MAGIC, U64_MAX, PayloadType, check_length, check_u64, checked_instance, number, pack_header, read_only, unpack_header,
    vector, whole,
)

VERSION = 1
N_JOINTS = 7
_BODY = struct.Struct("<7dd")  # q (7), gripper
SIZE = HEADER.size + _BODY.size
"""Encoded size: 84 bytes."""
_WHOLE = whole(_BODY)


@dataclass(frozen=True, eq=False)
class JointCommand:
    """Target joint positions of the 7-DOF arm and the gripper closure.

    The Hubo bridge clamps the target to the joint limits and the joint speed limits before use and
    reports that in :class:`bus.wire.JointState` (``clipped``).
    """

    seq: int
    """Sequence number of the solver (u64)."""
    t_ns: int
    """Source timestamp: when the solver produced the command, ns since the Unix epoch (u64)."""
    q: np.ndarray
    """Joint targets (rad), shape (7,), finite, in the order of ``solver.robot.ARM_JOINTS``."""
    gripper: float = 0.0
    """Gripper closure in [0, 1]: 0 open, 1 closed (dimensionless)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "seq", check_u64("JointCommand.seq", self.seq))
        object.__setattr__(self, "t_ns", check_u64("JointCommand.t_ns", self.t_ns))
        object.__setattr__(self, "q", vector("JointCommand.q", self.q, (N_JOINTS,)))
        object.__setattr__(self, "gripper", number("JointCommand.gripper", self.gripper, 0.0, 1.0))

    def to_bytes(self) -> bytes:
        """The 84-byte wire form."""
        return pack_header(PayloadType.JOINT_COMMAND, VERSION, self.seq, self.t_ns) + _BODY.pack(*self.q, self.gripper)

    @staticmethod
    def encode(seq: int, t_ns: int, q: np.ndarray, gripper: float) -> bytes:
        """The wire form of ``JointCommand(seq, t_ns, q, gripper)`` without building one (the solver's
        hot path: ~4 us instead of ~20 us); the same checks, the same errors."""
        values = q.tolist() if isinstance(q, np.ndarray) and q.shape == (N_JOINTS,) else None
        if (values is None or not isinstance(gripper, (int, float)) or type(seq) is not int or type(t_ns) is not int or not 0 <= seq <= U64_MAX
                or not 0 <= t_ns <= U64_MAX or not all(map(math.isfinite, values)) or not 0.0 <= gripper <= 1.0):
            return JointCommand(seq=seq, t_ns=t_ns, q=q, gripper=gripper).to_bytes()  # raises the WireError
        return pack_header(PayloadType.JOINT_COMMAND, VERSION, seq, t_ns) + _BODY.pack(*values, float(gripper))

    @classmethod
    def from_bytes(cls, data) -> "JointCommand":
        """Decode and validate; raises :class:`bus.errors.WireError` naming the problem."""
        if type(data) is bytes and len(data) == SIZE:
            # Every command is decoded by the Hubo bridge (and whoever watches): a well-formed one in
            # one pass; anything else, and every error message, takes the checked path below.
            magic, kind, version, seq, t_ns, *q, gripper = _WHOLE.unpack(data)
            if (magic == MAGIC and kind == PayloadType.JOINT_COMMAND and version == VERSION and all(map(math.isfinite, q))
                    and 0.0 <= gripper <= 1.0):
                return checked_instance(cls, seq=seq, t_ns=t_ns, q=read_only(q), gripper=gripper)
        seq, t_ns = unpack_header(data, PayloadType.JOINT_COMMAND, VERSION, "JointCommand")
        check_length(data, SIZE, "JointCommand")
        *q, gripper = _BODY.unpack_from(data, HEADER.size)
        return cls(seq=seq, t_ns=t_ns, q=q, gripper=gripper)
