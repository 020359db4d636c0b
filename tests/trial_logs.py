"""Trial logs for the tests: one recorded through the real session server and recorder, and reading a
log's Foxglove channels back with the ``mcap`` reader, validating each message against Foxglove's
published JSON schemas (server/foxglove_schemas/, from @foxglove/schemas 2.1.0, MIT)."""

from __future__ import annotations

import json

from jsonschema import Draft202012Validator
from mcap.reader import make_reader

import numpy as np

from bus import JointState, MemoryTransport, RigKeys, SolverState
from server import FakeClock, Session
from server.foxglove_log import FOXGLOVE_CHANNELS, SCHEMA_DIR
from solver import SharedDynamicCurve
from solver.robot import load_arm_model
from studies import load_study

KEYS = RigKeys("default")


def read_foxglove_channels(path) -> tuple[dict[str, list[tuple[int, dict]]], dict[str, str], list]:
    """({topic: [(log_time ns, message)]}, {topic: schema name}, attachments) of an MCAP file."""
    by_topic: dict[str, list[tuple[int, dict]]] = {}
    schema_names: dict[str, str] = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            by_topic.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
            schema_names[channel.topic] = schema.name
            if schema.encoding == "jsonschema" and schema.name.startswith("foxglove."):
                published = json.loads((SCHEMA_DIR / f"{schema.name}.json").read_text())
                assert json.loads(schema.data) == published, f"{channel.topic}: the file's schema is not Foxglove's"
        attachments = list(reader.iter_attachments())
    return by_topic, schema_names, attachments


def foxglove_validation_errors(path) -> dict[str, int]:
    """Messages per Foxglove channel of ``path`` (raises AssertionError naming the first invalid one)."""
    by_topic, schema_names, _ = read_foxglove_channels(path)
    counts = {}
    for spec in FOXGLOVE_CHANNELS:
        assert spec.topic in by_topic, f"{path}: no {spec.topic}"
        assert schema_names[spec.topic] == spec.schema_name
        validator = Draft202012Validator(json.loads((SCHEMA_DIR / f"{spec.schema_name}.json").read_text()))
        for _, data in by_topic[spec.topic]:
            error = next(iter(validator.iter_errors(data)), None)
            assert error is None, f"{spec.topic}: {error.message} at {list(error.absolute_path)}"
        counts[spec.topic] = len(by_topic[spec.topic])
    return counts


def record_a_toy_on_peg_trial(directory, n_ticks: int = 120):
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
