import csv
import io

import pytest

from server import FakeClock, Session, performance, score_trial
from server_helpers import run_trial_to_end


def test_performance_worked_examples():
    # toy-on-peg: 60 s of 120, 3 of 3 segments -> 0.5; 2 of 3 -> 1/3
    assert performance("segments", 60.0, 120.0, segments=3, segments_total=3) == pytest.approx(0.5)
    assert performance("segments", 60.0, 120.0, segments=2, segments_total=3) == pytest.approx(1 / 3)
    # pouring timed out: t = t_max -> 0
    assert performance("segments", 120.0, 120.0, segments=4, segments_total=4) == 0.0
    # stirring: 30 s, 5 edge hits of e_max 20 -> 0.75 * 0.75
    assert performance("edge_hits", 30.0, 120.0, edge_hits=5, e_max=20) == pytest.approx(0.5625)
    # e clipped to e_max: 25 hits count as 20 -> 0, never negative
    assert performance("edge_hits", 30.0, 120.0, edge_hits=25, e_max=20) == 0.0


def _score(state, prof, elapsed, finish, segments, total, rule="t_max", hits=0):
    return score_trial(state=state, kind="trial", proficiency=prof, elapsed_s=elapsed, finish_s=finish, segments=segments,
                       segments_total=total, edge_hits=hits, e_max=20, t_max_s=120.0, unfinished=rule)


def test_score_rules_both_readings_of_section_5_4():
    # finished: t is the last segment's time under either rule
    for rule in ("t_max", "end_time"):
        assert _score("completed", "segments", 50.0, 48.0, 3, 3, rule).t_s == 48.0
        assert _score("timed_out", "segments", 120.0, None, 2, 3, rule).t_s == 120.0
        assert not _score("aborted", "segments", 50.0, None, 3, 3, rule).scored
        assert _score("aborted", "segments", 50.0, None, 3, 3, rule).p is None
    # unfinished (failed, or an old 'completed' stopped early): t_max -> p = 0; end_time -> partial credit
    for state in ("failed", "completed"):
        assert _score(state, "segments", 2.5, None, 2, 3).p == 0.0
        assert _score(state, "segments", 2.5, None, 2, 3, "end_time").p == ((120 - 2.5) / 120) * (2 / 3)
        assert _score(state, "edge_hits", 50.0, None, 0, 1).p == 0.0  # laps unfinished: same rule as segments
        assert _score(state, "edge_hits", 50.0, None, 0, 1, "end_time", hits=5).p == (70 / 120) * (15 / 20)
    with pytest.raises(ValueError, match="t_max, end_time"):
        _score("failed", "segments", 2.5, None, 2, 3, "half")


def _rows(path):
    return list(csv.DictReader(io.StringIO(path.read_text())))


def test_session_csvs(tmp_path):
    clock = FakeClock()
    with Session.create(tmp_path / "s", seed=21, clock=clock, practice="once") as s:
        p = s.register_participant("P01")
        s.register_participant("P02")
        run_trial_to_end(s, clock, "P01")                      # practice: no p
        first = run_trial_to_end(s, clock, "P01", after_s=30)  # all segments in 30 s
        info = s.start("P01")
        clock.advance(5)
        s.tick()
        clock.advance(121)
        s.tick()                                               # timed out
        info = s.start("P01")
        s.abort("robot fault")                                 # aborted: no p
        trials_csv = tmp_path / "s" / "summaries" / "trials.csv"
        rows = _rows(trials_csv)
    assert [(r["kind"], r["number"], r["state"]) for r in rows] == [
        ("practice", "0", "completed"), ("trial", "1", "completed"), ("trial", "2", "timed_out"), ("trial", "3", "aborted")]
    assert all(r["participant"] == "P01" and r["condition"] == p.condition for r in rows)
    practice, done, timed_out, aborted = rows
    assert practice["p"] == "" and aborted["p"] == ""
    task = p.task_order[0]
    if task == "stirring":
        expected = performance("edge_hits", 30.0, 120.0, edge_hits=0)
    else:
        expected = performance("segments", 30.0, 120.0, segments=1, segments_total=1)
    assert float(done["time_s"]) == pytest.approx(30.0) and float(done["p"]) == expected  # full precision
    assert float(timed_out["time_s"]) == 120.0 and float(timed_out["p"]) == 0.0
    assert done["finished"] == "1" and timed_out["finished"] == "0"
    parts = _rows(tmp_path / "s" / "summaries" / "participants.csv")
    assert [r["participant"] for r in parts] == ["P01", "P02"]
    assert parts[0]["task_order"].split() == list(p.task_order) and int(parts[0]["seed"]) == p.seed
    # Atomic writes leave no temporary files behind.
    assert sorted(x.name for x in (tmp_path / "s" / "summaries").iterdir()) == [
        "codebook.csv", "codebook.md", "participants.csv", "questionnaire.csv", "trials.csv"]
