import json
import time

import pytest
from mcap.reader import make_reader

from bus import Event, MemoryTransport, RigKeys
from bus.clock_sync import ClockProbe, ClockResponder
from server import FakeClock, RecorderError, Session, TrialRecorder, read_trial_log
from server_helpers import one_of_each

KEYS = RigKeys("default")


def test_every_stream_and_event_is_recorded_with_json_schemas(tmp_path):
    transport = MemoryTransport()
    clock = FakeClock()
    path = tmp_path / "trial.mcap"
    # The raw channels alone (the Foxglove scene beside them: tests/server/test_foxglove_log.py).
    with TrialRecorder(path, transport=transport, keys=KEYS, clock=clock, metadata={"task": "stirring"},
                       foxglove=False) as rec:
        for key, payload in one_of_each(KEYS).items():
            transport.publish(key, payload)
            clock.advance(0.01)
        transport.publish(KEYS.heartbeat("server", "console"), b'{"seq": 1}')  # a liveliness signal: not recorded
        responder, probe = ClockResponder(transport, KEYS, "hubo/arm"), ClockProbe(transport, KEYS, "server/session")
        probe.ping()  # one clock/ping and its clock/pong: the hosts' clock offsets, typed
        probe.close()
        responder.close()
        rec.record_event(Event(kind="trial.start", source="server/session"))
    expected = {"/mocap/hand", "/mocap/gizmo", "/robot/command", "/robot/state", "/solver/state",
                "/trial/control", "/events", "/server/events", "/clock/ping", "/clock/pong"}
    # Read with the mcap library directly: summary, schemas, JSON messages.
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert {c.topic for c in summary.channels.values()} == expected
        assert all(c.message_encoding == "json" for c in summary.channels.values())
        assert all(s.encoding == "jsonschema" for s in summary.schemas.values())
        messages = list(reader.iter_messages())
    assert len(messages) == len(expected)
    log = read_trial_log(path)
    assert log.complete and log.topics() == expected
    assert log.metadata["sdc.trial"] == {"task": "stirring"}
    hand = log.on("/mocap/hand")[0].data
    assert hand["valid"] is True and hand["position"] == pytest.approx([0.1, 0.2, 0.3])
    assert log.on("/mocap/gizmo")[0].data["position"] is None
    assert log.on("/robot/command")[0].data["gripper"] == 0.5
    assert log.on("/robot/state")[0].data["hold_reason"] == "WATCHDOG"
    assert len(log.on("/solver/state")[0].data["particles"]) == 30
    assert log.on("/trial/control")[0].data["action"] == "gripper"
    assert log.on("/events")[0].data["kind"] == "hubo.hold"
    pong = log.on("/clock/pong")[0].data
    assert pong["responder"] == "hubo/arm" and pong["asker"] == "server/session" and pong["t2"] >= pong["t1"] - 10**9
    # One clock: receive times are the fake clock's steps; the source time is publish_time.
    times = [m.log_time for m in log.messages if m.topic not in ("/server/events", "/clock/ping", "/clock/pong")]
    assert [b - a for a, b in zip(times, times[1:])] == [10_000_000] * 6
    assert log.on("/mocap/hand")[0].publish_time == json.loads(json.dumps(hand))["t_ns"]
    # The schemas are self-contained JSON Schema objects naming every field of their messages.
    assert set(log.schemas["sdc.HandSample"]["properties"]) == {"seq", "t_ns", "valid", "position", "quaternion"}
    for m in log.messages:
        schema = log.schemas[m.schema_name]
        assert "$ref" not in json.dumps(schema) and schema["type"] == "object"
        assert set(m.data) <= set(schema["properties"]), m.topic
        assert set(schema.get("required", [])) <= set(m.data), m.topic


def test_malformed_payloads_are_counted_not_fatal(tmp_path):
    transport = MemoryTransport()
    rec = TrialRecorder(tmp_path / "t.mcap", transport=transport, keys=KEYS, clock=FakeClock()).start()
    transport.publish(KEYS.robot_state, b"\x00garbage")
    transport.publish(KEYS.events, b"{not json")
    transport.publish(KEYS.solver_state, b"SD" + bytes(200))
    transport.publish(KEYS.mocap_hand, one_of_each(KEYS)[KEYS.mocap_hand])
    transport.publish(KEYS.key("new/stream"), b"\x01\x02")
    rec.close()
    assert rec.malformed == {KEYS.robot_state: 1, KEYS.events: 1, KEYS.solver_state: 1}
    log = read_trial_log(tmp_path / "t.mcap")
    rejected = log.on("/recorder/rejected")
    assert [m.data["key"] for m in rejected] == [KEYS.robot_state, KEYS.events, KEYS.solver_state]
    assert "WireError" in rejected[0].data["reason"]
    assert len(log.on("/mocap/hand")) == 1
    assert log.on("/new/stream")[0].data["size"] == 2


def test_the_writer_flushes_on_its_own_within_the_interval(tmp_path):
    transport = MemoryTransport()
    path = tmp_path / "t.mcap"
    rec = TrialRecorder(path, transport=transport, keys=KEYS, flush_interval_s=0.1, fsync=False).start()
    transport.publish(KEYS.mocap_hand, one_of_each(KEYS)[KEYS.mocap_hand])
    deadline = time.monotonic() + 2.0
    while time.monotonic() < deadline and not read_trial_log(path).on("/mocap/hand"):
        time.sleep(0.02)
    log = read_trial_log(path)  # still open: no summary section yet, read up to the last flush
    assert not log.complete and len(log.on("/mocap/hand")) == 1
    rec.close()
    assert read_trial_log(path).complete


def test_a_log_is_never_overwritten(tmp_path):
    (tmp_path / "t.mcap").write_bytes(b"old")
    with pytest.raises(RecorderError, match="never overwritten"):
        TrialRecorder(tmp_path / "t.mcap").start()
    with pytest.raises(RecorderError, match=r"\(0, 1\]"):
        TrialRecorder(tmp_path / "u.mcap", flush_interval_s=2.0)


def test_session_trial_log_holds_rig_streams_server_events_and_the_summary(tmp_path):
    rig = MemoryTransport()
    server_bus = MemoryTransport(rig.hub)
    clock = FakeClock()
    with Session.create(tmp_path / "s", seed=2, clock=clock, transport=server_bus, practice="none") as s:
        s.register_participant("P01")
        info = s.start("P01")
        clock.advance(5)
        s.tick()
        for key, payload in one_of_each(KEYS).items():
            rig.publish(key, payload)
        clock.advance(3)
        s.mark_segment()
        s.add_note("block slipped once")
        clock.advance(2)
        s.fail("the block fell")
        log = read_trial_log(tmp_path / "s" / s.trial(info.id).log_path)
    kinds = [m.data["kind"] for m in log.on("/server/events")]
    assert kinds == ["trial.countdown", "trial.start", "trial.segment", "trial.note", "trial.fail"]
    # The server's own events are not duplicated from the bus onto /events.
    assert [m.data["source"] for m in log.on("/events")] == ["hubo/arm"]
    assert [m.data["action"] for m in log.on("/trial/control")] == ["start", "gripper", "stop"]
    summary = log.on("/trial/summary")[0].data
    assert summary["state"] == "failed" and summary["segments_completed"] == 1 and summary["elapsed_s"] == 5.0
    # Server events are on the session clock: start 5 s after the countdown, stop 5 s after the start.
    t = {m.data["kind"]: m.log_time for m in log.on("/server/events")}
    assert t["trial.start"] - t["trial.countdown"] == 5 * 10**9 and t["trial.fail"] - t["trial.start"] == 5 * 10**9
    assert log.metadata["sdc.trial"]["participant"] == "P01"
