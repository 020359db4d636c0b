"""JointCommand: the arm's joint targets from the solver (key ``robot/command``)."""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

import numpy as np

from bus.errors import WireError
from bus.wire.codec import (
    HEADER, MAGIC, U64_MAX, PayloadType, check_length, check_u64, checked_instance, number, pack_header, read_only, unpack_header,
    vector, whole,
)

VERSION = 1
N_JOINTS = 7
"""Joints of the default arm (the DRC-Hubo+); a command carries one of :data:`JOINT_COUNTS`."""
JOINT_COUNTS = (6, 7)
"""Arm sizes the wire carries; the payload's length says which (q is n doubles, then the gripper)."""
_BODIES = {n: struct.Struct(f"<{n}dd") for n in JOINT_COUNTS}  # q (n), gripper
_BODY = _BODIES[N_JOINTS]
SIZE = HEADER.size + _BODY.size
"""Encoded size of a 7-joint command: 84 bytes (a 6-joint one: 76)."""
_SIZES = {HEADER.size + body.size: n for n, body in _BODIES.items()}
_WHOLES = {n: whole(body) for n, body in _BODIES.items()}
_WHOLE = _WHOLES[N_JOINTS]


@dataclass(frozen=True, eq=False)
class JointCommand:
    """Target joint positions of the arm (6 or 7 joints; the DRC-Hubo+'s 7 by default) and the gripper closure.

    The Hubo bridge clamps the target to the joint limits and the joint speed limits before use and
    reports that in :class:`bus.wire.JointState` (``clipped``).
    """

    seq: int
    """Sequence number of the solver (u64)."""
    t_ns: int
    """Source timestamp: when the solver produced the command, ns since the Unix epoch (u64)."""
    q: np.ndarray
    """Joint targets (rad), shape (n,) with n in :data:`JOINT_COUNTS`, finite, in the arm's chain order
    (``solver.robot.load_arm_model().joint_names``; the Hubo's ``ARM_JOINTS``)."""
    gripper: float = 0.0
    """Gripper closure in [0, 1]: 0 open, 1 closed (dimensionless)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "seq", check_u64("JointCommand.seq", self.seq))
        object.__setattr__(self, "t_ns", check_u64("JointCommand.t_ns", self.t_ns))
        q = self.q
        n = len(q) if isinstance(q, (tuple, list, np.ndarray)) and len(q) in JOINT_COUNTS else N_JOINTS
        object.__setattr__(self, "q", vector("JointCommand.q", q, (n,)))
        object.__setattr__(self, "gripper", number("JointCommand.gripper", self.gripper, 0.0, 1.0))

    def to_bytes(self) -> bytes:
        """The wire form (84 bytes for 7 joints, 76 for 6)."""
        return pack_header(PayloadType.JOINT_COMMAND, VERSION, self.seq, self.t_ns) + _BODIES[len(self.q)].pack(*self.q, self.gripper)

    @staticmethod
    def encode(seq: int, t_ns: int, q: np.ndarray, gripper: float) -> bytes:
        """The wire form of ``JointCommand(seq, t_ns, q, gripper)`` without building one (the solver's
        hot path: ~4 us instead of ~20 us); the same checks, the same errors."""
        values = q.tolist() if isinstance(q, np.ndarray) and q.ndim == 1 and q.shape[0] in _BODIES else None
        if (values is None or not isinstance(gripper, (int, float)) or type(seq) is not int or type(t_ns) is not int or not 0 <= seq <= U64_MAX
                or not 0 <= t_ns <= U64_MAX or not all(map(math.isfinite, values)) or not 0.0 <= gripper <= 1.0):
            return JointCommand(seq=seq, t_ns=t_ns, q=q, gripper=gripper).to_bytes()  # raises the WireError
        return pack_header(PayloadType.JOINT_COMMAND, VERSION, seq, t_ns) + _BODIES[len(values)].pack(*values, float(gripper))

    @classmethod
    def from_bytes(cls, data) -> "JointCommand":
        """Decode and validate; raises :class:`bus.errors.WireError` naming the problem."""
        n = _SIZES.get(len(data)) if type(data) is bytes else None
        if n is not None:
            # Every command is decoded by the Hubo bridge (and whoever watches): a well-formed one in
            # one pass; anything else, and every error message, takes the checked path below.
            magic, kind, version, seq, t_ns, *q, gripper = _WHOLES[n].unpack(data)
            if (magic == MAGIC and kind == PayloadType.JOINT_COMMAND and version == VERSION and all(map(math.isfinite, q))
                    and 0.0 <= gripper <= 1.0):
                return checked_instance(cls, seq=seq, t_ns=t_ns, q=read_only(q), gripper=gripper)
        seq, t_ns = unpack_header(data, PayloadType.JOINT_COMMAND, VERSION, "JointCommand")
        n = _SIZES.get(len(data))
        if n is None:
            sizes = " or ".join(f"{size} ({count} joints)" for size, count in sorted(_SIZES.items()))
            raise WireError(f"JointCommand: payload is {len(data)} bytes; version layout needs exactly {sizes}")
        *q, gripper = _BODIES[n].unpack_from(data, HEADER.size)
        return cls(seq=seq, t_ns=t_ns, q=q, gripper=gripper)
