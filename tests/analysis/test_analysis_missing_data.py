"""Missing data is handled and reported, never crashed on: a withdrawal after task 2, a skipped item, aborted trials."""

from __future__ import annotations

import csv

import pytest
from analysis_session_helpers import Builder

from server.questionnaire import DECLINED

from analysis import analyze


def _fast(b: Builder, pid: str, tasks_done: int | None = None, abort_first: bool = False, abort_last_of: str | None = None):
    """Play ``pid``'s slots: trial 1 complete at 60 s, trial 6 at 30 s, training trials time out."""
    plan = b.session.plan(pid)
    order = list(dict.fromkeys(s.task for s in plan))
    for slot in plan:
        if tasks_done is not None and order.index(slot.task) >= tasks_done:
            break
        segs = b.segments(slot.task)
        if abort_first and slot.task == order[0] and slot.number == 1:
            b.trial(pid, "abort", at=12.0)
        if abort_last_of == slot.task and slot.number == 6:
            b.trial(pid, "abort", at=5.0)
            return order
        if slot.number in (1, 6):
            end = 60.0 if slot.number == 1 else 30.0
            b.trial(pid, "complete", times=tuple(end * (i + 1) / segs for i in range(segs)))
        else:
            b.trial(pid, "timeout")
    return order


def test_withdrawal_skipped_item_aborts_and_small_groups_are_reported(tmp_path):
    b = Builder(tmp_path / "s", seed=11)
    conds = {pid: b.register(pid) for pid in ("P01", "P02", "P03", "P04")}
    # P01: everything, a skipped item in goal understanding (q9)
    _fast(b, "P01")
    b.session.submit_questionnaire("P01", [5, 6, 4, 4, 5, 6, 6, 5, DECLINED, 6])
    # P02: stopped after task 2 (withdrawn); no questionnaire
    order2 = _fast(b, "P02", tasks_done=2)
    b.session.withdraw("P02", "had to leave")
    # P03: trial 1 of the first task aborted, then redone; everything else done
    order3 = _fast(b, "P03", abort_first=True)
    # P04: trial 6 of its third task aborted and never redone (withdrew); questionnaire complete
    order4 = _fast(b, "P04", abort_last_of=b.session.plan("P04")[-1].task)
    b.session.withdraw("P04", "tired")
    b.session.submit_questionnaire("P04", [3, 3, 2, 2, 3, 4, 4, 3, 5, 3])
    b.session.submit_questionnaire("P03", [7, 7, 6, 6, 6, 7, 7, 6, 1, 7])
    b.close()

    result = analyze(tmp_path / "s", tmp_path / "out", progress=None)
    L = {(r.participant, r.task): r for r in result.learning}
    # P02's third task: missing (never run), reported with the withdrawal
    third = order2[2]
    assert L[("P02", third)].L is None and L[("P02", order2[0])].L is not None
    assert any(m.participant == "P02" and m.measure == f"L {third}" and "never run" in m.reason and "withdrawn" in m.reason
               for m in result.missing)
    # P03's aborted trial 1: the completed attempt counts (p = 0.5 at 60 s), and it says so
    first = L[("P03", order3[0])]
    assert first.before_attempts == 2 and first.p_before == pytest.approx(0.5) and first.L == pytest.approx(1.75 / 1.5)
    assert "aborted" in first.note
    # P04's aborted trial 6 without a redo: L missing, reason names the aborted attempt
    last = L[("P04", order4[2])]
    assert last.L is None and last.after_attempts == 1
    assert any(m.participant == "P04" and "no scored (completed, timed-out or failed) attempt" in m.reason and "aborted" in m.reason
               for m in result.missing)
    # the skipped item: goal understanding from the answered items (q8 = 5, q10 = 6), alpha on complete cases
    scores = {r["participant"]: r for r in result.scores}
    assert scores["P01"]["goal_understanding"] == pytest.approx(5.5) and scores["P01"]["goal_understanding_answered"] == 2
    gu = next(r for r in result.reliability if r.scale == "goal_understanding")
    assert gu.complete_cases == 2  # P03 and P04; P01 skipped q9, P02 submitted nothing
    assert any(m.participant == "P01" and "q9" in m.reason and "complete cases" in m.handling for m in result.missing)
    assert any(m.participant == "P02" and m.measure == "questionnaire" for m in result.missing)
    # one participant per condition: every test skipped, and said so
    assert sorted(conds.values()) == ["direct", "overhelp", "sdc", "svf"]
    assert result.tests and not any(t.ran for t in result.tests)
    with open(tmp_path / "out" / "missing.csv") as f:
        rows = list(csv.DictReader(f))
    assert any(r["handling"] == "test skipped (reported)" for r in rows)
    html = (tmp_path / "out" / "report.html").read_text()
    for text in ("had to leave", "never run", "skipped", "complete cases", "q9"):
        assert text in html, text
    assert (tmp_path / "out" / "objective.png").stat().st_size > 1000
