"""Issue 13 (1, 6): trial outcomes that say what happened, one scoring rule, and recovery without holes."""

import csv
import io
import logging
import re
import shutil
import sqlite3
from pathlib import Path

import pytest
import yaml

from bus import Event, MemoryTransport, RigKeys, TrialControl
from server import FakeClock, SCHEMA_VERSION, Session, TrialState, TrialStateError
from server_helpers import PAPER

V1_SESSION = Path(__file__).parent / "data" / "session-v1.sqlite3"
"""A session database written by the previous version (schema 1, before this issue): participant P01
(stirring first), a practice, trial 1 stopped by the experimenter after 2.5 s with its lap not done
(stored 'completed'), trial 2 all segments in 50 s, trial 3 running when the process died."""


def _toy_study(tmp_path, **measures) -> Path:
    data = yaml.safe_load(PAPER.read_text())
    data["tasks"] = {"toy_on_peg": data["tasks"]["toy_on_peg"]}
    data["measures"] = {**data["measures"], **measures}
    data["practice"] = "none"
    path = tmp_path / "toy.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _rows(directory) -> list[dict]:
    return list(csv.DictReader(io.StringIO((Path(directory) / "summaries" / "trials.csv").read_text())))


def _run(s, clock, segments_at, end):
    s.start("P01")
    clock.advance(5)
    s.tick()
    t = 0.0
    for at in segments_at:
        clock.advance(at - t)
        t = at
        info = s.mark_segment()
    if end is not None:
        clock.advance(end[1] - t)
        info = getattr(s, end[0])()
    return info


def test_a_failed_trial_scores_zero_under_the_default_rule_and_a_full_one_scores_its_time(tmp_path):
    # The case: 2 of 3 segments, ended 2.5 s in. Old code: 'completed', p = 0.643 > 0.5 of a full 60 s trial.
    clock = FakeClock()
    with Session.create(tmp_path / "s", _toy_study(tmp_path), seed=1, clock=clock) as s:
        s.register_participant("P01")
        with pytest.raises(TrialStateError, match="2 of 3 segments are done"):
            _run(s, clock, [1.0, 2.0], ("stop", 2.5))
        failed = s.fail("the block fell off the table")
        full = _run(s, clock, [20.0, 40.0, 60.0], None)
    assert failed.state == TrialState.FAILED and full.state == TrialState.COMPLETED
    failed_row, full_row = _rows(tmp_path / "s")
    assert (failed_row["state"], failed_row["scored"], failed_row["finished"]) == ("failed", "1", "0")
    assert float(failed_row["elapsed_s"]) == 2.5 and failed_row["segments_completed"] == "2"  # raw values kept
    assert float(failed_row["time_s"]) == 120.0 and float(failed_row["p"]) == 0.0
    assert failed_row["unfinished_rule"] == "t_max"
    assert float(full_row["p"]) == 0.5 and float(full_row["time_s"]) == 60.0
    assert int(failed_row["trial_id"]) == failed.id and int(full_row["trial_id"]) == full.id


def test_the_end_time_rule_gives_the_segments_partial_credit(tmp_path):
    clock = FakeClock()
    with Session.create(tmp_path / "s", _toy_study(tmp_path, unfinished_time="end_time"), seed=1, clock=clock) as s:
        s.register_participant("P01")
        _run(s, clock, [1.0, 2.0], ("fail", 2.5))
        clock.advance(1)
    (row,) = _rows(tmp_path / "s")
    assert row["unfinished_rule"] == "end_time" and float(row["time_s"]) == 2.5
    assert float(row["p"]) == ((120.0 - 2.5) / 120.0) * (2 / 3)  # exact: full precision in the CSV


def test_practice_cannot_be_failed_and_abort_is_not_scored(tmp_path):
    clock = FakeClock()
    data = yaml.safe_load(_toy_study(tmp_path).read_text())
    data["practice"] = "once"
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    with Session.create(tmp_path / "s", path, seed=1, clock=clock) as s:
        s.register_participant("P01")
        s.start("P01")
        clock.advance(6)
        with pytest.raises(TrialStateError, match="practice phase is not scored"):
            s.fail()
        practice = s.stop("experimenter: the participant is comfortable")
        assert practice.state == TrialState.COMPLETED and practice.practice == "free_space"
        _run(s, clock, [1.0], ("abort", 3.0))
    rows = _rows(tmp_path / "s")
    assert [(r["kind"], r["state"], r["scored"], r["p"]) for r in rows] == [
        ("practice", "completed", "0", ""), ("trial", "aborted", "0", "")]


def test_a_session_file_of_the_previous_version_opens_and_its_crash_leaves_no_holes(tmp_path, caplog):
    directory = tmp_path / "old"
    directory.mkdir()
    shutil.copy(V1_SESSION, directory / "session.sqlite3")
    hub = MemoryTransport()
    seen = []
    hub.subscribe(RigKeys("default").events, lambda key, payload: seen.append(Event.from_bytes(payload)))
    with caplog.at_level(logging.WARNING, logger="server.session"):
        s = Session.open(directory, clock=FakeClock(), transport=MemoryTransport(hub.hub))
    try:
        db = sqlite3.connect(directory / "session.sqlite3")
        assert db.execute("PRAGMA user_version").fetchone()[0] == SCHEMA_VERSION == 2
        states = db.execute("SELECT id, state, ended_unix_ns IS NOT NULL, elapsed_s FROM trials ORDER BY id").fetchall()
        assert [r[:3] for r in states] == [(1, "completed", 1), (2, "completed", 1), (3, "completed", 1),
                                           (4, "interrupted", 1)]
        interrupted = s.trial(4)
        # Its end time is the last sign of it (the edge hit 3 s into control), not the moment of reopening.
        assert interrupted.elapsed_s == pytest.approx(3.0) and interrupted.ended_unix_ns >= interrupted.started_unix_ns
        events = s.trial_events(4)
        assert events[-1]["kind"] == "trial.interrupted"
        detail = events[-1]["detail"]
        assert set(detail) == {"participant", "task", "trial", "attempt", "trial_id", "reason", "peer",
                               "found_after_restart", "elapsed_s"}
        assert detail["trial_id"] == 4 and detail["found_after_restart"] is True and detail["peer"] is None
        on_bus = [e for e in seen if e.kind == "trial.interrupted"]
        assert len(on_bus) == 1 and on_bus[0].detail == detail
        # A readable message: no raw unix_ns anywhere a person reads.
        raw_ns = re.compile(r"unix_ns|\d{16,}")
        for text in (interrupted.end_reason, caplog.text, on_bus[0].message):
            assert not raw_ns.search(text), text
        assert "UTC" in interrupted.end_reason and "3.0 s into control" in interrupted.end_reason
        # The old early stop (lap not done, stored 'completed') is scored as unfinished; the slot is offered again.
        rows = {int(r["trial_id"]): r for r in _rows(directory)}
        assert rows[2]["finished"] == "0" and float(rows[2]["p"]) == 0.0 and rows[3]["finished"] == "1"
        assert float(rows[3]["p"]) == (70 / 120) * 1.0
        assert s.next_slot("P01").number == 3
        again = s.start("P01")
        assert again.id == 5 and again.attempt == 2
    finally:
        s.close()


def test_interrupt_live_ends_the_trial_and_tells_the_rig(tmp_path):
    hub = MemoryTransport()
    controls, events = [], []
    keys = RigKeys("default")
    hub.subscribe(keys.trial_control, lambda k, p: controls.append(TrialControl.from_bytes(p)))
    hub.subscribe(keys.events, lambda k, p: events.append(Event.from_bytes(p)))
    clock = FakeClock()
    with Session.create(tmp_path / "s", _toy_study(tmp_path), seed=1, clock=clock,
                        transport=MemoryTransport(hub.hub)) as s:
        s.register_participant("P01")
        info = _run(s, clock, [4.0], None)
        clock.advance(1.5)
        out = s.interrupt("the solver stopped answering (liveliness lost)", peer="solver/main")
        assert out.state == TrialState.INTERRUPTED and out.elapsed_s == 5.5 and out.ended_unix_ns is not None
        assert s.next_slot("P01").number == info.number  # offered again
        stored = s.trial_events(out.id)[-1]
        assert stored["kind"] == "trial.interrupted" and stored["detail"]["peer"] == "solver/main"
        assert s.interrupt("again") is None  # nothing in progress
    assert controls[-1].action == "abort"
    live = [e for e in events if e.kind == "trial.interrupted"]
    assert len(live) == 1 and live[0].detail["reason"].startswith("the solver stopped answering")
    assert live[0].detail["found_after_restart"] is False and live[0].level == "warning"
