"""The binary frame shared by the high-rate payloads (little-endian ``struct``).

Every binary payload starts with the same 20-byte header::

    magic   2 bytes  b"SD"
    type    u8       which payload (see :class:`PayloadType`)
    version u8       layout version of that payload type
    seq     u64      sequence number of the source (increments by 1 per sample)
    t_ns    u64      source timestamp, ns since the Unix epoch (see :mod:`bus.clock`)

followed by the type's fixed or length-prefixed body. Decoding checks magic, type, version, total
length and finiteness, and raises :class:`bus.errors.WireError` naming what was wrong.
"""

from __future__ import annotations

import enum
import math
import struct

import numpy as np

from bus.errors import WireError

MAGIC = b"SD"
HEADER = struct.Struct("<2sBBQQ")
"""magic, type, version, seq, t_ns (20 bytes)."""
U64_MAX = 2**64 - 1


class PayloadType(enum.IntEnum):
    """Type byte of the binary payloads."""

    HAND_SAMPLE = 1
    JOINT_COMMAND = 2
    JOINT_STATE = 3
    SOLVER_STATE = 4


def pack_header(kind: PayloadType, version: int, seq: int, t_ns: int) -> bytes:
    return HEADER.pack(MAGIC, int(kind), version, seq, t_ns)


def unpack_header(data, kind: PayloadType, version: int | tuple[int, ...], name: str) -> tuple[int, int]:
    """``(seq, t_ns)`` of a payload that must be of ``kind`` and ``version`` (or one of the versions given); WireError otherwise."""
    data = as_bytes(data, name)
    if len(data) < HEADER.size:
        raise WireError(f"{name}: payload of {len(data)} bytes is shorter than the {HEADER.size}-byte header")
    magic, got_kind, got_version, seq, t_ns = HEADER.unpack_from(data)
    if magic != MAGIC:
        raise WireError(f"{name}: bad magic {magic!r}; expected {MAGIC!r} (not a lab payload)")
    if got_kind != kind:
        known = {int(k): k.name for k in PayloadType}
        raise WireError(f"{name}: payload type {got_kind} ({known.get(got_kind, 'unknown')}); expected {int(kind)} ({kind.name})")
    versions = version if isinstance(version, tuple) else (version,)
    if got_version not in versions:
        raise WireError(f"{name}: unsupported version {got_version}; this build reads version {' or '.join(map(str, versions))}")
    return seq, t_ns


def whole(body: struct.Struct) -> struct.Struct:
    """The header and ``body`` as one struct: a decoder's fast path unpacks a payload in one call."""
    return struct.Struct("<" + HEADER.format.lstrip("<") + body.format.lstrip("<"))


def checked_instance(cls, **fields):
    """A frozen dataclass ``cls`` holding ``fields`` that its decoder has already checked (no __post_init__).

    Only for the decoders' fast paths, which check exactly what the constructor would: read-only
    float64 arrays, integers in range, finite values.
    """
    obj = object.__new__(cls)
    for name, value in fields.items():
        object.__setattr__(obj, name, value)
    return obj


def read_only(values) -> np.ndarray:
    """A read-only float64 array of ``values`` (floats already checked finite)."""
    arr = np.array(values, dtype=np.float64)
    arr.setflags(write=False)
    return arr


def as_bytes(data, name: str) -> bytes:
    if isinstance(data, (bytes, bytearray, memoryview)):
        return bytes(data)
    raise WireError(f"{name}: payload must be bytes; got {type(data).__name__}")


def check_length(data: bytes, expected: int, name: str) -> None:
    if len(data) != expected:
        raise WireError(f"{name}: payload is {len(data)} bytes; version layout needs exactly {expected}")


def check_u64(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 0 <= int(value) <= U64_MAX:
        raise WireError(f"{name} must be an integer in [0, 2**64-1]; got {value!r}")
    return int(value)


def vector(name: str, value, shape: tuple[int | None, ...], *, finite: bool = True) -> np.ndarray:
    """``value`` as a read-only float64 array of ``shape`` (None = any), finite unless told; else WireError."""
    if type(value) is tuple and len(shape) == 1 and len(value) == shape[0] and (not finite or all(map(math.isfinite, value))):
        # The decoders' path (floats straight from struct.unpack): ~3 us instead of ~9 us, and the
        # solver decodes every hand sample. Anything unusual takes the checked path below.
        return read_only(value)
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise WireError(f"{name} must be numeric with shape {shape}; got {value!r}") from exc
    if arr.ndim != len(shape) or any(w is not None and g != w for g, w in zip(arr.shape, shape)):
        raise WireError(f"{name} must have shape {tuple('n' if s is None else s for s in shape)}; got {arr.shape}")
    if finite and not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0].tolist()
        raise WireError(f"{name} must be finite (no NaN or inf); element {bad} is {arr[tuple(bad)]}")
    arr.setflags(write=False)
    return arr


def number(name: str, value, low: float = -np.inf, high: float = np.inf) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise WireError(f"{name} must be a number; got {value!r}") from exc
    if not (np.isfinite(x) and low <= x <= high):
        raise WireError(f"{name} must be finite and in [{low}, {high}]; got {value!r}")
    return x
