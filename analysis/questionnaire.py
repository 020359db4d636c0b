"""Questionnaire scale scores and Cronbach's alpha (section 5.4; DESIGN decision 9).

An inverted item is reversed as ``points + 1 - x`` (``8 - x`` on the 7-point scale) before anything
else. A participant's scale score is the mean of the scale's *answered* items (an item answered "prefer
not to answer", or skipped in a session of an older version, is left out, not imputed; a scale with
no answered item is missing). Cronbach's alpha of a scale uses the
complete cases only (participants who answered every item of it)::

    alpha = k / (k - 1) * (1 - sum_i var(item_i) / var(sum of items))     (sample variances, ddof = 1)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.missing import Missing
from analysis.session_data import SessionData
from server.questionnaire import DECLINED


@dataclass(frozen=True)
class Reliability:
    scale: str
    items: int
    """k: items in the scale."""
    complete_cases: int
    """Participants who answered every item of the scale (alpha uses only these)."""
    alpha: float | None
    """None when it cannot be computed (k < 2, fewer than 2 complete cases, or no variance)."""
    note: str = ""


def cronbach_alpha(matrix) -> float | None:
    """Alpha of a (cases x items) matrix with no missing values; None if undefined (see module docstring)."""
    x = np.asarray(matrix, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] < 2 or x.shape[0] < 2 or not np.all(np.isfinite(x)):
        return None
    k = x.shape[1]
    total_var = float(np.var(x.sum(axis=1), ddof=1))
    if total_var == 0.0:
        return None
    return float(k / (k - 1) * (1.0 - np.var(x, axis=0, ddof=1).sum() / total_var))


def scales_of(data: SessionData) -> dict[str, list[int]]:
    """Scale name -> indices of its items (study order)."""
    q = data.study.questionnaire
    out: dict[str, list[int]] = {}
    for i, item in enumerate(q.items if q else []):
        out.setdefault(item.scale, []).append(i)
    return out


def reversed_answers(data: SessionData, answers: list[int | None]) -> list[float]:
    """The answers with inverted items reversed (``points + 1 - x``); NaN for declined or skipped items."""
    q = data.study.questionnaire
    out = []
    for item, value in zip(q.items, answers):
        if value is None or value == DECLINED:
            out.append(float("nan"))
        else:
            out.append(float(q.points + 1 - value) if item.inverted else float(value))
    return out


def scale_scores(data: SessionData) -> tuple[list[dict], list[Reliability], list[Missing]]:
    """Per participant ``{participant, condition, <scale>: score or None, <scale>_answered: n}``, alpha per scale, gaps."""
    scales = scales_of(data)
    rows: list[dict] = []
    missing: list[Missing] = []
    matrices: dict[str, list[list[float]]] = {s: [] for s in scales}
    if data.study.questionnaire is None:
        return rows, [], [Missing("questionnaire", "", "the study has no questionnaire", "no subjective measures")]
    for p in data.participants:
        answers = data.questionnaires.get(p.id)
        row = {"participant": p.id, "condition": p.condition}
        if answers is None:
            for s in scales:
                row[s], row[f"{s}_answered"] = None, 0
            missing.append(Missing("questionnaire", p.id, "no questionnaire submitted"
                                   + (" (participant withdrawn)" if p.status == "withdrawn" else ""),
                                   "left out of every subjective test and of alpha"))
            rows.append(row)
            continue
        values = reversed_answers(data, answers)
        for s, idx in scales.items():
            v = np.array([values[i] for i in idx])
            answered = int(np.sum(np.isfinite(v)))
            row[f"{s}_answered"] = answered
            row[s] = float(np.nanmean(v)) if answered else None
            if answered == len(idx):
                matrices[s].append(list(v))
            elif answered:
                skipped = [f"q{i + 1}" + (" (prefer not to answer)" if answers[i] == DECLINED else " (skipped)")
                           for i in idx if not np.isfinite(values[i])]
                missing.append(Missing(f"scale {s}", p.id, f"unanswered item(s) {', '.join(skipped)}",
                                       f"scale score = mean of the {answered} answered item(s); "
                                       "left out of alpha (complete cases only)"))
            else:
                missing.append(Missing(f"scale {s}", p.id, "no item of the scale answered",
                                       "scale score missing; left out of this scale's tests and alpha"))
        rows.append(row)
    reliabilities = []
    for s, idx in scales.items():
        alpha = cronbach_alpha(matrices[s]) if matrices[s] else None
        note = ""
        if alpha is None:
            note = ("a single-item scale has no alpha" if len(idx) < 2 else
                    f"{len(matrices[s])} complete case(s): alpha needs at least 2 and some variance")
        reliabilities.append(Reliability(s, len(idx), len(matrices[s]), alpha, note))
    return rows, reliabilities, missing
