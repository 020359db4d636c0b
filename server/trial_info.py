"""A trial attempt as the console sees it (read from the database)."""

from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass

from server.schedule import slot_label
from server.trial_machine import TrialState


@dataclass(frozen=True)
class TrialInfo:
    """One attempt of a slot of a participant's sequence."""

    id: int
    participant: str
    task: str
    task_index: int
    number: int
    """0 for the practice phase, 1..n for the trials."""
    kind: str
    """``practice`` or ``trial``."""
    practice: str | None
    """A practice row's kind: ``free_space`` or ``task`` (None for a trial, and for practice rows of schema 1)."""
    attempt: int
    controller: str
    parameters: dict
    state: TrialState
    end_reason: str | None
    time_limit_s: float
    countdown_s: float
    elapsed_s: float | None
    """Time in control (s) once ended; None for a trial interrupted by a crash."""
    finish_s: float | None
    """Time of the last segment (s) when every segment was completed."""
    segments_completed: int
    segments_total: int
    edge_hits: int
    log_path: str | None
    """Relative POSIX path of the MCAP log inside the session directory."""
    countdown_unix_ns: int | None
    started_unix_ns: int | None
    ended_unix_ns: int | None

    @property
    def label(self) -> str:
        return slot_label(self.kind, self.practice, self.task, self.number)

    @classmethod
    def from_row(cls, row: sqlite3.Row) -> "TrialInfo":
        d = dict(row)
        d["parameters"] = json.loads(d["parameters"])
        d["state"] = TrialState(d["state"])
        return cls(**{k: d[k] for k in cls.__dataclass_fields__})
