"""Leaving IK dead ends, as Trac-IK does: when tracking stalls, solve from other seeds and steer there.

The per-tick IK is a local method: it follows the pose error's gradient from the last command. A
goal can be reachable while that gradient leads into a joint limit or against the body (a local
minimum), e.g. an elbow bent the wrong way at its limit, a wrist wound up at +pi when the goal
wants it at -pi + a bit. Then the tool sits centimetres from a goal it could reach.

The watch: a tick *misses* its goal beyond ``stall_position_m`` / ``stall_rotation_rad``. While
ticks miss, the (position + rotation-weighted) error must fall by ``stall_progress`` within
``stall_window_s``; an arm with a joint at ``stall_saturation`` of its velocity limit that closes in
(or chases a moving goal) is not stuck and restarts the window. A window without progress starts a
search. Once per goal at rest, an arm closing in at its speed limit is probed: the goal solved
statically from where it is; if that ends at a joint limit short of the goal, the arm is running
into a dead end (e.g. down the far side of an elbow's fold), and a search starts before it gets there.

The search: one seed per tick (so no tick pays for more than one static solve), each solved
statically by a second solver (no escape of its own, ``dt = 1 s``: the bounds per step are the
joint limits and 1 s of joint speed, clearance from the body stays a hard constraint): the
current joints, the last joints that reached a goal, the rest posture, then
``escape_random_seeds`` random configurations within the limits (Trac-IK's random restarts). The
first that reaches the goal (the reach tolerances, clear of the body) is the escape solution; when
none does, the goal counts as out of reach and the next search waits twice as long (up to 1 s).

The escape: each tick the second solver moves the escape solution along with the goal, and the arm
takes a joint-space step toward it (``ik_kernel.joint_goal_step``: a straight line in joint space
at the velocity limit, joint limits and clearance hard, never a jump). Within
``escape_handover_rad`` of it on every joint, tracking resumes from there. The escape ends early
when the goal leaves the reach of the escape solution or the arm stops closing in on it.
"""

from __future__ import annotations

import numpy as np

MAX_BACKOFF = 20.0
"""A failed search waits at most this many stall windows before the next one."""


class DeadEndEscape:
    """Stall watch, seed search and escape steering of one :class:`~solver.robot.ik.IkSolver`.

    ``solver_cls`` is the IkSolver class itself (for the second solver; this module must not import it).
    """

    def __init__(self, solver, solver_cls) -> None:
        cfg = solver.config
        self._cfg = cfg
        model = solver.model
        self._lower = np.array(model.lower)
        self._upper = np.array(model.upper)
        self._posture = np.array(solver.posture_q)
        self._vmin = float(np.min(model.velocity_limit))
        self._shadow = solver_cls(model, cfg.model_copy(update={"escape": False}))
        self._rotation_weight = cfg.rotation_weight_m_per_rad
        self.clear_counts()
        self.reset()

    # -- state --------------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the watch, any search and any escape (the solver was reset)."""
        self.escaping = False
        self._q_goal: np.ndarray | None = None
        self._seeds: list[np.ndarray] = []
        self._window_err = np.inf
        self._window_t = 0.0
        self._backoff = 1.0
        self._q_good = self._posture.copy()
        self._last_goal = None
        self._prev_err = np.inf
        self._probed = False
        self._rng = np.random.default_rng(0)  # deterministic restarts: the same inputs, the same commands

    def clear_counts(self) -> None:
        self._searches = 0
        self._escapes = 0
        self._escape_ticks = 0

    def counts(self) -> dict[str, int]:
        """Searches begun, escapes started and ticks spent escaping."""
        return {"searches": self._searches, "escapes": self._escapes, "escape_ticks": self._escape_ticks}

    # -- after a tracking tick ----------------------------------------------------------------
    def after_track(self, result, q_prev, vel, dt: float, target_p, target_R) -> None:
        """Watch the tick's outcome; go on with (or start) a search when tracking stalled."""
        cfg = self._cfg
        if result.reachable:
            self._q_good = result.q
        if result.position_error_m <= cfg.stall_position_m and result.rotation_error_rad <= cfg.stall_rotation_rad:
            self._window_err = np.inf
            self._prev_err = np.inf
            self._seeds = []
            self._backoff = 1.0
            return
        err = result.position_error_m + self._rotation_weight * result.rotation_error_rad
        goal_moved = self._goal_moved(target_p, target_R)
        speed_share = float(np.max(np.abs(result.q - q_prev) / (vel * dt)))
        closing = goal_moved or err < self._prev_err
        self._prev_err = err
        if goal_moved:
            self._probed = False
        if err <= (1.0 - cfg.stall_progress) * self._window_err:  # progress: not stuck
            self._restart_window(err)
            self._seeds = []
            return
        self._q_now = result.q
        if self._seeds:  # a search under way: one seed a tick
            self._try_seed(self._seeds.pop(0), target_p, target_R, err)
            return
        if closing and speed_share >= cfg.stall_saturation:
            # an arm as fast as it may behind a moving goal or closing in on a still one: not stuck, unless
            # (probed once per still goal) where it heads is a dead end: the goal solved from here fails
            self._restart_window(err)
            if not goal_moved and not self._probed:
                self._probed = True
                if self._solve_static(target_p, target_R, result.q) is None and self._static_at_limit:
                    self._begin_search(with_current=False)  # the way it goes ends at a joint limit
            return
        self._window_t += dt
        if self._window_t >= cfg.stall_window_s * self._backoff:
            self._begin_search(with_current=True)
            self._try_seed(self._seeds.pop(0), target_p, target_R, err)

    def _begin_search(self, with_current: bool) -> None:
        self._searches += 1
        self._seeds = ([self._q_now] if with_current else []) + [self._q_good, self._posture]
        self._seeds += [self._rng.uniform(self._lower, self._upper) for _ in range(self._cfg.escape_random_seeds)]

    def _goal_moved(self, target_p, target_R) -> bool:
        """True when the goal moved since the last tick by more than the stall tolerances."""
        last = self._last_goal
        self._last_goal = (target_p.copy(), target_R.copy())
        if last is None:
            return True
        dp = float(np.max(np.abs(target_p - last[0])))
        dR = float(np.max(np.abs(target_R - last[1])))  # ~ the angle (rad) for small turns
        return dp > 1e-6 or dR > 1e-6

    def _restart_window(self, err: float) -> None:
        self._window_err = err
        self._window_t = 0.0

    def _try_seed(self, seed, target_p, target_R, err: float) -> None:
        q = self._solve_static(target_p, target_R, seed)
        if q is not None:
            self._seeds = []
            self._start(q)
        elif not self._seeds:  # the search found nothing: the goal is out of reach; look again later
            self._backoff = min(2.0 * self._backoff, MAX_BACKOFF)
            self._restart_window(err)

    def _solve_static(self, target_p, target_R, seed) -> np.ndarray | None:
        """The goal solved from ``seed`` by the second solver, or None if it does not get there."""
        shadow = self._shadow
        shadow.reset()
        q = np.minimum(np.maximum(seed, self._lower), self._upper)
        for _ in range(self._cfg.escape_seed_solves):
            r = shadow.solve(target_p, target_R, q, 1.0)
            q = r.q
            if r.reachable and r.min_clearance_m >= 0.0:
                return q
        self._static_at_limit = bool(np.any(q <= self._lower + 1e-9) or np.any(q >= self._upper - 1e-9))
        return None

    def _start(self, q_goal: np.ndarray) -> None:
        self.escaping = True
        self._q_goal = q_goal
        self._escapes += 1
        self._escape_dist = float(np.max(np.abs(q_goal - self._q_now)))
        self._escape_t = 0.0

    # -- while escaping -----------------------------------------------------------------------
    def follow(self, target_p, target_R, q_prev, vel, dt: float) -> np.ndarray | None:
        """Move the escape solution with the goal; the tick's joint-space step goal (rad), or None when it ended."""
        r = self._shadow.solve(target_p, target_R, self._q_goal, 1.0)
        if not r.reachable:
            self._end()
            return None
        self._q_goal = r.q
        step = r.q - q_prev
        ratio = float(np.max(np.abs(step) / (vel * dt)))
        return step / ratio if ratio > 1.0 else step  # a straight line in joint space, at the speed limit

    def after_steer(self, q, dt: float) -> None:
        """Count the tick; hand back to tracking near the solution, give up when the arm stops closing in."""
        self._escape_ticks += 1
        dist = float(np.max(np.abs(q - self._q_goal)))
        if dist <= self._cfg.escape_handover_rad:
            self._end()
            return
        self._escape_t += dt
        if self._escape_t >= self._cfg.stall_window_s:
            # a quarter of what the slowest joint could do in the window, else blocked (by the body):
            # track again, search later
            if self._escape_dist - dist < 0.25 * self._vmin * self._escape_t:
                self._backoff = min(2.0 * self._backoff, MAX_BACKOFF)
                self._end()
                return
            self._escape_dist = dist
            self._escape_t = 0.0

    def _end(self) -> None:
        self.escaping = False
        self._q_goal = None
        self._restart_window(np.inf)
