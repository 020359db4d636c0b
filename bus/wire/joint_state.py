"""JointState: the arm's measured state from the Hubo bridge (key ``robot/state``)."""

from __future__ import annotations

import enum
import struct
from dataclasses import dataclass

import numpy as np

from bus.errors import WireError
from bus.wire.codec import HEADER, PayloadType, check_length, check_u64, number, pack_header, unpack_header, vector

VERSION = 1
N_JOINTS = 7
"""Joints of the default arm (the DRC-Hubo+); a state carries one of :data:`JOINT_COUNTS`."""
JOINT_COUNTS = (6, 7)
"""Arm sizes the wire carries; the payload's length says which."""
_BODIES = {n: struct.Struct(f"<{n}d{n}ddBBQ") for n in JOINT_COUNTS}  # q (n), dq (n), gripper, flags, hold reason, command seq
_BODY = _BODIES[N_JOINTS]
SIZE = HEADER.size + _BODY.size
"""Encoded size of a 7-joint state: 150 bytes (a 6-joint one: 134)."""
_SIZES = {HEADER.size + body.size: n for n, body in _BODIES.items()}
_HELD = 1
_CLIPPED = 2


class HoldReason(enum.IntEnum):
    """Why the bridge holds the arm still (0 = not holding)."""

    NONE = 0
    """Following commands."""
    NO_COMMAND = 1
    """No valid command received since the bridge started."""
    WATCHDOG = 2
    """The last valid command is older than the watchdog timeout (0.1 s by default)."""
    INVALID_COMMAND = 3
    """The last command received was rejected (malformed, NaN/inf, wrong size): held until a valid one."""
    ESTOP = 4
    """Emergency stop on ``trial/control``: latched until a ``reset``."""
    DEVICE_ERROR = 5
    """The device (real controller link) failed; the bridge keeps retrying."""


@dataclass(frozen=True, eq=False)
class JointState:
    """Measured arm state, with what the bridge's safety layer did to the last command."""

    seq: int
    """Sequence number of the bridge (u64)."""
    t_ns: int
    """Source timestamp: when the state was measured, ns since the Unix epoch (u64)."""
    q: np.ndarray
    """Measured joint positions (rad), shape (n,), n in :data:`JOINT_COUNTS` (the arm's chain order)."""
    dq: np.ndarray
    """Measured joint velocities (rad/s), shape (n,) like ``q``."""
    gripper: float = 0.0
    """Measured gripper closure in [0, 1] (0 open, 1 closed)."""
    held: bool = False
    """True while the bridge holds the arm instead of following commands (see ``hold_reason``)."""
    clipped: bool = False
    """True when the target sent this tick was changed by the position or velocity limits."""
    hold_reason: HoldReason = HoldReason.NONE
    """Why it holds; NONE exactly when ``held`` is False."""
    command_seq: int = 0
    """``seq`` of the last valid command applied (0 before the first)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "seq", check_u64("JointState.seq", self.seq))
        object.__setattr__(self, "t_ns", check_u64("JointState.t_ns", self.t_ns))
        object.__setattr__(self, "command_seq", check_u64("JointState.command_seq", self.command_seq))
        q = self.q
        n = len(q) if isinstance(q, (tuple, list, np.ndarray)) and len(q) in JOINT_COUNTS else N_JOINTS
        object.__setattr__(self, "q", vector("JointState.q", q, (n,)))
        object.__setattr__(self, "dq", vector("JointState.dq", self.dq, (n,)))
        object.__setattr__(self, "gripper", number("JointState.gripper", self.gripper, 0.0, 1.0))
        try:
            reason = HoldReason(self.hold_reason)
        except ValueError:
            known = ", ".join(f"{r.value} ({r.name})" for r in HoldReason)
            raise WireError(f"JointState.hold_reason {self.hold_reason!r} is unknown; known: {known}") from None
        object.__setattr__(self, "hold_reason", reason)
        object.__setattr__(self, "held", bool(self.held))
        object.__setattr__(self, "clipped", bool(self.clipped))
        if self.held != (reason != HoldReason.NONE):
            raise WireError(f"JointState: held={self.held} contradicts hold_reason={reason.name}")

    def to_bytes(self) -> bytes:
        """The wire form (150 bytes for 7 joints, 134 for 6)."""
        flags = (_HELD if self.held else 0) | (_CLIPPED if self.clipped else 0)
        body = _BODIES[len(self.q)].pack(*self.q, *self.dq, self.gripper, flags, int(self.hold_reason), self.command_seq)
        return pack_header(PayloadType.JOINT_STATE, VERSION, self.seq, self.t_ns) + body

    @classmethod
    def from_bytes(cls, data) -> "JointState":
        """Decode and validate; raises :class:`bus.errors.WireError` naming the problem."""
        seq, t_ns = unpack_header(data, PayloadType.JOINT_STATE, VERSION, "JointState")
        n = _SIZES.get(len(data))
        if n is None:
            sizes = " or ".join(f"{size} ({count} joints)" for size, count in sorted(_SIZES.items()))
            raise WireError(f"JointState: payload is {len(data)} bytes; version layout needs exactly {sizes}")
        values = _BODIES[n].unpack_from(data, HEADER.size)
        flags, reason, command_seq = values[2 * n + 1], values[2 * n + 2], values[2 * n + 3]
        if flags & ~(_HELD | _CLIPPED):
            raise WireError(f"JointState: unknown flag bits {flags:#04x}; known: 0x01 held, 0x02 clipped")
        return cls(
            seq=seq, t_ns=t_ns, q=values[0:n], dq=values[n:2 * n], gripper=values[2 * n],
            held=bool(flags & _HELD), clipped=bool(flags & _CLIPPED), hold_reason=reason, command_seq=command_seq,
        )
