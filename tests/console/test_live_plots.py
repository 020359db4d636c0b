"""Issue 14: the live plots' quantities (console/live_plots.py)."""

from __future__ import annotations

import numpy as np
import pytest

from bus import SolverState
from console.live_plots import PlotSeries, assist_parameter, distance_to_polyline


def test_speeds_deviation_assistance_and_latency_over_a_sliding_window():
    ideal = np.array([[0.0, 0.0, 0.0, 0, 0, 0], [1.0, 0.0, 0.0, 0, 0, 0]])
    series = PlotSeries(window_s=1.0)
    for k in range(200):  # 2 s at 100 Hz: the hand moves 0.1 m/s along x, the command 0.05 m/s, 3 mm off the line
        t = k * 0.01
        state = SolverState(k, 0, ideal=ideal, hand=[0.1 * t, 0.0, 0.0, 0, 0, 0],
                            projection=[0.05 * t, 0.003, 0.0, 0, 0, 0], total_s=0.0012)
        series.push(t, state, 0.4)
    t, v = series.arrays()
    assert t[-1] == 0.0 and t[0] >= -1.0 - 1e-9 and len(t) == 101  # the last 1 s only
    assert v["hand_speed"][-1] == pytest.approx(0.1) and v["command_speed"][-1] == pytest.approx(0.05)
    assert v["deviation_mm"] == pytest.approx(np.full(101, 3.0))
    assert v["assist"][-1] == 0.4 and v["latency_ms"][-1] == pytest.approx(1.2)


def test_helpers():
    assert distance_to_polyline([0.5, 0.2, 0.0], [[0, 0, 0], [1, 0, 0]]) == pytest.approx(0.2)
    assert distance_to_polyline([2.0, 0.0, 0.0], [[0, 0, 0], [1, 0, 0]]) == pytest.approx(1.0)
    assert np.isnan(distance_to_polyline(None, [[0, 0, 0]]))
    assert assist_parameter("sdc", '{"w1": 0.1}') == 0.1 and assist_parameter("svf", {"k_u": 0.3}) == 0.3
    assert assist_parameter("direct", {}) == 0.0 and assist_parameter("sdc", "not json") is None
