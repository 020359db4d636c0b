import pytest

from bus import Event, MemoryHub, MemoryTransport, TrialControl
from server import (
    RIG_EDGE_HIT, RIG_SEGMENT_COMPLETE, FakeClock, ImmutableTrialError, Session, TrialState, TrialStateError,
    check_transition,
)
from server_helpers import run_trial_to_end


@pytest.fixture
def session(tmp_path):
    clock = FakeClock()
    s = Session.create(tmp_path / "s", seed=11, clock=clock, practice="none")
    s.clock_ = clock
    s.register_participant("P01")
    yield s
    s.close()


def _running(session):
    info = session.start("P01")
    session.clock_.advance(info.countdown_s)
    session.tick()
    return session.active_trial


def test_countdown_lasts_countdown_s_then_control_starts(session):
    info = session.start("P01")
    assert info.state == TrialState.COUNTDOWN and info.number == 1
    session.clock_.advance(4.99)
    session.tick()
    assert session.active_trial.state == TrialState.COUNTDOWN
    assert session.countdown_remaining() == pytest.approx(0.01)
    session.clock_.advance(0.01)
    session.tick()
    assert session.active_trial.state == TrialState.RUNNING
    assert session.elapsed() == 0.0


def test_the_limit_stops_the_trial_at_120_s_even_when_polled_late(session):
    _running(session)
    session.clock_.advance(119.99)
    assert session.tick() == [] and session.active_trial.state == TrialState.RUNNING
    session.clock_.advance(7.0)  # the console's tick came late
    changed = session.tick()
    assert [c.state for c in changed] == [TrialState.TIMED_OUT]
    t = session.trials("P01")[0]
    assert t.state == TrialState.TIMED_OUT and t.elapsed_s == 120.0 and t.end_reason == "time limit"
    assert t.ended_unix_ns - t.started_unix_ns == 120 * 10**9
    assert session.active_trial is None


def test_practice_limit_is_240_s(tmp_path):
    clock = FakeClock()
    with Session.create(tmp_path / "p", seed=1, clock=clock) as s:
        s.register_participant("P01")
        info = s.start("P01")
        assert info.kind == "practice" and info.time_limit_s == 240.0
        clock.advance(5 + 239.0)
        s.tick()
        assert s.active_trial.state == TrialState.RUNNING
        clock.advance(1.0)
        s.tick()
        assert s.trials("P01")[0].state == TrialState.TIMED_OUT


def test_cannot_start_while_another_trial_runs(session):
    _running(session)
    with pytest.raises(TrialStateError, match=r"cannot start trial 2 of \w+: trial 1 of \w+ \(P01\) is running"):
        session.start("P01", session.active_trial.task, 2)
    session.register_participant("P02")
    with pytest.raises(TrialStateError, match="is running"):
        session.start("P02")


def test_cannot_start_out_of_order(session):
    task = session.next_slot("P01").task
    with pytest.raises(TrialStateError, match=f"cannot start trial 3 of {task} for P01: trial 1 of {task} comes first"):
        session.start("P01", task, 3)


def test_illegal_transitions_are_refused(session):
    with pytest.raises(TrialStateError, match="no trial is in progress"):
        session.stop()
    session.start("P01")
    with pytest.raises(TrialStateError, match="it is countdown"):
        session.stop()
    with pytest.raises(TrialStateError, match="control has not started"):
        session.mark_segment()
    with pytest.raises(ImmutableTrialError, match="has ended"):
        check_transition("trial 1 of x", TrialState.COMPLETED, TrialState.ABORTED)
    with pytest.raises(TrialStateError, match="allowed next"):
        check_transition("trial 1 of x", TrialState.PENDING, TrialState.RUNNING)


def test_abort_during_countdown_offers_the_same_trial_again(session):
    first = session.start("P01")
    session.clock_.advance(2)
    aborted = session.abort("participant not ready")
    assert aborted.state == TrialState.ABORTED and aborted.end_reason == "participant not ready"
    again = session.start("P01")
    assert (again.task, again.number, again.attempt) == (first.task, first.number, 2)
    assert again.log_path != first.log_path


def test_estop_ends_the_trial_and_the_slot_is_offered_again(session):
    info = _running(session)
    session.clock_.advance(3)
    out = session.estop("hand slipped")
    assert out.state == TrialState.ESTOPPED and out.elapsed_s == 3.0
    assert session.next_slot("P01").number == info.number


def test_last_segment_completes_the_trial_at_its_time(session):
    info = _running(session)
    for k in range(info.segments_total):
        session.clock_.advance(4.0)
        out = session.mark_segment()
    assert out.state == TrialState.COMPLETED and out.finish_s == pytest.approx(4.0 * info.segments_total)
    assert out.segments_completed == out.segments_total
    kinds = [e["kind"] for e in session.trial_events(out.id)]
    assert kinds == ["trial.segment"] * info.segments_total
    assert session.next_slot("P01").number == 2


def test_a_trial_with_segments_to_do_is_not_stopped_as_completed(session):
    # Issue 13 (1): the old stop() stored an early stop as 'completed' and scored its segments.
    info = _running(session)
    session.clock_.advance(2.5)
    if info.segments_total > 1:
        session.mark_segment()
    with pytest.raises(TrialStateError, match=r"as completed: \d of \d segments are done; mark the segments .* failed .* abort"):
        session.stop()
    session.clock_.advance(10)
    out = session.fail("the block fell off the table")
    assert out.state == TrialState.FAILED and out.elapsed_s == 12.5 and out.end_reason == "the block fell off the table"
    assert session.next_slot("P01").number == info.number + 1  # failed is done: the slot has its result


def test_edge_hits_only_where_the_task_has_an_edge_band(tmp_path):
    clock = FakeClock()
    with Session.create(tmp_path / "e", seed=4, clock=clock, practice="none") as s:
        p = s.register_participant("P01")
        for task in p.task_order:
            info = s.start("P01")
            clock.advance(5)
            s.tick()
            if task == "stirring":
                s.mark_edge_hit()
                s.mark_edge_hit()
                assert s.active_trial.edge_hits == 2
            else:
                with pytest.raises(TrialStateError, match="has no edge band"):
                    s.mark_edge_hit()
            s.abort("next task please")
            # skip through the rest of this task
            for _ in range(6):
                run_trial_to_end(s, clock, "P01")
            assert s.next_slot("P01") is None or s.next_slot("P01").task != task


def test_rig_events_mark_segments_and_the_server_tells_the_rig(tmp_path):
    hub = MemoryHub()
    clock = FakeClock()
    rig, server_bus = MemoryTransport(hub), MemoryTransport(hub)
    controls = []
    rig.subscribe("sdc/default/trial/control", lambda k, b: controls.append(TrialControl.from_bytes(b)))
    with Session.create(tmp_path / "r", seed=5, clock=clock, transport=server_bus, practice="none") as s:
        s.register_participant("P01")
        info = s.start("P01")
        clock.advance(5)
        s.tick()
        assert [c.action for c in controls] == ["start"]
        assert controls[0].task == info.task and controls[0].trial == 1 and controls[0].participant == "P01"
        assert controls[0].condition == s.participant("P01").condition
        for k in range(info.segments_total):
            clock.advance(2)
            rig.publish("sdc/default/events",
                        Event(kind=RIG_SEGMENT_COMPLETE, source="solver/main", detail={"segment": k}).to_bytes())
        rig.publish("sdc/default/events", Event(kind=RIG_EDGE_HIT, source="solver/main").to_bytes())  # no edge band
        s.tick()
        t = s.trials("P01")[0]
        assert t.state == TrialState.COMPLETED and t.segments_completed == t.segments_total
        assert t.finish_s == pytest.approx(2.0 * t.segments_total)
        assert {e["source"] for e in s.trial_events(t.id)} == {"rig:solver/main"}
        assert controls[-1].action == "stop"


def _rig_session(tmp_path, name):
    hub = MemoryHub()
    clock = FakeClock()
    rig, server_bus = MemoryTransport(hub), MemoryTransport(hub)
    s = Session.create(tmp_path / name, seed=5, clock=clock, transport=server_bus, practice="none")
    s.register_participant("P01")
    return s, rig, clock


def test_segment_events_lost_on_the_way_are_inferred_from_the_next_one_and_the_trial_completes(tmp_path):
    """A lost segment.complete (a link outage, a dropped misrouted sample) made every later one refused
    ("segment 1 ... segment 0 is the current one"): the trial ran to its time limit although the person
    had finished it. The rig's task machine is the authority: the missing ones are marked, flagged inferred."""
    s, rig, clock = _rig_session(tmp_path, "lost")
    with s:
        info = s.start("P01")
        clock.advance(5)
        s.tick()
        total = info.segments_total
        assert total >= 2
        clock.advance(2)
        rig.publish("sdc/default/events", Event(kind=RIG_SEGMENT_COMPLETE, source="solver/main", detail={"segment": 1}).to_bytes())
        s.tick()
        assert s.active_trial.segments_completed == 2
        clock.advance(2)  # the last segment's own event is lost too; the rig's trial.completed arrives
        rig.publish("sdc/default/events", Event(kind="trial.completed", source="solver/main",
                                                detail={"task": info.task, "trial": info.number, "segments": total}).to_bytes())
        s.tick()
        t = s.trials("P01")[0]
        assert t.state == TrialState.COMPLETED and t.segments_completed == total
        events = [e for e in s.trial_events(t.id) if e["kind"] == "trial.segment"]
        inferred = [e["detail"]["segment"] for e in events if "inferred" in e["detail"]]
        assert inferred == [0] + list(range(2, total)), events


def test_a_completion_for_another_trial_or_a_stale_segment_changes_nothing(tmp_path):
    s, rig, clock = _rig_session(tmp_path, "other")
    with s:
        info = s.start("P01")
        clock.advance(5)
        s.tick()
        rig.publish("sdc/default/events", Event(kind="trial.completed", source="solver/main",
                                                detail={"task": info.task, "trial": info.number + 1, "segments": 3}).to_bytes())
        rig.publish("sdc/default/events", Event(kind=RIG_SEGMENT_COMPLETE, source="solver/main", detail={"segment": 0}).to_bytes())
        rig.publish("sdc/default/events", Event(kind=RIG_SEGMENT_COMPLETE, source="solver/main", detail={"segment": 0}).to_bytes())
        s.tick()
        assert s.active_trial.segments_completed == 1 and s.active_trial.state == TrialState.RUNNING


def test_edge_hits_lost_on_the_way_are_inferred_from_the_rigs_count(tmp_path):
    s, rig, clock = _rig_session(tmp_path, "edges")
    with s:
        while s.next_slot("P01").task != "stirring":
            run_trial_to_end(s, clock, "P01")
        s.start("P01")
        clock.advance(5)
        s.tick()
        s.mark_edge_hit()  # the experimenter's own mark is not the rig's count
        for hits in (1, 4):  # hits 2 and 3 never arrived
            rig.publish("sdc/default/events", Event(kind=RIG_EDGE_HIT, source="solver/main", detail={"hits": hits}).to_bytes())
        s.tick()
        a = s.active_trial
        assert a.edge_hits == 5
        inferred = [e for e in s.trial_events(a.id) if e["kind"] == "trial.edge_hit" and "inferred" in e["detail"]]
        assert len(inferred) == 2
