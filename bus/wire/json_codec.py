"""Shared encode/decode of the JSON payloads (control and events), validated with pydantic v2."""

from __future__ import annotations

from typing import TypeVar

import pydantic

from bus.errors import WireError

MAX_JSON_BYTES = 64 * 1024
"""Largest JSON payload accepted or produced (bytes)."""

M = TypeVar("M", bound=pydantic.BaseModel)


def describe_validation_error(name: str, exc: pydantic.ValidationError) -> str:
    """One line per problem: ``<name>.<field>: <what is wrong> (got <value>)``."""
    parts = []
    for err in exc.errors(include_url=False):
        loc = ".".join(str(p) for p in err["loc"]) or "(payload)"
        got = err.get("input")
        got_text = repr(got) if not isinstance(got, dict) else "an object"
        if len(got_text) > 80:
            got_text = got_text[:77] + "..."
        parts.append(f"{name}.{loc}: {err['msg']} (got {got_text})")
    return "; ".join(parts)


def encode_json(name: str, model: pydantic.BaseModel) -> bytes:
    data = model.model_dump_json().encode()
    if len(data) > MAX_JSON_BYTES:
        raise WireError(f"{name}: encoded JSON is {len(data)} bytes; at most {MAX_JSON_BYTES} are allowed")
    return data


def decode_json(cls: type[M], data) -> M:
    name = cls.__name__
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise WireError(f"{name}: payload must be bytes; got {type(data).__name__}")
    if len(data) > MAX_JSON_BYTES:
        raise WireError(f"{name}: payload of {len(data)} bytes exceeds the maximum {MAX_JSON_BYTES}")
    try:
        return cls.model_validate_json(bytes(data))
    except pydantic.ValidationError as exc:
        raise WireError(describe_validation_error(name, exc)) from None
