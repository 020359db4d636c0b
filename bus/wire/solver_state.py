"""SolverState: what the solver node shows the console (key ``solver/state``, 30-60 Hz)."""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

from bus.errors import WireError
from bus.wire.codec import HEADER, PayloadType, check_u64, number, pack_header, unpack_header, vector

VERSION = 1
MAX_POINTS = 2048
"""Largest number of 6D points in each of ``particles``, ``curve`` and ``ideal``."""
_FIXED = struct.Struct("<iBHHH6d6d3d")  # segment, flags, n, m, k, projection, hand, timings (3)
_HAS_HAND = 1
_HAS_PROJECTION = 2
MAX_SIZE = HEADER.size + _FIXED.size + 3 * MAX_POINTS * 6 * 8
"""Largest encoded size (bytes); longer payloads are rejected before parsing."""


def _points(name: str, value) -> np.ndarray:
    arr = vector(name, np.empty((0, 6)) if value is None else value, (None, 6))
    if len(arr) > MAX_POINTS:
        raise WireError(f"{name} has {len(arr)} points; at most {MAX_POINTS} are allowed")
    return arr


def _optional6(name: str, value) -> np.ndarray | None:
    return None if value is None else vector(name, value, (6,))


@dataclass(frozen=True, eq=False)
class SolverState:
    """A display snapshot of the solver. 6D points are ``[x, y, z, rx, ry, rz]`` (m, rad) in the task frame."""

    seq: int
    """Sequence number of the solver state stream (u64)."""
    t_ns: int
    """Source timestamp: when the update that produced it started, ns since the Unix epoch (u64)."""
    particles: np.ndarray = None  # type: ignore[assignment]
    """SDC particles (m, rad), shape (n, 6), n <= MAX_POINTS (empty for controllers without particles)."""
    curve: np.ndarray = None  # type: ignore[assignment]
    """The smooth curve through the particles, sampled (m, rad), shape (m, 6)."""
    ideal: np.ndarray = None  # type: ignore[assignment]
    """The active segment's idealized curve, sampled (m, rad), shape (k, 6)."""
    projection: np.ndarray | None = None
    """The user's point projected on the curve (m, rad), shape (6,); None before control starts."""
    hand: np.ndarray | None = None
    """The mapped hand point (m, rad), shape (6,); None while the hand is not tracked."""
    segment: int = -1
    """Index of the active task segment (-1 when no trial runs)."""
    controller_s: float = 0.0
    """Time spent in the controller (particle flow / fixture) this update (s)."""
    ik_s: float = 0.0
    """Time spent in IK this update (s)."""
    total_s: float = 0.0
    """Time from the hand sample's arrival to the command's publication (s)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "seq", check_u64("SolverState.seq", self.seq))
        object.__setattr__(self, "t_ns", check_u64("SolverState.t_ns", self.t_ns))
        for name in ("particles", "curve", "ideal"):
            object.__setattr__(self, name, _points(f"SolverState.{name}", getattr(self, name)))
        for name in ("projection", "hand"):
            object.__setattr__(self, name, _optional6(f"SolverState.{name}", getattr(self, name)))
        if isinstance(self.segment, bool) or not isinstance(self.segment, (int, np.integer)) or not -1 <= self.segment < 2**31:
            raise WireError(f"SolverState.segment must be an integer >= -1; got {self.segment!r}")
        object.__setattr__(self, "segment", int(self.segment))
        for name in ("controller_s", "ik_s", "total_s"):
            object.__setattr__(self, name, number(f"SolverState.{name}", getattr(self, name), 0.0))

    def to_bytes(self) -> bytes:
        """Wire form: header, fixed part, then the three point arrays (float64)."""
        flags = (_HAS_HAND if self.hand is not None else 0) | (_HAS_PROJECTION if self.projection is not None else 0)
        nan6 = (float("nan"),) * 6
        fixed = _FIXED.pack(
            self.segment, flags, len(self.particles), len(self.curve), len(self.ideal),
            *(nan6 if self.projection is None else self.projection),
            *(nan6 if self.hand is None else self.hand),
            self.controller_s, self.ik_s, self.total_s,
        )
        arrays = b"".join(np.ascontiguousarray(a, dtype="<f8").tobytes() for a in (self.particles, self.curve, self.ideal))
        return pack_header(PayloadType.SOLVER_STATE, VERSION, self.seq, self.t_ns) + fixed + arrays

    @classmethod
    def from_bytes(cls, data) -> "SolverState":
        """Decode and validate (size first); raises :class:`bus.errors.WireError` naming the problem."""
        if isinstance(data, (bytes, bytearray, memoryview)) and len(data) > MAX_SIZE:
            raise WireError(f"SolverState: payload of {len(data)} bytes exceeds the maximum {MAX_SIZE}")
        seq, t_ns = unpack_header(data, PayloadType.SOLVER_STATE, VERSION, "SolverState")
        data = bytes(data)
        if len(data) < HEADER.size + _FIXED.size:
            raise WireError(f"SolverState: payload of {len(data)} bytes is shorter than its fixed part ({HEADER.size + _FIXED.size})")
        values = _FIXED.unpack_from(data, HEADER.size)
        segment, flags, n, m, k = values[:5]
        if flags & ~(_HAS_HAND | _HAS_PROJECTION):
            raise WireError(f"SolverState: unknown flag bits {flags:#04x}; known: 0x01 hand, 0x02 projection")
        for name, count in (("particles", n), ("curve", m), ("ideal", k)):
            if count > MAX_POINTS:
                raise WireError(f"SolverState: {name} count {count} exceeds {MAX_POINTS}")
        expected = HEADER.size + _FIXED.size + (n + m + k) * 48
        if len(data) != expected:
            raise WireError(f"SolverState: payload is {len(data)} bytes; counts ({n}, {m}, {k}) need exactly {expected}")
        flat = np.frombuffer(data, dtype="<f8", offset=HEADER.size + _FIXED.size)
        return cls(
            seq=seq, t_ns=t_ns,
            particles=flat[: n * 6].reshape(n, 6),
            curve=flat[n * 6 : (n + m) * 6].reshape(m, 6),
            ideal=flat[(n + m) * 6 :].reshape(k, 6),
            projection=values[5:11] if flags & _HAS_PROJECTION else None,
            hand=values[11:17] if flags & _HAS_HAND else None,
            segment=segment, controller_s=values[17], ik_s=values[18], total_s=values[19],
        )
