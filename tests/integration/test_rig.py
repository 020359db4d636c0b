"""Issue 4, end to end: the rig as real processes over real Zenoh on loopback.

`sdc hubo --backend sim`, `sdc solver` and (for a full trial) `sdc mocap --backend synthetic` run as
separate OS processes on a private rendezvous port; this test process joins the bus as one more peer.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from bus import Event, HandSample, JointCommand, JointState, RigKeys, TrialControl, load_rig_config, now_ns
from bus.liveliness import LivelinessMonitor
from bus.rig_config import with_overrides
from bus.zenoh_transport import ZenohTransport
from sdc.supervisor import Supervisor
from solver.robot import load_arm_model

from helpers import LineReader, free_port

pytestmark = [pytest.mark.integration, pytest.mark.slow]

QUAT = np.array([0.0, 0.0, 0.0, 1.0])


class Bus:
    """This test's peer: records events, robot states and commands with their arrival times."""

    def __init__(self, port: int, *, plays_mocap: bool = False, zenoh: dict | None = None) -> None:
        rig = with_overrides(load_rig_config(), zenoh={"port": port, **(zenoh or {})})
        self.keys = RigKeys(rig.name)
        self.transport = ZenohTransport.from_rig(rig)
        self.events: list[tuple[float, Event]] = []
        self.states: list[tuple[float, JointState]] = []
        self.commands: list[tuple[float, JointCommand]] = []
        self._lock = threading.Lock()
        self.transport.subscribe(self.keys.events, self._on(self.events, Event))
        self.transport.subscribe(self.keys.robot_state, self._on(self.states, JointState))
        self.transport.subscribe(self.keys.robot_command, self._on(self.commands, JointCommand))
        self.hand = self.transport.declare_publisher(self.keys.mocap_hand, **vars(self.keys.delivery(self.keys.mocap_hand)))
        # The solver moves the arm only for a live requester, with a live mocap bridge (issue 11).
        self.tokens = [self.transport.declare_liveliness(self.keys.alive("tool", "test"))]
        if plays_mocap:
            self.tokens.append(self.transport.declare_liveliness(self.keys.alive("mocap", "hand")))

    def _on(self, sink, cls):
        def callback(key, payload):
            item = cls.from_bytes(payload)
            with self._lock:
                sink.append((time.monotonic(), item))
        return callback

    def control(self, **fields) -> None:
        self.transport.publish(self.keys.trial_control, TrialControl(source="tool/test", **fields).to_bytes())

    def event_kinds(self, since: float = 0.0) -> list[str]:
        with self._lock:
            return [e.kind for t, e in self.events if t >= since]

    def wait_event(self, kind: str, timeout_s: float, since: float = 0.0, source: str | None = None) -> tuple[float, Event] | None:
        deadline = time.monotonic() + timeout_s
        while True:  # look at least once, even with timeout_s = 0
            with self._lock:
                for t, e in self.events:
                    if t >= since and e.kind == kind and (source is None or e.source == source):
                        return t, e
            if time.monotonic() >= deadline:
                return None
            time.sleep(0.005)

    def start_trial(self, task: str = "stirring", trial: int = 3, condition: str = "sdc") -> float:
        """Reset the arm to ``task``'s start (asking again until it is done), start a trial; its start time (monotonic s)."""
        deadline = time.monotonic() + 30
        while not self.wait_event("robot.reset_done", 1.0) and time.monotonic() < deadline:
            self.control(action="reset", task=task)
        since = time.monotonic()
        self.control(action="start", task=task, trial=trial, condition=condition)
        assert self.wait_event("trial.started", 10, since) is not None, self.event_kinds(since)
        return since

    def following(self, since: float) -> tuple[list[JointState], list[JointCommand]]:
        """Robot states that followed a command, and the commands, received after ``since`` (monotonic s)."""
        with self._lock:
            return [s for t, s in self.states if t > since and not s.held], [c for t, c in self.commands if t > since]

    def close(self) -> None:
        self.transport.close()


@pytest.fixture
def rig():
    port = free_port()
    with Supervisor(echo=False) as sup:
        sup.start("hubo", "hubo", "--backend", "sim", "--zenoh-port", str(port))
        sup.start("solver", "solver", "--zenoh-port", str(port))
        sup.wait_ready(60)
        bus = Bus(port, plays_mocap=True)
        with LivelinessMonitor(bus.transport, bus.keys) as monitor:
            assert monitor.wait_for("solver", "main", 20) and monitor.wait_for("hubo", "arm", 20)
        try:
            yield sup, bus, port
        finally:
            bus.close()


def _reset(bus: Bus, task: str) -> None:
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        since = time.monotonic()
        bus.control(action="reset", task=task)
        # the solver moves only on hand samples: feed the resting hand while it resets
        for k in range(300):
            bus.hand.put(HandSample(seq=k + 1, t_ns=now_ns(), valid=True, position=np.zeros(3), quaternion=QUAT).to_bytes())
            time.sleep(0.01)
            if bus.wait_event("robot.reset_done", 0.0, since):
                return
    raise AssertionError(f"no reset: events {bus.event_kinds()}")


def test_a_full_simulated_trial_completes_across_processes():
    port = free_port()
    with Supervisor(echo=False) as sup:
        for name, args in (("hubo", ("hubo", "--backend", "sim")), ("solver", ("solver",)), ("mocap", ("mocap", "--backend", "synthetic"))):
            sup.start(name, *args, "--zenoh-port", str(port))
        sup.wait_ready(60)
        bus = Bus(port)
        try:
            with LivelinessMonitor(bus.transport, bus.keys) as monitor:
                for role, name in (("solver", "main"), ("hubo", "arm"), ("mocap", "hand")):
                    assert monitor.wait_for(role, name, 20)
            deadline = time.monotonic() + 20
            while not bus.wait_event("robot.reset_done", 1.0) and time.monotonic() < deadline:
                bus.control(action="reset", task="toy_on_peg")
            since = time.monotonic()
            bus.control(action="start", task="toy_on_peg", trial=3, condition="sdc", parameters={"seed": 5.0})
            done = bus.wait_event("trial.completed", 60, since)
            assert done is not None, bus.event_kinds(since)
            kinds = bus.event_kinds(since)
            assert kinds.count("segment.complete") == 3
            assert "trial.started" in kinds
            assert not sup.failed()
        finally:
            bus.close()


def test_kill_9_of_the_hubo_bridge_is_reported_by_the_solver_within_200_ms(rig):
    sup, bus, _ = rig
    hubo = next(c for c in sup.children if c.name == "hubo")
    t_kill = time.monotonic()
    os.kill(hubo.process.pid, signal.SIGKILL)
    got = bus.wait_event("peer.lost", 5.0, since=t_kill - 0.01, source="solver/main")
    assert got is not None, bus.event_kinds()
    assert got[1].detail == {"role": "hubo", "name": "arm"}
    assert got[0] - t_kill < 0.2, f"reported {1000 * (got[0] - t_kill):.0f} ms after the kill"


def test_a_2_s_mocap_gap_holds_the_arm_then_it_resumes_without_a_jump(rig):
    sup, bus, _ = rig
    model = load_arm_model()
    _reset(bus, "stirring")
    bus.control(action="start", task="stirring", trial=4, condition="sdc")
    time.sleep(0.2)
    seq = 10_000

    def stir(duration_s: float, phase0: float, offset) -> float:
        nonlocal seq
        t0 = time.monotonic()
        a = phase0
        while time.monotonic() - t0 < duration_s:
            a = phase0 + 2 * np.pi * (time.monotonic() - t0) / 4.0
            p = np.array([0.08 * (np.cos(a) - 1), 0.08 * np.sin(a), 0.0]) + offset
            seq += 1
            bus.hand.put(HandSample(seq=seq, t_ns=now_ns(), valid=True, position=p, quaternion=QUAT).to_bytes())
            time.sleep(0.01)
        return a

    phase = stir(2.0, 0.0, np.zeros(3))
    t_gap = time.monotonic()
    time.sleep(2.0)  # the mocap stream goes silent
    t_back = time.monotonic()
    stir(2.0, phase + np.pi / 2, np.array([0.05, 0.05, 0.03]))  # the hand moved meanwhile
    hold = bus.wait_event("solver.hold", 0.5, since=t_gap)
    assert hold is not None and "stale" in hold[1].detail["reason"]
    assert bus.wait_event("hubo.hold", 0.5, since=t_gap) is not None  # the bridge's watchdog held too
    assert bus.wait_event("solver.resume", 1.0, since=t_back) is not None
    with bus._lock:
        commands = [c for t, c in bus.commands if c.seq > 10_000]
        states = [(t, s) for t, s in bus.states if t > t_gap - 1.0]
    q = np.array([c.q for c in commands])
    steps = np.abs(np.diff(q, axis=0))
    assert np.all(steps <= model.velocity_limit * 0.01 + 1e-9)  # no commanded step above the limit at 100 Hz
    held = [s for t, s in states if t_gap + 0.3 < t < t_back]
    assert held and all(s.held for s in held)
    assert np.max(np.abs(np.diff([s.q for s in held], axis=0))) < 1e-3  # still while held
    meas = np.array([s.q for t, s in states])
    dt = np.diff([s.t_ns for t, s in states]) * 1e-9
    speed = np.abs(np.diff(meas, axis=0)) / np.maximum(dt, 1e-3)[:, None]
    assert np.all(speed <= model.velocity_limit * 1.05 + 1e-6)
    assert not sup.failed()


BAD_PAYLOADS = [b"", b"\x00" * 5, b"SD\x01\x01" + b"\xff" * 80, b"{not json", b'{"v": 1, "action": "start"}',
                b"x" * 200_000, HandSample(seq=1, t_ns=1, valid=True, position=[0, 0, 0], quaternion=[0, 0, 0, 1]).to_bytes()[:-3]]


def test_malformed_nan_and_oversized_payloads_on_every_key_are_rejected_and_no_process_dies(rig):
    sup, bus, _ = rig
    since = time.monotonic()
    nan_hand = bytearray(HandSample(seq=1, t_ns=1, valid=True, position=[0.1, 0.2, 0.3], quaternion=QUAT).to_bytes())
    nan_hand[20:28] = np.array([np.nan]).tobytes()  # the position's x
    nan_cmd = bytearray(JointCommand(seq=1, t_ns=1, q=np.zeros(7)).to_bytes())
    nan_cmd[28:36] = np.array([np.nan]).tobytes()
    keys = bus.keys
    for key in (keys.mocap_hand, keys.robot_command, keys.robot_state, keys.solver_state, keys.trial_control,
                keys.events, keys.mocap_gizmo):
        for payload in BAD_PAYLOADS + [bytes(nan_hand), bytes(nan_cmd)]:
            bus.transport.publish(key, payload)
    time.sleep(1.5)
    with bus._lock:
        rejected = [(e.source, e.detail.get("key")) for t, e in bus.events if t >= since and e.kind == "payload.rejected"]
    sources = {s for s, _ in rejected}
    assert "solver/main" in sources and "hubo/arm" in sources, rejected
    solver_keys = {k for s, k in rejected if s == "solver/main"}
    assert {keys.mocap_hand, keys.trial_control, keys.robot_state} <= solver_keys, solver_keys
    assert keys.robot_command in {k for s, k in rejected if s == "hubo/arm"}
    assert not sup.failed()
    # and both still work: the solver still answers trial control
    _reset(bus, "toy_on_peg")


def _pids_on(zenoh_port: int) -> list[str]:
    return subprocess.run(["pgrep", "-f", f"zenoh-port {zenoh_port}"], capture_output=True, text=True).stdout.split()


def test_sdc_demo_leaves_nothing_running_after_ctrl_c(tmp_path):
    # The main job (console mode) on its own free ports and a temporary data directory, never 8080 or
    # the checkout's data/demo-session; whatever happens, nothing it started survives the test.
    port, console_port = free_port(), free_port(pair=True)
    data = tmp_path / "demo-session"
    demo = subprocess.Popen([sys.executable, "-m", "sdc", "demo", "--zenoh-port", str(port), "--port", str(console_port),
                             "--data", str(data), "--speech", "off"],
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    err = LineReader(demo.stderr)
    try:
        assert err.wait_for("sdc demo: ready", 120), err.text()
        assert err.count(": ready (") == 3, err.text()
        assert len(_pids_on(port)) >= 3
        assert (data / "session.sqlite3").is_file()
        demo.send_signal(signal.SIGINT)
        assert demo.wait(20) == 0
        time.sleep(0.5)
        left = _pids_on(port)
        assert left == [], f"still running: {left}"
    finally:
        if demo.poll() is None:
            demo.kill()
            demo.wait(10)
        for pid in _pids_on(port):
            os.kill(int(pid), signal.SIGKILL)


def test_sdc_demo_headless_runs_the_chosen_trials_and_prints_them():
    port = free_port()
    done = subprocess.run([sys.executable, "-m", "sdc", "demo", "--headless", "--task", "toy_on_peg", "--condition", "sdc",
                           "--trials", "2", "--seed", "3", "--zenoh-port", str(port)],
                          stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=240)
    try:
        assert done.returncode == 0, done.stderr[-3000:]
        trials = [line for line in done.stdout.splitlines() if line.startswith("toy_on_peg trial")]
        assert trials == ["toy_on_peg trial 2 (sdc: sdc {'w1': 0.1})"], done.stdout  # --trials honoured
        assert "  -> completed in" in done.stdout, done.stdout
        assert done.stdout.count("segment.complete") == 3, done.stdout  # toy_on_peg's three segments
    finally:
        for pid in _pids_on(port):
            os.kill(int(pid), signal.SIGKILL)
