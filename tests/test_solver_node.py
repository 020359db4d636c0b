"""The solver node on an in-memory bus (synchronous delivery): its real-time input guard."""

from __future__ import annotations

import numpy as np
import pytest

from bus import Event, HandSample, JointCommand, JointState, RigKeys, TrialControl, load_rig_config, now_ns
from bus.memory import MemoryHub, MemoryTransport
from solver.node import SolverNode
from solver.node.input_lag import InputLagGuard
from studies import load_study

QUAT = np.array([0.0, 0.0, 0.0, 1.0])
HAND = np.array([0.0, 0.0, 1.1])


@pytest.fixture(scope="module")
def study():
    return load_study("paper_hri2018")


@pytest.fixture()
def rig_bus(study):
    rig = load_rig_config()
    keys = RigKeys(rig.name)
    hub = MemoryHub()
    node_bus, driver = MemoryTransport(hub), MemoryTransport(hub)
    node = SolverNode(node_bus, keys, study, rig).start()
    commands: list[JointCommand] = []
    events: list[Event] = []
    driver.subscribe(keys.robot_command, lambda k, p: commands.append(JointCommand.from_bytes(p)))
    driver.subscribe(keys.events, lambda k, p: events.append(Event.from_bytes(p)))
    driver.publish(keys.robot_state, JointState(seq=1, t_ns=now_ns(), q=node.model.start_q, dq=np.zeros(7)).to_bytes())
    driver.publish(keys.trial_control, TrialControl(action="start", task="stirring", trial=3, condition="sdc").to_bytes())
    yield node, driver, keys, commands, events
    node.close()
    driver.close()
    node_bus.close()


def _hand(driver, keys, seq: int, age_s: float = 0.0) -> None:
    sample = HandSample(seq=seq, t_ns=now_ns() - int(age_s * 1e9), valid=True, position=HAND, quaternion=QUAT)
    driver.publish(keys.mocap_hand, sample.to_bytes())


def test_a_sample_that_queued_behind_slow_ticks_is_skipped_and_reported_then_fresh_ones_flow_again(rig_bus):
    node, driver, keys, commands, events = rig_bus
    assert node.mode == "running"
    for seq in range(1, 21):
        _hand(driver, keys, seq)
    assert [c.seq for c in commands] == list(range(1, 21))
    lag = node.rig.solver.max_input_lag_s
    for seq in range(21, 31):  # these waited 3x the allowed lag in a queue
        _hand(driver, keys, seq, age_s=3 * lag)
    assert [c.seq for c in commands][-1] == 20, "a stale sample was commanded"
    behind = [e for e in events if e.kind == "solver.behind"]
    assert len(behind) == 1 and behind[0].level == "warning" and behind[0].detail["skipped"] == 1
    assert node.lag_guard.skipped == 10
    for seq in range(31, 36):
        _hand(driver, keys, seq)
    assert [c.seq for c in commands][-5:] == list(range(31, 36))
    driver.publish(keys.trial_control, TrialControl(action="stop").to_bytes())
    behind = [e for e in events if e.kind == "solver.behind"]
    assert sum(e.detail["skipped"] for e in behind) == 10, "the end of the trial reports the skips not yet reported"


def test_a_sample_within_the_allowed_lag_is_commanded(rig_bus):
    node, driver, keys, commands, events = rig_bus
    _hand(driver, keys, 1)
    _hand(driver, keys, 2, age_s=0.5 * node.rig.solver.max_input_lag_s)
    assert [c.seq for c in commands] == [1, 2]
    assert not [e for e in events if e.kind == "solver.behind"]


def test_the_guard_ignores_a_constant_clock_offset_and_forgets_a_clock_step_within_two_windows():
    guard = InputLagGuard(0.05)
    offset = 10**9 * 3600  # the mocap machine's clock is an hour behind: every delay looks huge
    assert not any(guard.is_late(1000 * k, 1000 * k + offset + 200_000, now_s=k * 0.01) for k in range(100))
    # The mocap clock steps back by 1 s: samples look 1 s late, until the baseline forgets the old minimum.
    late = [guard.is_late(1000 * k, 1000 * k + offset + 200_000 + 10**9, now_s=1.0 + k * 0.01) for k in range(300)]
    assert late[0] and not late[-1]
    assert sum(late) <= 200  # at most two 1 s windows at 100 Hz
    assert guard.skipped == sum(late)


def test_the_guard_refuses_a_non_positive_lag():
    with pytest.raises(ValueError, match="max_lag_s must be > 0"):
        InputLagGuard(0.0)
