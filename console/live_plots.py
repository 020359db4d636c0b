"""Live plots beside the scene (viser's uPlot), the last :data:`WINDOW_S` seconds of the solver's states:

- hand speed and command speed (m/s): the mapped hand point's and the commanded point's translation
  speed, from consecutive ``solver/state`` messages;
- deviation (mm): the commanded point's distance to the active segment's idealized curve;
- assistance: the trial's ``w1`` (SDC) or ``k_u`` (virtual fixtures), 0 for direct mimicry;
- latency (ms): hand sample arrival -> joint command published (``SolverState.total_s``).

:class:`PlotSeries` is the pure part (samples in, arrays out); :class:`LivePlots` draws it. The replay
fills the same series from a log, so its plots show what the live ones showed.
"""

from __future__ import annotations

import collections
import json

import numpy as np

from server.scene_style import COMMAND_COLOR, HAND_COLOR, IDEAL_COLOR

WINDOW_S = 15.0
"""Seconds of history shown (s)."""
REDRAW_PERIOD_S = 0.25
"""The plots are resent at most this often (s)."""
KEYS = ("hand_speed", "command_speed", "deviation_mm", "assist", "latency_ms")


def _rgb(c) -> str:
    return f"rgb({c[0]},{c[1]},{c[2]})"


def assist_parameter(controller: str, parameters) -> float | None:
    """A trial's assistance: ``w1`` (SDC), ``k_u`` (virtual fixtures), 0 (direct mimicry), else None.
    ``parameters``: a dict or its JSON text (as a trial log's metadata holds it)."""
    if isinstance(parameters, str):
        try:
            parameters = json.loads(parameters)
        except ValueError:
            parameters = {}
    if controller == "direct":
        return 0.0
    for key in ("w1", "k_u"):
        if isinstance(parameters, dict) and key in parameters:
            return float(parameters[key])
    return None


def distance_to_polyline(point, polyline) -> float:
    """Distance (m) from a 3D point to a polyline (n, >=3) (m); nan when either is missing."""
    p = np.asarray(point, dtype=np.float64)[:3] if point is not None else None
    line = np.asarray(polyline, dtype=np.float64)
    if p is None or line.ndim != 2 or len(line) == 0 or not np.all(np.isfinite(p)):
        return float("nan")
    line = line[:, :3]
    if len(line) == 1:
        return float(np.linalg.norm(p - line[0]))
    a, b = line[:-1], line[1:]
    ab = b - a
    denom = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-18)
    s = np.clip(np.einsum("ij,ij->i", p - a, ab) / denom, 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + s[:, None] * ab - p, axis=1)))


class PlotSeries:
    """The plotted quantities over a sliding window (s on the solver's clock)."""

    def __init__(self, window_s: float = WINDOW_S) -> None:
        self.window_s = float(window_s)
        self.t: collections.deque[float] = collections.deque()
        self.values: dict[str, collections.deque[float]] = {k: collections.deque() for k in KEYS}
        self._last: tuple[float, np.ndarray | None, np.ndarray | None] | None = None

    def clear(self) -> None:
        self.t.clear()
        for v in self.values.values():
            v.clear()
        self._last = None

    def push(self, t_s: float, state, assist: float | None) -> None:
        """One solver state at ``t_s`` (s) with the trial's assistance parameter (None: not known)."""
        hand = None if state.hand is None else np.asarray(state.hand[:3], dtype=np.float64)
        command = None if state.projection is None else np.asarray(state.projection[:3], dtype=np.float64)
        hand_speed = command_speed = float("nan")
        if self._last is not None:
            t0, hand0, command0 = self._last
            dt = t_s - t0
            if dt <= 0:
                return
            if dt < 1.0:
                if hand is not None and hand0 is not None:
                    hand_speed = float(np.linalg.norm(hand - hand0) / dt)
                if command is not None and command0 is not None:
                    command_speed = float(np.linalg.norm(command - command0) / dt)
        self._last = (t_s, hand, command)
        row = {"hand_speed": hand_speed, "command_speed": command_speed,
               "deviation_mm": 1000.0 * distance_to_polyline(command, state.ideal),
               "assist": float("nan") if assist is None else float(assist), "latency_ms": 1000.0 * float(state.total_s)}
        self.t.append(float(t_s))
        for k in KEYS:
            self.values[k].append(row[k])
        while self.t and self.t[-1] - self.t[0] > self.window_s:
            self.t.popleft()
            for v in self.values.values():
                v.popleft()

    def arrays(self) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """(t relative to the newest sample (s, <= 0), {key: values}) as float arrays."""
        t = np.array(self.t, dtype=np.float64)
        rel = t - t[-1] if len(t) else t
        return rel, {k: np.array(v, dtype=np.float64) for k, v in self.values.items()}


class LivePlots:
    """Four small uPlot charts in the GUI (in the current container), redrawn from a :class:`PlotSeries`.

    Their colours avoid the particles' violet..pink (the scene tests count those pixels)."""

    def __init__(self, gui) -> None:
        self.series = PlotSeries()
        self._next = 0.0
        empty = (np.zeros(2), np.full(2, np.nan))
        x = {"label": "t (s)"}
        common = dict(height=78, legend={"show": True}, cursor={"show": False},
                      scales={"x": {"time": False}})  # seconds before now, not a date
        self.speed = gui.add_uplot(empty + (np.full(2, np.nan),),
                                   (x, {"label": "hand (m/s)", "stroke": _rgb(HAND_COLOR), "width": 2},
                                    {"label": "command (m/s)", "stroke": _rgb(COMMAND_COLOR), "width": 2}),
                                   title="speed", **common)
        self.deviation = gui.add_uplot(empty, (x, {"label": "deviation (mm)", "stroke": _rgb(IDEAL_COLOR), "width": 2}),
                                       title="command - idealized curve", **common)
        self.assist = gui.add_uplot(empty, (x, {"label": "w1 / k_u", "stroke": "rgb(90,90,140)", "width": 2}),
                                    title="assistance (w1 SDC, k_u fixtures)", **common)
        self.latency = gui.add_uplot(empty, (x, {"label": "hand→command (ms)", "stroke": "rgb(80,80,80)", "width": 2}),
                                     title="latency", **common)

    def redraw(self, now: float, force: bool = False) -> bool:
        """Resend the charts (at most every :data:`REDRAW_PERIOD_S` unless ``force``); False when skipped."""
        if not force and now < self._next:
            return False
        self._next = now + REDRAW_PERIOD_S
        t, v = self.series.arrays()
        if len(t) < 2:
            return False
        for handle, keys in ((self.speed, ("hand_speed", "command_speed")), (self.deviation, ("deviation_mm",)),
                             (self.assist, ("assist",)), (self.latency, ("latency_ms",))):
            ok = np.all([np.isfinite(v[k]) for k in keys], axis=0)  # uPlot scales break on NaN: leave gaps out
            if ok.sum() >= 2:
                handle.data = (t[ok], *(v[k][ok] for k in keys))
        return True
