"""Issue 14: every trial's MCAP also carries Foxglove's standard schemas (server/foxglove_log.py).

A trial run through the real session server and recorder, its rig streams from the real SDC solver
and arm model, read back with the ``mcap`` reader: each Foxglove channel validated against Foxglove's
published JSON schemas (server/foxglove_schemas/, copied unchanged from the MIT-licensed npm package
@foxglove/schemas 2.1.0), the link frames equal to FK of the logged joints, the URDF attached.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from jsonschema import Draft202012Validator
from mcap.reader import make_reader

from bus import JointState, MemoryTransport, RigKeys, SolverState
from server import FakeClock, Session
from server.foxglove_log import FOXGLOVE_CHANNELS, SCHEMA_DIR, foxglove_schema
from server.scene_style import PARTICLE_END_COLOR, PARTICLE_START_COLOR
from solver import SharedDynamicCurve
from solver.robot import load_arm_model
from studies import load_study

KEYS = RigKeys("default")


def _record_a_toy_on_peg_trial(directory, n_ticks: int = 120):
    """A toy_on_peg trial: the session records while the real SDC follows a hand along segment 1."""
    study = load_study("paper_hri2018")
    segment = study.segments("toy_on_peg")[0]
    model = load_arm_model()
    rig = MemoryTransport()
    clock = FakeClock()
    with Session.create(directory, seed=5, clock=clock, transport=MemoryTransport(rig.hub), practice="none") as s:
        s.register_participant("P01")
        info = s.start("P01")
        assert info.task == "toy_on_peg"  # session seed 5: the first participant starts with toy_on_peg
        clock.advance(info.countdown_s)
        s.tick()
        sdc = SharedDynamicCurve(segment.curve, n_particles=30, w1=0.4, a=0.01, v_max=0.01)
        ideal = segment.curve.sample(40)
        qs = []
        for k in range(n_ticks):
            t = k / (n_ticks - 1)
            hand = ideal[0] + t * (ideal[-1] - ideal[0]) + np.array([0.0, 0.02 * np.sin(6 * t), 0, 0, 0, 0])
            command = sdc.update(hand)
            q = np.asarray(model.start_q) + np.array([0.2, -0.1, 0.1, 0.3, 0.0, 0.2, -0.1]) * t
            qs.append(q)
            now = clock.now_ns()
            rig.publish(KEYS.robot_state, JointState(k, now, q, np.zeros(7), gripper=t).to_bytes())
            rig.publish(KEYS.solver_state, SolverState(k, now, particles=sdc.particles, curve=sdc.curve_samples(),
                                                       ideal=ideal, projection=command, hand=hand,
                                                       segment=0).to_bytes())
            clock.advance(0.01)
        s.fail("the recording ends here")
        path = directory / s.trial(info.id).log_path
    return path, qs


def test_each_foxglove_channel_validates_against_foxglove_json_schemas(tmp_path):
    path, qs = _record_a_toy_on_peg_trial(tmp_path / "s")
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        by_topic: dict[str, list] = {}
        schemas = {}
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            by_topic.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
            schemas[channel.topic] = schema
        attachments = list(reader.iter_attachments())
    topics = {c.topic for c in summary.channels.values()}
    # The existing channels stay; the Foxglove ones are added.
    assert {"/robot/state", "/solver/state", "/server/events", "/trial/summary"} <= topics
    assert {spec.topic for spec in FOXGLOVE_CHANNELS} <= topics
    for spec in FOXGLOVE_CHANNELS:
        schema = schemas[spec.topic]
        assert schema.name == spec.schema_name and schema.encoding == "jsonschema"
        published = json.loads((SCHEMA_DIR / f"{spec.schema_name}.json").read_text())
        assert json.loads(schema.data) == published  # the file carries Foxglove's schema, unchanged
        validator = Draft202012Validator(published)
        for _, data in by_topic[spec.topic]:
            errors = sorted(validator.iter_errors(data), key=str)
            assert not errors, f"{spec.topic}: {errors[0].message} at {list(errors[0].absolute_path)}"

    # /tf: the arm's link frames are FK of the measured joints (the state logged at the same time).
    model = load_arm_model()
    tf_time, last_tf = by_topic["/tf"][-1][0], by_topic["/tf"][-1][1]["transforms"]
    frames = {t["child_frame_id"]: t for t in last_tf}
    assert {t["parent_frame_id"] for t in last_tf} == {"base"}
    q = next(data["q"] for t, data in by_topic["/robot/state"] if t == tf_time)
    assert q != pytest.approx(list(model.start_q), abs=0.05)  # a moved arm, not the start pose
    joints = model.joint_positions(q)
    for name in model.joint_names:
        tr = frames[name]["translation"]
        assert [tr["x"], tr["y"], tr["z"]] == pytest.approx(joints[name].tolist(), abs=1e-9)
    assert 10 <= len(by_topic["/tf"]) <= len(qs) + 1  # thinned, never more than the states
    # /foxglove/robot: every link's shapes, locked to frames that /tf provides.
    robot = by_topic["/foxglove/robot"][0][1]["entities"]
    assert all(e["frame_locked"] for e in robot)
    assert {e["frame_id"] for e in robot} <= set(frames) | {"base"}
    assert sum(len(e["cubes"]) + len(e["cylinders"]) + len(e["spheres"]) for e in robot) >= 20
    # /foxglove/task: the toy_on_peg objects.
    names = {e["id"] for e in by_topic["/foxglove/task"][0][1]["entities"]}
    assert {"object/table", "object/peg A", "object/peg B", "object/block"} <= names
    # /foxglove/solver: curves, 30 particles coloured by rank, hand, commanded point, goal with tolerance.
    entities = {e["id"]: e for e in by_topic["/foxglove/solver"][-1][1]["entities"]}
    assert len(entities["ideal"]["lines"][0]["points"]) == 40
    assert len(entities["sdc"]["lines"][0]["points"]) >= 2
    spheres = entities["particles"]["spheres"]
    assert len(spheres) == 30
    first, last = spheres[0]["color"], spheres[-1]["color"]
    assert [round(255 * first[c]) for c in "rgb"] == list(PARTICLE_START_COLOR)
    assert [round(255 * last[c]) for c in "rgb"] == list(PARTICLE_END_COLOR)
    assert entities["hand"]["spheres"] and entities["command"]["spheres"]
    tolerance = entities["goal"]["spheres"][1]["size"]["x"]
    assert tolerance == pytest.approx(2 * load_study("paper_hri2018").segments("toy_on_peg")[0].goal_tolerance_m)
    assert len(entities["orientation"]["lines"][0]["points"]) == 6 * 6  # 6 frames x 3 axes x 2 ends
    # The URDF is attached.
    assert [(a.name, a.media_type) for a in attachments] == [("drc_hubo_right_arm.urdf", "model/urdf")]
    assert attachments[0].data.startswith(b"<?xml") or b"<robot" in attachments[0].data[:2000]


def test_foxglove_schemas_are_foxglove_s_own():
    for name in ("foxglove.FrameTransforms", "foxglove.SceneUpdate"):
        schema = foxglove_schema(name)
        assert schema["title"] == name and "Generated by https://github.com/foxglove" in schema["$comment"]
