"""Edge hits of the stirring task: the tool leaving the band between the pan's inner tube and outer wall."""

from __future__ import annotations

import math

import numpy as np

from solver.validation import finite_array, number_in


class EdgeBand:
    """An annulus around a vertical axis; leaving it is an edge hit.

    center: a point on the pan's axis (m); normal: the axis direction; inner_radius_m and
    outer_radius_m: the radii (m) at which the tool touches the central tube and the outer wall;
    release_m: how far (m) the tool must come back inside before another hit can count (hysteresis,
    so one graze is one hit).
    """

    def __init__(self, center, normal, inner_radius_m: float, outer_radius_m: float, release_m: float = 0.005):
        self.center = finite_array("edge band center", center, (3,))
        n = finite_array("edge band normal", normal, (3,))
        self.normal = n / np.linalg.norm(n)
        self.inner = number_in("inner_radius_m", inner_radius_m, 0.0, 10.0)
        self.outer = number_in("outer_radius_m", outer_radius_m, self.inner, 10.0, low_open=True)
        self.release = number_in("release_m", release_m, 0.0, (self.outer - self.inner) / 2)
        self.hits = 0
        self._touching = False

    def radial(self, position) -> float:
        """In-plane distance (m) of ``position`` from the axis."""
        d = np.asarray(position, dtype=np.float64)[:3] - self.center
        v = d - self.normal * float(d @ self.normal)
        return math.sqrt(float(v @ v))  # not np.linalg.norm: this runs on every control tick

    def update(self, position) -> bool:
        """Feed the tool position (m); True when this sample starts a new edge hit."""
        r = self.radial(position)
        if self._touching:
            if self.inner + self.release < r < self.outer - self.release:
                self._touching = False
            return False
        if r <= self.inner or r >= self.outer:
            self._touching = True
            self.hits += 1
            return True
        return False
