"""HandSample: one hand pose from the mocap bridge (key ``mocap/hand``)."""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

import numpy as np

from bus.errors import WireError
from bus.wire.codec import (
    HEADER, MAGIC, PayloadType, check_length, check_u64, checked_instance, pack_header, read_only, unpack_header, vector, whole,
)

VERSION = 2
"""Layout version written. Version 2 turned version 1's valid byte into flags (bit 0 valid, bit 1
repeated = not new); a version-1 payload (valid byte 0 or 1) still decodes, as a new sample."""
READS = (1, 2)
"""Layout versions :meth:`HandSample.from_bytes` accepts."""
VALID_FLAG = 0x01
REPEATED_FLAG = 0x02
_BODY = struct.Struct("<B3d4d")  # flags, position (3), quaternion xyzw (4)
SIZE = HEADER.size + _BODY.size
"""Encoded size: 77 bytes."""
_WHOLE = whole(_BODY)

QUATERNION_NORM_TOLERANCE = 1e-3
"""A valid quaternion's norm must be within this of 1 (it is then renormalised)."""


@dataclass(frozen=True, eq=False)
class HandSample:
    """The tracked hand rigid body at one instant, in the mocap frame.

    ``valid=False`` means occluded, missing or not (yet) tracked: ``position`` and ``quaternion`` are
    then None; a lost body is never reported as a zero pose. A valid sample's quaternion is
    renormalised (its norm must be 1 within :data:`QUATERNION_NORM_TOLERANCE`).
    """

    seq: int
    """Sequence number of the source (u64)."""
    t_ns: int
    """Source timestamp: when the tracker frame was received, ns since the Unix epoch (u64)."""
    valid: bool
    """True when the body was tracked in this frame."""
    position: np.ndarray | None = None
    """Position (m), shape (3,), in the mocap frame; None when not valid."""
    quaternion: np.ndarray | None = None
    """Orientation as a unit quaternion ``[x, y, z, w]``, shape (4,); None when not valid."""
    new: bool = True
    """False when this is a republished sample: the source had nothing newer since the previous one
    (the mocap bridge publishes at its own rate; a replayed file or a slower tracker repeats)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "seq", check_u64("HandSample.seq", self.seq))
        object.__setattr__(self, "t_ns", check_u64("HandSample.t_ns", self.t_ns))
        if not isinstance(self.valid, (bool, np.bool_)):
            raise WireError(f"HandSample.valid must be a bool; got {self.valid!r}")
        object.__setattr__(self, "valid", bool(self.valid))
        if not isinstance(self.new, (bool, np.bool_)):
            raise WireError(f"HandSample.new must be a bool; got {self.new!r}")
        object.__setattr__(self, "new", bool(self.new))
        if not self.valid:
            object.__setattr__(self, "position", None)
            object.__setattr__(self, "quaternion", None)
            return
        if self.position is None or self.quaternion is None:
            raise WireError("HandSample: a valid sample needs position (3,) m and quaternion (4,) xyzw")
        object.__setattr__(self, "position", vector("HandSample.position", self.position, (3,)))
        quat = vector("HandSample.quaternion", self.quaternion, (4,))
        norm = math.sqrt(float(quat @ quat))
        if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
            raise WireError(f"HandSample.quaternion must be a unit quaternion [x, y, z, w]; its norm is {norm:.6g}")
        unit = quat / norm  # finite: quat is finite and its norm is near 1
        unit.setflags(write=False)
        object.__setattr__(self, "quaternion", unit)

    @classmethod
    def missing(cls, seq: int, t_ns: int, *, new: bool = True) -> "HandSample":
        """An invalid (occluded / missing) sample."""
        return cls(seq=seq, t_ns=t_ns, valid=False, new=new)

    def to_bytes(self, seq: int | None = None, *, new: bool | None = None) -> bytes:
        """The 77-byte wire form; with ``seq`` (and ``new``), that of this sample renumbered (and marked
        new or repeated): what the mocap bridge publishes, a tracker's latest sample under the bridge's
        own sequence number, without the ~20 us of validating it again in ``dataclasses.replace``."""
        seq = self.seq if seq is None else check_u64("HandSample.seq", seq)
        new = self.new if new is None else bool(new)
        flags = (VALID_FLAG if self.valid else 0) | (0 if new else REPEATED_FLAG)
        if self.valid:
            pose = (*self.position.tolist(), *self.quaternion.tolist())
        else:
            pose = (float("nan"),) * 7
        return pack_header(PayloadType.HAND_SAMPLE, VERSION, seq, self.t_ns) + _BODY.pack(flags, *pose)

    @classmethod
    def from_bytes(cls, data) -> "HandSample":
        """Decode and validate; raises :class:`bus.errors.WireError` naming the problem."""
        if type(data) is bytes and len(data) == SIZE:
            # The solver decodes every sample: a well-formed valid one is checked in one pass (~6 us
            # instead of ~17 us); anything else, and every error message, takes the path below.
            magic, kind, version, seq, t_ns, flags, *pose = _WHOLE.unpack(data)
            if magic == MAGIC and kind == PayloadType.HAND_SAMPLE and version == VERSION and flags & ~REPEATED_FLAG == VALID_FLAG \
                    and all(map(math.isfinite, pose)):
                quat = np.array(pose[3:])
                norm = math.sqrt(float(quat @ quat))
                if abs(norm - 1.0) <= QUATERNION_NORM_TOLERANCE:
                    unit = quat / norm
                    unit.setflags(write=False)
                    return checked_instance(cls, seq=seq, t_ns=t_ns, valid=True, position=read_only(pose[:3]), quaternion=unit,
                                            new=not flags & REPEATED_FLAG)
        seq, t_ns = unpack_header(data, PayloadType.HAND_SAMPLE, READS, "HandSample")
        check_length(data, SIZE, "HandSample")
        flags, *pose = _BODY.unpack_from(data, HEADER.size)
        allowed = (0, 1) if data[3] == 1 else (0, 1, 2, 3)
        if flags not in allowed:
            raise WireError(f"HandSample: flags byte must be one of {allowed} in version {data[3]} "
                            f"(bit 0 valid{', bit 1 repeated' if data[3] > 1 else ''}); got {flags}")
        new = not flags & REPEATED_FLAG
        if not flags & VALID_FLAG:
            return cls.missing(seq, t_ns, new=new)
        return cls(seq=seq, t_ns=t_ns, valid=True, position=pose[:3], quaternion=pose[3:], new=new)
