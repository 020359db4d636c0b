"""Issue 14: the live rig in Foxglove (console/foxglove_live.py): a real foxglove-sdk WebSocket server on
loopback, a client speaking Foxglove's WebSocket protocol (subprotocol foxglove.sdk.v1) receives the
advertised channels with Foxglove's schemas and, once subscribed, the arm's frames as they are logged."""

from __future__ import annotations

import json
import struct
import time

import numpy as np
import pytest

from websockets.sync.client import connect

from bus import JointState, SolverState, now_ns
from console.foxglove_live import FoxgloveLive
from server.foxglove_log import FOXGLOVE_CHANNELS, foxglove_schema
from solver.robot import load_arm_model
from studies import load_study

from console_helpers import free_port


def _json_until(ws, op: str, timeout_s: float = 10.0) -> dict:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        frame = ws.recv(timeout=timeout_s)
        if isinstance(frame, str) and json.loads(frame).get("op") == op:
            return json.loads(frame)
    raise AssertionError(f"no {op} within {timeout_s} s")


def test_a_foxglove_client_sees_the_channels_and_the_arm_live():
    port = free_port()
    live = FoxgloveLive("127.0.0.1", port)
    try:
        assert live.port == port
        live.show_task(load_study(), "toy_on_peg")
        with connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"]) as ws:
            assert _json_until(ws, "serverInfo")["name"] == "sdc rig"
            channels = []
            deadline = time.monotonic() + 10
            while {c["topic"] for c in channels} != {s.topic for s in FOXGLOVE_CHANNELS} and time.monotonic() < deadline:
                channels += _json_until(ws, "advertise")["channels"]
            by_topic = {c["topic"]: c for c in channels}
            for spec in FOXGLOVE_CHANNELS:
                c = by_topic[spec.topic]
                assert c["encoding"] == "json" and c["schemaName"] == spec.schema_name
                assert json.loads(c["schema"]) == foxglove_schema(spec.schema_name)
            ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 7, "channelId": by_topic["/tf"]["id"]}]}))
            time.sleep(0.5)
            model = load_arm_model()
            q = np.asarray(model.start_q) + 0.1
            live.robot(JointState(1, now_ns(), q, np.zeros(7)))
            live.solver(SolverState(1, now_ns(), particles=np.zeros((3, 6))))
            frame = ws.recv(timeout=10)
            while isinstance(frame, str):
                frame = ws.recv(timeout=10)
            opcode, subscription = frame[0], struct.unpack_from("<I", frame, 1)[0]
            assert (opcode, subscription) == (1, 7)  # message data, our subscription
            transforms = {t["child_frame_id"]: t for t in json.loads(frame[13:])["transforms"]}
            elbow = transforms[model.joint_names[3]]["translation"]
            assert [elbow["x"], elbow["y"], elbow["z"]] == pytest.approx(
                model.joint_positions(q)[model.joint_names[3]].tolist(), abs=1e-9)
    finally:
        live.close()


def test_the_console_serves_foxglove_when_asked(tmp_path):
    from bus import MemoryHub, MemoryTransport, RigKeys
    from console import Console, ConsoleConfig
    from console.rig_link import RigLink
    from server import FakeClock, Session

    hub, keys = MemoryHub(), RigKeys("default")
    session = Session.create(tmp_path / "s", "paper_hri2018", seed=5, practice="none", clock=FakeClock())
    with MemoryTransport(hub) as console_side, MemoryTransport(hub) as rig_side:
        link = RigLink(console_side, keys)
        port = free_port()
        console = Console(session, link, ConsoleConfig(port=free_port(), participant_port=0, speech="off", foxglove_port=port))
        try:
            with connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"]) as ws:
                rig_side.publish(keys.robot_state, JointState(1, now_ns(), np.asarray(load_arm_model().start_q) + 0.05,
                                                              np.zeros(7)).to_bytes())
                console.step_scene()
                topics = set()
                deadline = time.monotonic() + 10
                while not {"/tf", "/foxglove/task"} <= topics and time.monotonic() < deadline:
                    topics |= {c["topic"] for c in _json_until(ws, "advertise")["channels"]}
                assert {"/tf", "/foxglove/task"} <= topics
                assert console.foxglove.task == console.task_scene.task
        finally:
            console.close()
            link.close()
    session.close()
