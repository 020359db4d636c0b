"""A circle in a position plane at a fixed rotation (stirring)."""

from __future__ import annotations

import numpy as np

from solver.curves.curve import IdealizedCurve
from solver.errors import SolverError
from solver.kernels.idealized import KIND_CIRCLE, nearest_on_circle
from solver.space import Metric6D
from solver.validation import finite_array, number_in


class Circle(IdealizedCurve):
    """Closed circle: centre (m), unit normal, radius (m), the fixed rotation vector (rad), start direction.

    The point at arc length ``s`` is ``center + radius (cos(s/r) e1 + sin(s/r) e2)`` with ``e1`` the unit
    direction from the centre towards ``start_toward`` (projected into the plane) and
    ``e2 = normal x e1``: positive ``s`` turns counter-clockwise about ``normal``.
    """

    closed = True

    def __init__(
        self,
        center,
        normal,
        radius: float,
        *,
        rotation=(0.0, 0.0, 0.0),
        start_toward=None,
        metric: Metric6D | None = None,
    ) -> None:
        self.metric = metric or Metric6D()
        self.center_xyz = finite_array("center", center, (3,))
        n = finite_array("normal", normal, (3,))
        if np.linalg.norm(n) < 1e-9:
            raise SolverError("normal must be a non-zero 3-vector")
        n = n / np.linalg.norm(n)
        self.radius = number_in("radius", radius, 0.0, 10.0, low_open=True)
        self.rotation = finite_array("rotation", rotation, (3,))
        if start_toward is None:
            helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
            e1 = helper - n * np.dot(helper, n)
        else:
            e1 = finite_array("start_toward", start_toward, (3,)) - self.center_xyz
            e1 = e1 - n * np.dot(e1, n)
            if np.linalg.norm(e1) < 1e-9:
                raise SolverError("start_toward must not lie on the circle's axis")
        e1 = e1 / np.linalg.norm(e1)
        self.normal = n
        self.e1_xyz = e1
        self.e2_xyz = np.cross(n, e1)
        self._center = self.metric.scale(np.concatenate([self.center_xyz, self.rotation]))
        self._e1 = np.concatenate([self.e1_xyz, np.zeros(3)])
        self._e2 = np.concatenate([self.e2_xyz, np.zeros(3)])
        self._scratch = np.empty(6)

    @property
    def length(self) -> float:
        return float(2.0 * np.pi * self.radius)

    def angle_of(self, x) -> float:
        """Angle (rad, in (-pi, pi]) of the unscaled 6D point ``x`` about the centre, from ``e1``."""
        xs = self.metric.scale(finite_array("point", x, (6,)))
        return float(nearest_on_circle(self._center, self._e1, self._e2, self.radius, xs, self._scratch))

    def point(self, s: float) -> np.ndarray:
        a = float(s) / self.radius
        p = self._center + self.radius * (np.cos(a) * self._e1 + np.sin(a) * self._e2)
        return self.metric.unscale(p)

    def tangent(self, s: float) -> np.ndarray:
        a = float(s) / self.radius
        return -np.sin(a) * self._e1 + np.cos(a) * self._e2

    def nearest(self, x) -> float:
        return (self.angle_of(x) % (2.0 * np.pi)) * self.radius

    def kernel_args(self) -> tuple:
        return (KIND_CIRCLE, np.vstack([self._center, self._e1, self._e2]), np.array([self.radius]))

    def restarted_at(self, pose6) -> "Circle":
        return self

    def radial_distance(self, position) -> float:
        """In-plane distance (m) of a 3D position from the centre."""
        d = finite_array("position", position, (3,)) - self.center_xyz
        d = d - self.normal * np.dot(d, self.normal)
        return float(np.linalg.norm(d))
