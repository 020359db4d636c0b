"""Issue 14: a finished trial replayed from its MCAP log (console/replay.py)."""

from __future__ import annotations

import numpy as np
import pytest
from trial_logs import record_a_toy_on_peg_trial

from console.replay import ReplayClock, TrialReplay


def test_the_replay_reads_the_log_s_timelines(tmp_path):
    path, qs = record_a_toy_on_peg_trial(tmp_path / "s", n_ticks=100)
    replay = TrialReplay.load(path)
    assert replay.metadata["task"] == "toy_on_peg" and "toy_on_peg" in replay.label()
    assert len(replay.robot) == 100 and len(replay.solver) == 100
    assert replay.duration_s == pytest.approx(0.99, abs=1e-6)  # 100 states, 10 ms apart
    q, gripper = replay.robot_at(0.5)  # the state logged at 0.50 s is the 51st
    assert q == pytest.approx(qs[50]) and gripper == pytest.approx(50 / 99)
    assert replay.robot_at(0.505)[0] == pytest.approx(qs[50])  # between two states: the earlier one
    state = replay.solver_at(0.5)
    assert state.seq == 50 and state.particles.shape == (30, 6)
    assert replay.solver_at(0.99 + 0.6) is None  # the solver went quiet: nothing live to draw


def test_play_pause_seek_and_speed():
    now = [0.0]
    clock = ReplayClock(10.0, clock=lambda: now[0])
    clock.play()
    now[0] = 2.0
    assert clock.now() == pytest.approx(2.0)
    clock.set_speed(4.0)
    now[0] = 3.0
    assert clock.now() == pytest.approx(6.0)
    clock.pause()
    now[0] = 9.0
    assert clock.now() == pytest.approx(6.0) and not clock.playing
    clock.seek(5.0)
    assert clock.now() == 5.0
    clock.play()
    now[0] = 11.0  # 2 s at 4x passes the end: it stops there
    assert clock.now() == 10.0 and not clock.playing
    with pytest.raises(ValueError, match="choose one of 0.25, 0.5, 1, 2, 4"):
        clock.set_speed(3.0)
    clock.seek(-3)
    assert clock.now() == 0.0
    assert np.isfinite(clock.duration_s)
