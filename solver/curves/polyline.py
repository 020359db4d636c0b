"""Straight 6D segments between waypoints (toy-on-peg, pouring)."""

from __future__ import annotations

import numpy as np

from solver.curves.curve import IdealizedCurve
from solver.errors import SolverError
from solver.kernels.idealized import KIND_POLYLINE, nearest_on_polyline
from solver.space import Metric6D
from solver.validation import finite_array

_MIN_SEGMENT_M = 1e-9


class Polyline(IdealizedCurve):
    """Straight segments through ``waypoints`` ((m, 6) unscaled, m >= 2); ``closed`` joins last to first."""

    def __init__(self, waypoints, *, metric: Metric6D | None = None, closed: bool = False) -> None:
        self.metric = metric or Metric6D()
        self.closed = bool(closed)
        pts = finite_array("waypoints", waypoints, (None, 6))
        if pts.shape[0] < 2:
            raise SolverError(f"waypoints must hold at least 2 points; got {pts.shape[0]}")
        if self.closed and pts.shape[0] < 3:
            raise SolverError(f"a closed polyline needs at least 3 waypoints; got {pts.shape[0]}")
        self.waypoints = pts
        verts = pts if not self.closed else np.vstack([pts, pts[:1]])
        scaled = self.metric.scale(verts)
        seg = np.linalg.norm(np.diff(scaled, axis=0), axis=1)
        if np.any(seg < _MIN_SEGMENT_M):
            k = int(np.argmax(seg < _MIN_SEGMENT_M))
            raise SolverError(f"waypoints {k} and {(k + 1) % len(pts)} coincide; consecutive waypoints must differ")
        self._verts = np.ascontiguousarray(scaled)
        self._cum = np.concatenate([[0.0], np.cumsum(seg)])
        self._scratch = np.empty(6)

    @property
    def length(self) -> float:
        return float(self._cum[-1])

    def _wrap(self, s: float) -> float:
        if self.closed:
            return float(s) % self.length
        return min(max(float(s), 0.0), self.length)

    def _segment(self, s: float) -> tuple[int, float]:
        s = self._wrap(s)
        k = int(np.searchsorted(self._cum, s, side="right") - 1)
        k = min(max(k, 0), len(self._cum) - 2)
        t = (s - self._cum[k]) / (self._cum[k + 1] - self._cum[k])
        return k, t

    def point(self, s: float) -> np.ndarray:
        k, t = self._segment(s)
        p = self._verts[k] + t * (self._verts[k + 1] - self._verts[k])
        return self.metric.unscale(p)

    def tangent(self, s: float) -> np.ndarray:
        k, _ = self._segment(s)
        d = self._verts[k + 1] - self._verts[k]
        return d / np.linalg.norm(d)

    def nearest(self, x) -> float:
        xs = self.metric.scale(finite_array("point", x, (6,)))
        return float(nearest_on_polyline(self._verts, self._cum, xs, self._scratch))

    def kernel_args(self) -> tuple:
        return (KIND_POLYLINE, self._verts, self._cum)

    def restarted_at(self, pose6) -> "Polyline":
        pose = finite_array("pose", pose6, (6,))
        if self.closed:
            return self
        rest = self.waypoints[1:]
        if self.metric.distance(pose, rest[0]) < _MIN_SEGMENT_M:
            rest = rest[1:] if len(rest) > 1 else rest
            if len(rest) == 1 and self.metric.distance(pose, rest[0]) < _MIN_SEGMENT_M:
                # Already at the goal: a tiny segment keeps the curve well defined.
                return Polyline(np.vstack([pose, rest[0] + 1e-6]), metric=self.metric)
        return Polyline(np.vstack([pose, rest]), metric=self.metric)
