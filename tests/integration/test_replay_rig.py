"""Issue 12: one recording per supported format replayed through the rig as real processes.

`sdc hubo --backend sim` and `sdc solver` run once; for each corpus file (tests/data/recordings) an
`sdc mocap --backend replay --replay FILE --once` process plays it over real Zenoh on a private port
into a direct-mimicry trial of toy_on_peg (the command is the mapped hand, so what the arm does is
the IK's doing). The recording leaves the arm's reach three times and comes back (see
tests/data/README.md). Checked on every joint command: finite, inside the joint limits, no step
above the velocity limit x one 10 ms tick; and after every out-of-reach excursion the tool is back
on the hand (under 5 mm) within 0.3 s of the hand coming to rest where it can be reached, or, when
the arm trailed the returning hand by more than its velocity limits make up in 0.3 s, with a joint
at its velocity limit on at least 80 % of the ticks until it is back (measured 93-100 %), within 1 s.
"""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from recording_corpus import CORPUS, FORMAT_FILES, make_recordings

from bus import Event, HandSample, JointCommand, RigKeys, SolverState, TrialControl, load_rig_config, now_ns
from bus.liveliness import LivelinessMonitor
from bus.rig_config import with_overrides
from bus.zenoh_transport import ZenohTransport
from sdc.supervisor import Supervisor
from solver.robot import load_arm_model

from helpers import free_port

pytestmark = [pytest.mark.integration, pytest.mark.slow]

TICK_S = 0.01
CONVERGED_M = 0.005
RECONVERGE_S = 0.3
"""The issue's target: under 5 mm within 0.3 s of the hand being back within reach (here: at rest there)."""
AT_LIMIT = 0.95
"""A tick where some joint moves at >= this fraction of its velocity limit: the arm goes as fast as allowed."""
LONGEST_RECONVERGE_S = 1.0


class Peer:
    """This test on the bus: records events, joint commands and solver states with their arrival times."""

    def __init__(self, port: int) -> None:
        rig = with_overrides(load_rig_config(), zenoh={"port": port})
        self.keys = RigKeys(rig.name)
        self.transport = ZenohTransport.from_rig(rig)
        self.lock = threading.Lock()
        self.events: list[tuple[float, Event]] = []
        self.commands: list[tuple[float, JointCommand]] = []
        self.states: list[tuple[float, SolverState]] = []
        for key, sink, cls in ((self.keys.events, self.events, Event), (self.keys.robot_command, self.commands, JointCommand),
                               (self.keys.solver_state, self.states, SolverState)):
            self.transport.subscribe(key, self._on(sink, cls))
        self.hand = self.transport.declare_publisher(self.keys.mocap_hand, **vars(self.keys.delivery(self.keys.mocap_hand)))
        self.token = self.transport.declare_liveliness(self.keys.alive("tool", "test"))
        self.mocap_token = None

    def _on(self, sink, cls):
        def callback(key, payload):
            item = cls.from_bytes(payload)
            with self.lock:
                sink.append((time.monotonic(), item))
        return callback

    def control(self, **fields) -> None:
        self.transport.publish(self.keys.trial_control, TrialControl(source="tool/test", **fields).to_bytes())

    def wait_event(self, kind: str, timeout_s: float, since: float) -> Event | None:
        deadline = time.monotonic() + timeout_s
        while True:
            with self.lock:
                hit = next((e for t, e in self.events if t >= since and e.kind == kind), None)
            if hit is not None or time.monotonic() >= deadline:
                return hit
            time.sleep(0.005)

    def kinds(self, since: float) -> list[str]:
        with self.lock:
            return [e.kind for t, e in self.events if t >= since]

    def reset(self, task: str) -> None:
        """Reset the arm to ``task``'s start, feeding a resting hand (the solver moves on hand samples)."""
        self.mocap_token = self.transport.declare_liveliness(self.keys.alive("mocap", "hand"))
        since = time.monotonic()
        deadline = since + 30
        seq = 0
        while time.monotonic() < deadline:
            if seq % 200 == 0:
                self.control(action="reset", task=task)
            seq += 1
            self.hand.put(HandSample(seq=seq, t_ns=now_ns(), valid=True, position=np.zeros(3), quaternion=[0, 0, 0, 1.0]).to_bytes())
            time.sleep(TICK_S)
            if self.wait_event("robot.reset_done", 0.0, since):
                return
        raise AssertionError(f"no reset: {self.kinds(since)}")

    def close(self) -> None:
        self.transport.close()


@pytest.fixture(scope="module")
def rig():
    port = free_port()
    with Supervisor(echo=False) as sup:
        sup.start("hubo", "hubo", "--backend", "sim", "--zenoh-port", str(port))
        sup.start("solver", "solver", "--zenoh-port", str(port))
        sup.wait_ready(90)
        peer = Peer(port)
        with LivelinessMonitor(peer.transport, peer.keys) as monitor:
            assert monitor.wait_for("solver", "main", 20) and monitor.wait_for("hubo", "arm", 20)
        try:
            yield sup, peer, port
        finally:
            peer.close()


def replay_trial(sup: Supervisor, peer: Peer, port: int, fmt: str, path) -> dict:
    """Reset, start `sdc mocap --backend replay --once` on ``path``, run a direct trial over the whole recording."""
    peer.reset("toy_on_peg")
    child = sup.start(f"mocap-{fmt}", "mocap", "--backend", "replay", "--replay", str(path), "--body", "hand", "--once",
                      "--zenoh-port", str(port))
    try:
        while not child.ready.wait(0.01):  # keep the solver fed (and the mocap token up) until the replay runs
            assert child.process.poll() is None, "\n".join(child.lines[-15:])
            peer.hand.put(HandSample(seq=1, t_ns=now_ns(), valid=True, position=np.zeros(3), quaternion=[0, 0, 0, 1.0]).to_bytes())
        peer.mocap_token.close()
        since = time.monotonic()
        peer.control(action="start", task="toy_on_peg", trial=1, condition="direct")  # the recording rests its first 2 s
        assert peer.wait_event("trial.started", 2.0, since) is not None, peer.kinds(since)
        time.sleep(make_recordings.duration_s() - 1.0)
        kinds = peer.kinds(since)
    finally:
        child.process.terminate()
        child.process.wait(10)
        sup.children.remove(child)
    with peer.lock:
        commands = [(t, c) for t, c in peer.commands if t >= since]
        states = [(t, s) for t, s in peer.states if t >= since and s.hand is not None]
    return {"since": since, "kinds": kinds, "commands": commands, "states": states}


def tracking_errors(model, run: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per solver state: (arrival s, |tool - mapped hand| m, mapped hand position (3,)); the tool from the
    joint command of the same hand sample (same t_ns) that arrived last before the state. The hand, not
    the command: a command slower than the hand (bounded to what the arm can follow) must catch up too."""
    by_t_ns: dict[int, list[tuple[float, JointCommand]]] = {}
    for t, c in run["commands"]:
        by_t_ns.setdefault(c.t_ns, []).append((t, c))
    times, errors, targets = [], [], []
    for t, s in run["states"]:
        candidates = [c for tc, c in by_t_ns.get(s.t_ns, []) if tc <= t + 0.002] or [c for _, c in by_t_ns.get(s.t_ns, [])]
        if not candidates:
            continue
        tool = model.fk(candidates[-1].q)[0]
        times.append(t - run["since"])
        errors.append(float(np.linalg.norm(tool - s.hand[:3])))
        targets.append(s.hand[:3])
    return np.array(times), np.array(errors), np.array(targets)


def reach(model) -> tuple[np.ndarray, float]:
    """(shoulder position m, reach m): the arm straight (q = 0), from its second joint to the tool."""
    straight = np.clip(np.zeros(model.nq), model.lower, model.upper)
    shoulder = list(model.joint_positions(straight).values())[1]
    return shoulder, float(np.linalg.norm(model.fk(straight)[0] - shoulder))


def _settled(times, errors, j: int) -> bool:
    """The error stays under CONVERGED_M for 0.3 s from sample ``j``."""
    return bool(np.all(errors[j:np.searchsorted(times, times[j] + 0.3, side="right")] < CONVERGED_M))


def excursions(model, times, errors, targets, commands=None) -> list[dict]:
    """Each span where the mapped hand was past the arm's reach, and when the tool was back on it:
    ``reconverged_after_in_reach_s`` from the moment the hand is 0.1 m inside the reach again (it is
    still moving then), ``reconverged_after_rest_s`` from the moment it is still (< 2 cm/s for 0.3 s)."""
    shoulder, reach_m = reach(model)
    distance = np.linalg.norm(targets - shoulder, axis=1)
    speed = np.r_[0.0, np.linalg.norm(np.diff(targets, axis=0), axis=1) / np.maximum(np.diff(times), 1e-3)]
    out, k = [], 0
    while k < len(times):
        if distance[k] <= reach_m:
            k += 1
            continue
        start = k
        while k < len(times) and distance[k] > reach_m:
            k += 1
        entry = {"out_s": round(float(times[start]), 2), "furthest_m": round(float(distance[start:k].max()), 3),
                 "peak_error_m": round(float(errors[start:k].max()), 3)}
        inside = next((j for j in range(k, len(times)) if distance[j] < reach_m - 0.1), None)
        if inside is not None:
            rest = next((j for j in range(inside, len(times)) if np.all(speed[j:np.searchsorted(times, times[j] + 0.3)] < 0.02)), None)
            back = next((j for j in range(inside, len(times)) if _settled(times, errors, j)), None)
            entry["in_reach_s"] = round(float(times[inside]), 2)
            if back is not None:
                entry["reconverged_after_in_reach_s"] = round(float(times[back] - times[inside]), 3)
                if rest is not None:
                    entry["reconverged_after_rest_s"] = round(max(0.0, float(times[back] - times[rest])), 3)
                    if commands is not None:
                        entry["at_velocity_limit"] = _at_limit_fraction(model, commands, times[rest], times[back])
        out.append(entry)
    return out


def _at_limit_fraction(model, commands: tuple[np.ndarray, np.ndarray], t0: float, t1: float) -> float:
    """The fraction of command ticks in [t0, t1] where some joint moved at >= AT_LIMIT of its velocity limit."""
    q_t, q = commands
    sel = np.flatnonzero((q_t >= t0) & (q_t <= t1))
    if len(sel) < 2:
        return 1.0
    speed = np.abs(np.diff(q[sel[0]:sel[-1] + 1], axis=0)) / TICK_S
    return round(float(np.mean(np.max(speed / model.velocity_limit, axis=1) >= AT_LIMIT)), 3)


@pytest.fixture(scope="module")
def replayed(rig):
    """fmt -> the run of its corpus file through the rig (each replayed once, for the tests below)."""
    sup, peer, port = rig
    runs: dict[str, dict] = {}

    def get(fmt: str) -> dict:
        if fmt not in runs:
            runs[fmt] = replay_trial(sup, peer, port, fmt, CORPUS / FORMAT_FILES[fmt])
            runs[fmt]["failed"] = [c.name for c in sup.failed()]
        return runs[fmt]
    return get


@pytest.mark.timeout(300)
@pytest.mark.parametrize("fmt", list(FORMAT_FILES))
def test_a_recording_of_each_format_drives_the_arm_within_its_joint_limits(replayed, fmt):
    run = replayed(fmt)
    model = load_arm_model()
    assert not run["failed"], run["failed"]
    assert "trial.completed" not in run["kinds"] and "trial.interrupted" not in run["kinds"], run["kinds"]
    q = np.array([c.q for _, c in run["commands"]])
    assert len(q) > 100 * (make_recordings.duration_s() - 3.0)
    assert np.all(np.isfinite(q))
    assert np.all(q >= model.lower - 1e-9) and np.all(q <= model.upper + 1e-9)
    steps = np.abs(np.diff(q, axis=0))
    assert np.all(steps <= model.velocity_limit * TICK_S + 1e-9), steps.max(axis=0) / TICK_S
    assert all(np.all(np.isfinite(s.hand)) for _, s in run["states"])
    assert run["kinds"].count("solver.hold") >= 2  # the two occlusions held the arm (and it resumed)


@pytest.mark.timeout(300)
@pytest.mark.parametrize("fmt", list(FORMAT_FILES))
def test_after_each_out_of_reach_excursion_the_tool_is_back_on_the_hand_as_fast_as_its_limits_allow(replayed, fmt):
    run = replayed(fmt)
    model = load_arm_model()
    times, errors, targets = tracking_errors(model, run)
    commands = (np.array([t - run["since"] for t, _ in run["commands"]]), np.array([c.q for _, c in run["commands"]]))
    found = excursions(model, times, errors, targets, commands)
    if os.environ.get("SDC_REPLAY_RIG_DUMP"):  # a directory: keep the run's tracking error for a look
        np.savez(Path(os.environ["SDC_REPLAY_RIG_DUMP"]) / f"{fmt}.npz", times=times, errors=errors, targets=targets,
                 q=np.array([c.q for _, c in run["commands"]]), q_t=np.array([t - run["since"] for t, _ in run["commands"]]))
    print(f"\n{fmt}: {found}")
    assert len(found) == len(make_recordings.EXCURSIONS), found
    for e in found:
        # back on the hand within 0.3 s of its rest, or (when the arm lagged further behind than 0.3 s at the
        # velocity limits can make up) moving at its velocity limit the whole way back: no dead end, no dawdling
        took = e.get("reconverged_after_rest_s")
        assert took is not None, (fmt, e)
        assert took <= RECONVERGE_S or (took <= LONGEST_RECONVERGE_S and e["at_velocity_limit"] >= 0.8), (fmt, e)
