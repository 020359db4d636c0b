"""Pseudonymous participant IDs and the participant record."""

from __future__ import annotations

import re
from dataclasses import dataclass

from server.errors import ParticipantError

PARTICIPANT_ID = re.compile(r"^[A-Z]{1,4}[0-9]{1,4}$")
"""An allowed participant ID: 1-4 capital letters then 1-4 digits, e.g. ``P07`` or ``NRL123``."""


def check_participant_id(value: object) -> str:
    """``value`` if it is a pseudonymous ID (:data:`PARTICIPANT_ID`), else a ParticipantError saying what is allowed."""
    if not isinstance(value, str) or PARTICIPANT_ID.fullmatch(value) is None:
        shown = repr(value) if not isinstance(value, str) or len(value) <= 40 else repr(value[:37] + "...")
        hint = ""
        if isinstance(value, str) and (" " in value.strip() or any(c.islower() for c in value)):
            hint = " Names and other identifying text must not be used;"
        raise ParticipantError(
            f"participant ID {shown} is not allowed.{hint} use a pseudonym of 1-4 capital letters "
            f"followed by 1-4 digits (pattern {PARTICIPANT_ID.pattern}), e.g. 'P07'"
        )
    return value


@dataclass(frozen=True)
class Participant:
    """A registered participant and what the randomization gave them."""

    id: str
    """Pseudonymous ID (:data:`PARTICIPANT_ID`)."""
    ordinal: int
    """Registration order in the session, 0-based."""
    condition: str
    """Assigned training condition (a key of the study's ``conditions``)."""
    block: int
    """Randomization block (0-based); each block holds every condition once."""
    block_position: int
    """Position in the block (0-based)."""
    task_order: tuple[str, ...]
    """The participant's randomized task order."""
    seed: int
    """The participant's seed, derived from the session seed and ``ordinal``."""
    registered_unix_ns: int
    """Registration time, ns since the Unix epoch."""
    status: str = "active"
    """``active`` or ``withdrawn``."""
    withdrawn_reason: str | None = None
