"""Scaffolded virtual fixtures (the SVF baseline): Marayong et al. 2003's guidance, as paper section 3.2 uses it.

Each tick, with the hand's motion ``v_u`` since the last tick (scaled 6D):
- the preferred direction ``d`` is the idealized curve's unit tangent at the point nearest the
  control point ``x``;
- ``v_u`` is split by the span projection ``[D] = d d^T`` and the kernel projection ``I - [D]``;
  the motion along ``d`` passes whole, the rest is scaled by the compliance ``k_u`` in [0, 1]
  (0 = a hard fixture, 1 = free motion): ``v_f = [D] v_u + k_u (I - [D]) v_u``;
- an error-correcting direction toward the curve, ``e / max(|e|, e_sat)`` with ``e`` the error from
  ``x`` to its nearest curve point, is mixed in with ``k_b`` (the paper's static 0.2);
- the mixed direction is scaled to the user's speed ``|v_u|`` (the paper: "scales the mixed velocity
  vector to match the user's current velocity"), and ``x`` advances by it.
Driven by velocities, the control point can skate past a goal: the failure section 3.2 predicts.
"""

from __future__ import annotations

import numpy as np

from solver.controllers.controller import Controller
from solver.curves import IdealizedCurve
from solver.errors import SolverError
from solver.validation import finite_array, number_in


class ScaffoldedVirtualFixture(Controller):
    """Velocity-based guidance along ``curve`` with compliance ``k_u`` and grounding gain ``k_b``.

    curve: the idealized curve; the control point starts at its start (the robot's current pose).
    k_u: compliance on the non-preferred part of the user's motion, in [0, 1].
    k_b: weight of the direction back to the curve, in [0, 1] (paper: 0.2).
    error_saturation: error (scaled m, > 0) beyond which the grounding direction has unit length;
        below it, it shrinks with the error so the point settles on the curve without chatter.
    """

    name = "svf"

    def __init__(self, curve: IdealizedCurve, *, k_u: float = 0.4, k_b: float = 0.2, error_saturation: float = 0.01):
        if not isinstance(curve, IdealizedCurve):
            raise SolverError(f"curve must be a Polyline or Circle; got {type(curve).__name__}")
        self.curve = curve
        self.metric = curve.metric
        self.k_u = number_in("k_u", k_u, 0.0, 1.0)
        self.k_b = number_in("k_b", k_b, 0.0, 1.0)
        self.error_saturation = number_in("error_saturation", error_saturation, 0.0, 1.0, low_open=True)
        self._x = self.metric.scale(curve.start)
        self._u_prev: np.ndarray | None = None

    @property
    def control_point(self) -> np.ndarray:
        """The current commanded point (unscaled 6D)."""
        return self.metric.unscale(self._x)

    def update(self, u) -> np.ndarray:
        us = self.metric.scale(finite_array("hand point u", u, (6,)))
        if self._u_prev is None:
            self._u_prev = us
            return self.control_point
        v_u = us - self._u_prev
        self._u_prev = us
        speed = float(np.linalg.norm(v_u))
        if speed < 1e-12:
            return self.control_point  # fixtures move only with the user
        x_unscaled = self.metric.unscale(self._x)
        s = self.curve.nearest(x_unscaled)
        d = self.curve.tangent(s)
        error = self.metric.scale(self.curve.point(s)) - self._x
        along = d * float(np.dot(d, v_u))
        v_f = along + self.k_u * (v_u - along)
        direction = v_f / speed + self.k_b * error / max(float(np.linalg.norm(error)), self.error_saturation)
        norm = float(np.linalg.norm(direction))
        if norm > 1e-12:
            self._x = self._x + direction * (speed / norm)
        return self.control_point

    def display(self) -> dict:
        return {"idealized": self.curve.sample(64), "projection": self.control_point}
