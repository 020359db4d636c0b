"""A bound on how fast the commanded point moves: never faster than the arm can follow, nor a lunge past the hand.

Strong assistance can move the command much faster than the person moves: SDC at w1 = 0.1 on
stirring commanded the tool at up to 0.87 m/s while the hand moved at most 0.33 m/s, and the arm
(1.5 rad/s a joint) trailed by 46-60 mm. Assistance should guide, never lunge. So each tick the
command may move (in the study's scaled 6D, m; rotation at ``length_per_radian``) at most

    dt * max( min( max(hand_speed_ratio * v_hand, floor_m_s),  arm_speed_share * v_arm(direction) ),  v_hand )

with ``v_hand`` the hand's fastest speed over the last ``hand_speed_window_s`` (m/s) and ``v_arm``
the speed (m/s) at which the arm can move the tool along the step's direction at its current joints
with every joint within its velocity limit (``ToolTracker.tool_speed_limit``, through the
Jacobian; wired by whoever owns the arm). The arm's speed cuts only what assistance adds beyond the
hand's own speed: a command that is the hand (direct mimicry) is never held back, since holding it
back near a stretched elbow (where the arm is slow along its length) made the command crawl after the
arm instead of the arm going after the hand at its joint limits. The limited command moves toward the controller's
output along a straight line, so it is a convex combination of points on the goal side of an open
curve's goal plane and never passes it when the controller does not (decision 11 holds).

:class:`SpeedLimitedController` wraps a controller with one shared :class:`CommandSpeedLimit`
(one per trial: it keeps the hand's speed history across segments).
"""

from __future__ import annotations

from collections import deque
from typing import Callable

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from solver.controllers.controller import Controller
from solver.space import Metric6D
from solver.validation import number_in


class CommandSpeedConfig(BaseModel):
    """The command's speed bound (a study setting; SI units)."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    enabled: bool = Field(True, description="Bound the command's speed (False: the controller's output unchanged).")
    hand_speed_ratio: float = Field(
        1.5, gt=0, description="The command moves at most this multiple (1) of the hand's recent speed..."
    )
    floor_m_s: float = Field(
        0.05, ge=0, description="...or at this speed (m/s, scaled 6D), whichever is more: a still hand's command may settle."
    )
    hand_speed_window_s: float = Field(
        0.1, gt=0, description="The hand's speed is its fastest over this recent window (s)."
    )
    arm_speed_share: float = Field(
        1.0, gt=0, le=1, description="Share (1) of the arm's own tool speed (joint velocity limits through the Jacobian) the command may use."
    )


class CommandSpeedLimit:
    """The bound's state for one trial: the hand's recent speeds and the last command (scaled 6D).

    ``arm_speed``: None, or a function (unit direction in scaled 6D, (6,)) -> the arm's largest
    tool speed (m/s) along it; set it once the arm is known.
    """

    def __init__(self, config: CommandSpeedConfig, metric: Metric6D, dt_s: float) -> None:
        self.config = config
        self.metric = metric
        self.dt = number_in("dt_s", dt_s, 0.0, 1.0, low_open=True)
        self.arm_speed: Callable[[np.ndarray], float] | None = None
        self._speeds: deque[float] = deque(maxlen=max(1, int(round(config.hand_speed_window_s / self.dt))))
        self._u_prev: np.ndarray | None = None
        self._c_prev: np.ndarray | None = None
        self.last_bound_m_s = np.inf
        """The bound (m/s) of the last tick (inf before the first)."""
        self.limited = False
        """True when the last tick's command was held back."""

    def restart(self, command6: np.ndarray) -> None:
        """Continue from ``command6`` (unscaled 6D): a new segment's first command, or a reset."""
        self._c_prev = self.metric.scale(command6)

    def apply(self, command6: np.ndarray, u6: np.ndarray) -> np.ndarray:
        """The command (unscaled 6D) after the bound, for the controller's ``command6`` and the hand's ``u6``."""
        us = self.metric.scale(u6)
        if self._u_prev is not None:
            self._speeds.append(float(np.linalg.norm(us - self._u_prev)) / self.dt)
        self._u_prev = us
        cs = self.metric.scale(command6)
        if self._c_prev is None or not self.config.enabled:
            self._c_prev = cs
            self.limited = False
            return command6
        cfg = self.config
        step = cs - self._c_prev
        dist = float(np.linalg.norm(step))
        hand = max(self._speeds, default=0.0)
        bound = max(cfg.hand_speed_ratio * hand, cfg.floor_m_s)
        if self.arm_speed is not None and dist > 1e-12 and bound > hand:
            # the arm's speed cuts what assistance adds, never the hand's own speed: a command that is the
            # hand (direct mimicry) is left alone, and the IK follows it as fast as the joints allow
            bound = max(min(bound, cfg.arm_speed_share * float(self.arm_speed(step / dist))), hand)
        self.last_bound_m_s = bound
        reach = bound * self.dt
        self.limited = dist > reach
        if self.limited:
            cs = self._c_prev + step * (reach / dist)
        self._c_prev = cs
        return self.metric.unscale(cs) if self.limited else command6


class SpeedLimitedController(Controller):
    """``inner``'s command, moved no faster than ``limit`` allows (see the module docstring)."""

    def __init__(self, inner: Controller, limit: CommandSpeedLimit, start6: np.ndarray) -> None:
        self.inner = inner
        self.limit = limit
        self.name = inner.name
        limit.restart(np.asarray(start6, dtype=np.float64))

    def update(self, u) -> np.ndarray:
        command = self.inner.update(u)
        return self.limit.apply(command, np.asarray(u, dtype=np.float64))

    def display(self) -> dict:
        return self.inner.display()

    _OWN = ("inner", "limit", "name")

    def __getattr__(self, name):  # the wrapped controller's own attributes (w1, particles, ...)
        if name in SpeedLimitedController._OWN:
            raise AttributeError(name)
        return getattr(self.inner, name)

    def __setattr__(self, name, value):  # and set on it: ``controller.w1 = 0.7`` changes the running SDC
        if name in SpeedLimitedController._OWN:
            object.__setattr__(self, name, value)
        else:
            setattr(self.inner, name, value)
