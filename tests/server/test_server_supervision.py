"""The session server's liveliness and supervision (issue 11): its token, refusing a start while a rig
process is not alive, and a trial interrupted when one is lost (or when the solver reports it)."""

from __future__ import annotations

from bus import Event, RigKeys
from bus.memory import MemoryHub, MemoryTransport
from server import FakeClock, Session
from server.supervision import RigSupervision
from server.trial_machine import TrialState

KEYS = RigKeys("default")
REQUIRED = (("hubo", "arm"), ("solver", "main"), ("mocap", "hand"))


def _setup(tmp_path):
    hub = MemoryHub()
    server_bus, rig_bus = MemoryTransport(hub), MemoryTransport(hub)
    clock = FakeClock()
    session = Session.create(tmp_path / "s", "paper_hri2018", seed=3, practice="none", clock=clock, transport=server_bus)
    supervision = RigSupervision(session, server_bus, KEYS, REQUIRED)
    events: list[Event] = []
    rig_bus.subscribe(KEYS.events, lambda k, p: events.append(Event.from_bytes(p)))
    session.register_participant("P01")
    return session, supervision, rig_bus, clock, events


def test_the_server_is_alive_on_the_bus_and_refuses_a_start_while_a_rig_process_is_missing(tmp_path):
    session, supervision, rig_bus, clock, events = _setup(tmp_path)
    try:
        seen = []
        rig_bus.watch_liveliness(KEYS.alive_all, lambda key, alive: seen.append((key, alive)))
        assert (KEYS.alive("server", "console"), True) in seen
        tokens = [rig_bus.declare_liveliness(KEYS.alive(r, n)) for r, n in REQUIRED[:2]]
        try:
            session.start("P01")
            raise AssertionError("a start without the mocap bridge was accepted")
        except Exception as exc:  # TrialStateError
            assert "mocap/hand is not alive" in str(exc), exc
        assert session.active_trial is None
        tokens.append(rig_bus.declare_liveliness(KEYS.alive("mocap", "hand")))
        assert session.start("P01").state == TrialState.COUNTDOWN
    finally:
        supervision.close()
        session.close()


def test_a_rig_process_lost_mid_trial_ends_the_trial_as_interrupted_and_says_which(tmp_path):
    session, supervision, rig_bus, clock, events = _setup(tmp_path)
    try:
        tokens = {r: rig_bus.declare_liveliness(KEYS.alive(r, n)) for r, n in REQUIRED}
        info = session.start("P01")
        clock.advance(6.0)
        session.tick()
        assert session.active_trial.state == TrialState.RUNNING
        tokens["solver"].close()
        assert session.active_trial is None
        ended = session.trial(info.id)
        assert ended.state == TrialState.INTERRUPTED and "solver/main lost" in ended.end_reason
        published = [e for e in events if e.kind == "trial.interrupted" and e.source == session.source]
        assert published and published[-1].level == "warning"
        assert session.next_slot("P01").number == info.number, "an interrupted trial is offered again"
    finally:
        supervision.close()
        session.close()


def test_the_solvers_trial_interrupted_event_ends_the_trial_as_interrupted(tmp_path):
    session, supervision, rig_bus, clock, events = _setup(tmp_path)
    try:
        tokens = [rig_bus.declare_liveliness(KEYS.alive(r, n)) for r, n in REQUIRED]
        info = session.start("P01")
        clock.advance(6.0)
        session.tick()
        rig_bus.publish(KEYS.events, Event(kind="trial.interrupted", source="solver/main", level="error",
                                           detail={"reason": "hubo/arm lost"}).to_bytes())
        session.tick()
        ended = session.trial(info.id)
        assert ended.state == TrialState.INTERRUPTED and "hubo/arm lost" in ended.end_reason
        assert len(tokens) == 3
    finally:
        supervision.close()
        session.close()
