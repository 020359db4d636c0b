"""File names inside a session directory: sanitized, and never outside the directory.

Layout of a session directory (see :mod:`server`)::

    SESSION_DIR/
      session.sqlite3                       the database (WAL: -wal and -shm files while open)
      session.lock                          flock'ed by the one process that has the session open
      trials/<PID>/<task>/<NN>_<kind>_a<A>.mcap   one MCAP log per trial attempt
      summaries/trials.csv                  one row per trial attempt (time, segments, edge hits, p)
      summaries/participants.csv            condition, task order, seed, status per participant
      summaries/questionnaire.csv           the raw answers (1..points, empty = skipped)
"""

from __future__ import annotations

import re
from pathlib import Path

from server.errors import SessionError

DATABASE_NAME = "session.sqlite3"
TRIALS_DIR = "trials"
SUMMARIES_DIR = "summaries"

_SAFE = re.compile(r"[^A-Za-z0-9._-]+")
SAFE_NAME = re.compile(r"^[A-Za-z0-9_-][A-Za-z0-9._-]{0,99}$")
"""What a sanitized path component looks like: ASCII letters, digits, ``.``, ``_``, ``-``; no leading dot."""


def safe_component(name: str, *, fallback: str = "unnamed") -> str:
    """``name`` as one safe path component: other characters become ``_``, no leading dots, <= 100 chars.

    ``safe_component("../../etc/passwd") == "etc_passwd"``; ``safe_component("") == "unnamed"``.
    """
    text = _SAFE.sub("_", str(name)).strip("._")
    text = re.sub(r"_+", "_", text)[:100].rstrip("._")
    return text or fallback


def inside(root: Path, *parts: str) -> Path:
    """``root / parts`` (each part sanitized), checked to resolve inside ``root``."""
    root = Path(root).resolve()
    path = root.joinpath(*(safe_component(p) for p in parts)).resolve()
    if path != root and root not in path.parents:
        raise SessionError(f"path {path} would be outside the session directory {root}")
    return path


def trial_log_relpath(participant: str, task: str, number: int, kind: str, attempt: int) -> str:
    """Relative POSIX path of a trial's MCAP log, e.g. ``trials/P07/stirring/03_trial_a1.mcap``."""
    name = f"{int(number):02d}_{safe_component(kind)}_a{int(attempt)}.mcap"
    return "/".join((TRIALS_DIR, safe_component(participant), safe_component(task), name))


def resolve_relpath(root: Path, relpath: str) -> Path:
    """A stored relative path (POSIX) resolved under ``root``; refuses anything that escapes it."""
    parts = [p for p in str(relpath).split("/") if p]
    if not parts or any(p in (".", "..") or SAFE_NAME.match(p) is None for p in parts):
        raise SessionError(f"stored path {relpath!r} is not a sanitized relative path")
    return inside(root, *parts)
