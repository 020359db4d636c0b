"""Rig events that never arrived are found from the senders' event numbers and written into the trial's record."""

from __future__ import annotations

from bus import Event, MemoryHub, MemoryTransport
from bus.reporter import EventReporter
from bus import RigKeys
from server import FakeClock, Session
from server.event_gaps import EventGaps


def test_gaps_late_arrivals_and_restarts():
    gaps = EventGaps()
    for seq in (1, 2, 5, 3):  # 3 and 4 skipped; 3 arrives late after all
        gaps.saw("solver/main", seq, at=10.0)
    gaps.saw("hubo/arm", None, at=10.0)  # a sender that does not count
    assert gaps.lost_since(0.0) == {"solver/main": 1}
    gaps.saw("solver/main", 1, at=20.0)  # not above 5 and not missing: the solver restarted
    gaps.saw("solver/main", 4, at=21.0)  # the new count's 2 and 3 missing; the old 4 stays lost
    assert gaps.lost_since(0.0) == {"solver/main": 3} and gaps.lost_since(15.0) == {"solver/main": 2}


def test_every_reporter_of_a_source_numbers_its_events_in_one_count():
    hub = MemoryHub()
    bus, listener = MemoryTransport(hub), MemoryTransport(hub)
    keys = RigKeys("gaps")
    seen = []
    listener.subscribe(keys.events, lambda k, p: seen.append(Event.from_bytes(p)))
    a, b = EventReporter(bus, keys, "tool/gaps-test"), EventReporter(bus, keys, "tool/gaps-test")
    a.event("tool.one")
    b.event("tool.two")
    a.rejected(keys.robot_command, "bad")
    seqs = [e.seq for e in seen]
    assert seqs == sorted(seqs) and len(set(seqs)) == 3 and seqs[-1] - seqs[0] == 2


def test_a_trial_whose_rig_events_had_holes_says_so_in_its_record(tmp_path):
    hub = MemoryHub()
    clock = FakeClock()
    rig, server_bus = MemoryTransport(hub), MemoryTransport(hub)
    with Session.create(tmp_path / "s", seed=5, clock=clock, transport=server_bus, practice="none") as s:
        s.register_participant("P01")
        info = s.start("P01")
        clock.advance(5)
        s.tick()
        for seq in (40, 41, 44):  # 42 and 43 lost on the way (a link down past the lease)
            rig.publish("sdc/default/events", Event(kind="solver.hold", source="solver/main", level="warning", seq=seq).to_bytes())
        clock.advance(1)
        s.tick()
        s.abort("experimenter")
        events = [e for e in s.trial_events(info.id) if e["kind"] == "rig.events_lost"]
        assert len(events) == 1 and events[0]["detail"] == {"lost": {"solver/main": 2}, "total": 2}
        nxt = s.start("P01")  # the next trial starts clean: its record names only its own holes
        clock.advance(5)
        s.tick()
        rig.publish("sdc/default/events", Event(kind="solver.hold", source="solver/main", level="warning", seq=45).to_bytes())
        s.tick()
        s.abort("experimenter")
        assert not [e for e in s.trial_events(nxt.id) if e["kind"] == "rig.events_lost"]
