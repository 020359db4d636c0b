"""Joint limits of the arm, from the robot model (``solver.robot``) or given explicitly."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot_bridge.hubo.errors import HuboError

N_JOINTS = 7


def _array(name: str, value) -> np.ndarray:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise HuboError(f"{name} must be 7 numbers; got {value!r}") from None
    if arr.shape != (N_JOINTS,) or not np.all(np.isfinite(arr)):
        raise HuboError(f"{name} must be 7 finite numbers; got {value!r}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class JointLimits:
    """Position limits (rad) and speed limits (rad/s) of the 7 arm joints."""

    lower: np.ndarray
    """Lower position limits (rad), shape (7,)."""
    upper: np.ndarray
    """Upper position limits (rad), shape (7,), each > lower."""
    velocity: np.ndarray
    """Speed limits (rad/s), shape (7,), each > 0."""
    names: tuple[str, ...] = ("RSP", "RSR", "RSY", "REP", "RWY", "RWP", "RWR")
    """Joint names in command order."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "lower", _array("lower", self.lower))
        object.__setattr__(self, "upper", _array("upper", self.upper))
        object.__setattr__(self, "velocity", _array("velocity", self.velocity))
        if np.any(self.upper <= self.lower):
            j = int(np.argmax(self.upper <= self.lower))
            raise HuboError(f"joint {self.names[j]}: upper limit {self.upper[j]} rad must exceed lower {self.lower[j]} rad")
        if np.any(self.velocity <= 0):
            raise HuboError(f"velocity limits must be > 0 rad/s; got {self.velocity.tolist()}")
        if len(self.names) != N_JOINTS:
            raise HuboError(f"names must list 7 joints; got {self.names}")

    def clamp(self, q: np.ndarray) -> np.ndarray:
        """``q`` (rad) clipped into [lower, upper]."""
        return np.clip(q, self.lower, self.upper)


def load_joint_limits() -> JointLimits:
    """Limits of the project's arm model: ``solver.robot.load_arm_model()`` (URDF)."""
    from solver.robot import load_arm_model

    model = load_arm_model()
    return JointLimits(lower=model.lower, upper=model.upper, velocity=model.velocity_limit, names=tuple(model.joint_names))


def load_start_q() -> np.ndarray:
    """The arm model's start configuration (rad), shape (7,)."""
    from solver.robot import load_arm_model

    return np.array(load_arm_model().start_q, dtype=np.float64)
