"""Shared Dynamic Curves (paper section 4): a particle-flow curve that blends the hand with an idealized path."""

from __future__ import annotations

import math

import numpy as np

from solver.controllers.controller import Controller
from solver.curves import Circle, IdealizedCurve, Polyline
from solver.errors import SolverError
from solver.kernels.spline import fit_spline, sample_spline
from solver.kernels.step import INVALID_INPUT, SdcBuffers, sdc_step
from solver.space import Metric6D
from solver.validation import finite_array, number_in
from solver.weights import goal_weights


class SharedDynamicCurve(Controller):
    """One task segment's Shared Dynamic Curve.

    Each ``update(u)`` moves the particles two sweeps (start -> goal, goal -> start) toward their
    aggregated goal points (hand pull g1 with rank falloff, start location g2, idealized-curve
    projection g3, neighbours' midpoint g4), refits the C2 spline through them and returns the hand's
    projection onto it, searched near the previous projection.

    Parameters (all checked; a bad one raises ``SolverError`` naming it and the allowed range):
        curve: the idealized curve (``Polyline`` or ``Circle``); particles start evenly spaced on it.
        n_particles: particles on the curve, >= 3 (open) or >= 4 (closed); ~30 in the paper.
        w1: scaffolding dial in [0, 1] (0 = strongest assistance, 1 = pure user motion).
        a: rank falloff constant (> 0) of g1's weight 1 / (1 + a phi^2); 0.01 for ~30 particles.
        v_max: largest move of one particle in one sweep (scaled m, > 0).
        weight_ratios: w2 : w3 : w4, scaled to share 1 - w1 (default equal).
        projection_window: the projection searches this many spline pieces either side of its last
            position (>= 1); 0 picks max(2, 10 % of the pieces).
        max_projection_step: farthest the projection travels along the curve in one update (scaled
            m, > 0): a hand cutting the inside of a corner moves the command around it, not across.
        stop_at_goal: on an open curve, the command is kept on the near side of the goal plane (through
            the goal, normal to the idealized curve's final direction), so a hand pushing past the goal
            bends the curve but never carries the command beyond the goal. An idealized curve that
            itself passes that plane before its goal is refused with this option on.
    """

    name = "sdc"

    def __init__(
        self,
        curve: IdealizedCurve,
        *,
        n_particles: int = 30,
        w1: float = 0.4,
        a: float = 0.01,
        v_max: float = 0.01,
        weight_ratios=(1.0, 1.0, 1.0),
        projection_window: int = 0,
        max_projection_step: float = 0.01,
        stop_at_goal: bool = True,
    ) -> None:
        if not isinstance(curve, IdealizedCurve):
            raise SolverError(f"curve must be a Polyline or Circle; got {type(curve).__name__}")
        minimum = 4 if curve.closed else 3
        if not isinstance(n_particles, (int, np.integer)) or isinstance(n_particles, bool) or not (
            minimum <= n_particles <= 100_000
        ):
            raise SolverError(f"n_particles must be an integer in [{minimum}, 100000]; got {n_particles!r}")
        self.curve = curve
        self.metric = curve.metric
        self.closed = curve.closed
        self.n_particles = int(n_particles)
        self.a = number_in("a", a, 0.0, 1e6, low_open=True)
        self.v_max = number_in("v_max", v_max, 0.0, 1e3, low_open=True)
        self.max_projection_step = number_in("max_projection_step", max_projection_step, 0.0, 1e3, low_open=True)
        self._ratios = finite_array("weight_ratios", weight_ratios, (3,))
        self._weights = goal_weights(w1, self._ratios)
        if not isinstance(projection_window, (int, np.integer)) or projection_window < 0:
            raise SolverError(f"projection_window must be a non-negative integer; got {projection_window!r}")
        pieces = self.n_particles if self.closed else self.n_particles - 1
        self.projection_window = int(projection_window) or max(2, math.ceil(0.1 * pieces))
        kind, verts, cum = curve.kernel_args()
        self._state = SdcBuffers(
            self.metric.scale(curve.sample(self.n_particles)), kind, verts, cum,
            self.metric.weights, self.closed, self.projection_window,
            goal_direction=self._goal_direction(curve) if stop_at_goal else None,
        )
        self._state.params[:4] = self._weights
        self._state.params[4] = self.a
        self._state.params[5] = self.v_max
        self._state.params[6] = self.max_projection_step
        self._state.out[:] = curve.start

    @staticmethod
    def _goal_direction(curve: IdealizedCurve):
        if curve.closed:
            return None
        direction = curve.tangent(curve.length)
        if isinstance(curve, Polyline):
            scaled = curve.metric.scale(curve.waypoints)
            past = (scaled - scaled[-1]) @ direction
            if np.any(past > 1e-9):
                k = int(np.argmax(past > 1e-9))
                raise SolverError(
                    f"waypoint {k} lies past the goal plane of its curve; split the segment there or pass stop_at_goal=False"
                )
        return direction

    @classmethod
    def from_waypoints(
        cls,
        waypoints,
        *,
        n_particles: int = 30,
        w1: float = 0.4,
        a: float = 0.01,
        v_max: float = 0.01,
        closed: bool = False,
        length_per_radian: float = 0.1,
        weight_ratios=(1.0, 1.0, 1.0),
        projection_window: int = 0,
        max_projection_step: float = 0.01,
        stop_at_goal: bool = True,
    ) -> "SharedDynamicCurve":
        """An SDC on straight segments through ``waypoints`` ((m, 6) of ``[x, y, z, rx, ry, rz]``, m and rad).

        ``closed`` joins the last waypoint back to the first; ``length_per_radian`` (m/rad) scales
        rotation in 6D distances.
        """
        curve = Polyline(waypoints, metric=Metric6D(length_per_radian), closed=closed)
        return cls(
            curve,
            n_particles=n_particles,
            w1=w1,
            a=a,
            v_max=v_max,
            weight_ratios=weight_ratios,
            projection_window=projection_window,
            max_projection_step=max_projection_step,
            stop_at_goal=stop_at_goal,
        )

    @classmethod
    def from_circle(cls, circle: Circle, **kwargs) -> "SharedDynamicCurve":
        """An SDC on a closed circle (stirring); keyword arguments as for the constructor."""
        return cls(circle, **kwargs)

    # -- the scaffolding dial ------------------------------------------------------------------
    @property
    def w1(self) -> float:
        """The scaffolding weight w1 in [0, 1]; setting it rescales w2..w4 so all four sum to 1."""
        return float(self._weights[0])

    @w1.setter
    def w1(self, value: float) -> None:
        self._weights = goal_weights(value, self._ratios)
        self._state.params[:4] = self._weights

    @property
    def weights(self) -> np.ndarray:
        """(w1, w2, w3, w4), summing to 1."""
        return self._weights.copy()

    # -- state ---------------------------------------------------------------------------------
    @property
    def particles(self) -> np.ndarray:
        """Particle positions, (n, 6) unscaled ``[x, y, z, rx, ry, rz]`` (a copy)."""
        return self.metric.unscale(self._state.mu)

    @property
    def start_locations(self) -> np.ndarray:
        """Where each particle started (g2), (n, 6) unscaled."""
        return self.metric.unscale(self._state.sigma)

    @property
    def projection_parameter(self) -> float:
        """The last projection's particle parameter: piece index + fraction, in [0, n - 1] (open)."""
        return float(self._state.param[0])

    @property
    def projection(self) -> np.ndarray:
        """The last projected point (unscaled 6D)."""
        return self._state.out.copy()

    def curve_samples(self, per_piece: int = 4) -> np.ndarray:
        """The smooth curve through the particles, sampled (unscaled (m, 6)), as of the last update."""
        pieces = self.n_particles if self.closed else self.n_particles - 1
        out = np.empty((pieces * per_piece + (0 if self.closed else 1), 6))
        st = self._state
        fit_spline(st.mu, self.closed, st.knots, st.second)
        sample_spline(st.mu, st.knots, st.second, self.closed, per_piece, out)
        return self.metric.unscale(out)

    def display(self) -> dict:
        return {
            "particles": self.particles,
            "curve": self.curve_samples(),
            "idealized": self.curve.sample(64),
            "projection": self.projection,
        }

    # -- the update ----------------------------------------------------------------------------
    def update(self, u) -> np.ndarray:
        """Advance the particle flow one step toward the hand ``u`` and return its projection (6,).

        ``u``: the hand's 6D point (m, rad) in the task frame; NaN, inf or a wrong shape raises
        ``ValueError`` (a ``SolverError``) naming the problem, and leaves the curve unchanged.
        """
        if not (type(u) is np.ndarray and u.dtype == np.float64 and u.shape == (6,)):
            u = finite_array("hand point u", u, (6,))
        if sdc_step(self._state.buf, self._state.ibuf, u) == INVALID_INPUT:
            finite_array("hand point u", u, (6,))  # raises, naming the bad element
        return self._state.out.copy()
