"""Zenoh-style key expressions, checked and matched without a network (for the in-memory transport).

A key is chunks joined by ``/``; in an expression, a chunk ``*`` matches exactly one chunk and ``**``
matches any number of chunks (including none). This is the subset of Zenoh's key-expression language
the lab uses; both transports reject anything else with the same error.
"""

from __future__ import annotations

import functools
import re

from bus.errors import KeyExprError

_CHUNK = re.compile(r"[A-Za-z0-9_.\-]+")


def check_key(key: str, *, wildcards: bool = False) -> str:
    """``key`` if it is a valid key (or expression with ``*``/``**`` when ``wildcards``), else KeyExprError."""
    if not isinstance(key, str) or not key:
        raise KeyExprError(f"key must be a non-empty string; got {key!r}")
    for chunk in key.split("/"):
        if chunk in ("*", "**") and wildcards:
            continue
        if not _CHUNK.fullmatch(chunk):
            allowed = "letters, digits, '_', '-', '.'" + (" or a lone '*'/'**'" if wildcards else "")
            raise KeyExprError(f"key {key!r} has chunk {chunk!r}; chunks are {allowed}, joined by '/'")
    return key


@functools.lru_cache(maxsize=4096)
def matches(expr: str, key: str) -> bool:
    """True when the concrete ``key`` is matched by the expression ``expr``."""
    return _match(tuple(expr.split("/")), tuple(key.split("/")))


def _match(pattern: tuple[str, ...], chunks: tuple[str, ...]) -> bool:
    if not pattern:
        return not chunks
    head, rest = pattern[0], pattern[1:]
    if head == "**":
        return any(_match(rest, chunks[i:]) for i in range(len(chunks) + 1))
    if not chunks:
        return False
    return (head == "*" or head == chunks[0]) and _match(rest, chunks[1:])
