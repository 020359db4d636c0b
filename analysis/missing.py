"""What was missing from a session and how the analysis handled it (one record each, for the report and CSV)."""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class Missing:
    """One gap in the data.

    ``measure``: what it affects (a task's L, a questionnaire scale, a test); ``participant``: whose
    data ("" for a whole test); ``reason``: what is missing; ``handling``: what the analysis did.
    """

    measure: str
    participant: str
    reason: str
    handling: str

    def as_dict(self) -> dict:
        return asdict(self)


MISSING_COLUMNS = ["measure", "participant", "reason", "handling"]
