"""Trial summaries and the section 5.4 measure, and the session's CSV files (written atomically).

The measure of one trial (DESIGN decision 8, paper section 5.4), ``t_max`` the trial's time limit:

- toy-on-peg, pouring (proficiency ``segments``): ``p = ((t_max - t) / t_max) * (s / s_max)``
- stirring (proficiency ``edge_hits``): ``p = ((t_max - t) / t_max) * ((e_max - e) / e_max)``, ``e``
  clipped to ``e_max``

``t`` is the completion time: the time of the last segment when every segment was completed, the
time of the experimenter's stop when they ended a segment task early (its ``s`` then counts), and
``t_max`` for an unfinished trial: one that timed out, or an edge-hit task stopped before its
segments were done (its proficiency term cannot see the missing laps). Only done trials
(completed, timed_out) have a ``p``; practice phases have none.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Iterable

from server.atomic_file import atomic_file


def performance(proficiency: str, t_s: float, t_max_s: float, *, segments: int = 0, segments_total: int = 1,
                edge_hits: int = 0, e_max: int = 20) -> float:
    """The section 5.4 measure p in [0, 1] (see the module docstring)."""
    if t_max_s <= 0:
        raise ValueError(f"t_max must be > 0 s; got {t_max_s!r}")
    time_term = (t_max_s - min(max(t_s, 0.0), t_max_s)) / t_max_s
    if proficiency == "segments":
        if segments_total < 1:
            raise ValueError("s_max must be >= 1")
        return time_term * (min(max(segments, 0), segments_total) / segments_total)
    if proficiency == "edge_hits":
        if e_max < 1:
            raise ValueError("e_max must be >= 1")
        e = min(max(edge_hits, 0), e_max)
        return time_term * ((e_max - e) / e_max)
    raise ValueError(f"proficiency {proficiency!r} is unknown; known: segments, edge_hits")


def measure_time(state: str, proficiency: str, elapsed_s: float | None, finish_s: float | None,
                 segments: int, segments_total: int, t_max_s: float) -> float | None:
    """The ``t`` of the measure for an ended trial (see the module docstring); None if not done."""
    if state == "timed_out":
        return t_max_s
    if state != "completed":
        return None
    if segments >= segments_total:
        return min(finish_s if finish_s is not None else (elapsed_s or 0.0), t_max_s)
    if proficiency == "edge_hits":
        return t_max_s
    return min(elapsed_s or 0.0, t_max_s)


TRIAL_COLUMNS = [
    "participant", "condition", "task", "task_index", "kind", "number", "attempt", "controller", "parameters",
    "state", "end_reason", "finished", "time_limit_s", "elapsed_s", "time_s", "segments_completed",
    "segments_total", "edge_hits", "e_max", "proficiency", "p", "started_unix_ns", "ended_unix_ns", "log_path",
]
"""Columns of ``summaries/trials.csv`` (one row per trial attempt; ``p`` empty unless done)."""

PARTICIPANT_COLUMNS = ["participant", "ordinal", "condition", "block", "block_position", "task_order", "seed",
                       "status", "withdrawn_reason", "registered_unix_ns"]


def csv_text(columns: list[str], rows: Iterable[dict]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in columns})
    return buf.getvalue()


def write_atomic(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` via a temporary file in the same directory, fsync and rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path, "w", newline="") as f:
        f.write(text)
    return path


QUESTIONNAIRE_BASE_COLUMNS = ["participant", "condition", "submitted_unix_ns"]


def trial_rows(conn) -> list[dict]:
    """One summary row per trial attempt (columns :data:`TRIAL_COLUMNS`) from a session database connection."""
    import json

    meta = {k: v for k, v in conn.execute("SELECT key, value FROM meta").fetchall()}
    measures = json.loads(meta.get("measures", "{}"))
    proficiency = measures.get("proficiency", {})
    e_max = int(measures.get("e_max", 20))
    rows = []
    query = """SELECT t.*, p.condition FROM trials t JOIN participants p ON p.id = t.participant
               ORDER BY p.ordinal, t.task_index, t.number, t.attempt"""
    cursor = conn.execute(query)
    names = [d[0] for d in cursor.description]
    for values in cursor.fetchall():
        r = dict(zip(names, values))
        prof = proficiency.get(r["task"], "segments")
        t = measure_time(r["state"], prof, r["elapsed_s"], r["finish_s"], r["segments_completed"],
                         r["segments_total"], r["time_limit_s"]) if r["kind"] == "trial" else None
        p = None
        if t is not None:
            p = performance(prof, t, r["time_limit_s"], segments=r["segments_completed"],
                            segments_total=max(r["segments_total"], 1), edge_hits=r["edge_hits"], e_max=e_max)
        rows.append({
            **r, "finished": int(r["segments_total"] > 0 and r["segments_completed"] >= r["segments_total"]),
            "time_s": None if t is None else round(t, 6), "p": None if p is None else round(p, 6),
            "proficiency": prof, "e_max": e_max,
        })
    return rows


def summary_tables(conn) -> dict[str, str]:
    """``{relative path: CSV text}`` of every summary of the session in ``conn`` (trials, participants, questionnaire)."""
    import json

    tables = {"summaries/trials.csv": csv_text(TRIAL_COLUMNS, trial_rows(conn))}
    cursor = conn.execute("SELECT * FROM participants ORDER BY ordinal")
    names = [d[0] for d in cursor.description]
    participants = []
    for values in cursor.fetchall():
        r = dict(zip(names, values))
        r["participant"] = r["id"]
        r["task_order"] = " ".join(json.loads(r["task_order"]))
        participants.append(r)
    tables["summaries/participants.csv"] = csv_text(PARTICIPANT_COLUMNS, participants)
    meta = {k: v for k, v in conn.execute("SELECT key, value FROM meta").fetchall()}
    items = json.loads(meta.get("questionnaire_items", "[]"))
    item_columns = [f"q{i + 1}_{it['scale']}{'_inverted' if it.get('inverted') else ''}" for i, it in enumerate(items)]
    rows = []
    for pid, condition, answers, submitted in conn.execute(
        """SELECT q.participant, p.condition, q.answers, q.submitted_unix_ns FROM questionnaires q
           JOIN participants p ON p.id = q.participant ORDER BY p.ordinal"""
    ).fetchall():
        row = {"participant": pid, "condition": condition, "submitted_unix_ns": submitted}
        row.update(zip(item_columns, json.loads(answers)))
        rows.append(row)
    tables["summaries/questionnaire.csv"] = csv_text(QUESTIONNAIRE_BASE_COLUMNS + item_columns, rows)
    return tables
