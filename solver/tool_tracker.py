"""From the commanded 6D point to joint angles: the last two steps of paper section 3.1 (split, IK).

``ToolTracker`` keeps the arm's joint state between ticks: it turns the controller's 6D point into a
position and orientation goal (``R = exp(r) @ R_ref``), runs one IK tick from the previous joint
angles, and reports where the tool really is. Pure: the control period ``dt`` (s) is passed in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver.errors import SolverError
from solver.kernels.so3 import point6_of_pose, rotation_of_point6
from solver.robot import ArmModel, IkResult, IkSolver, load_arm_model
from solver.rotations import pose6_from_pose, pose_from_pose6
from solver.validation import finite_array


SPEED_DAMPING = 0.01
"""Damping (m) of the Jacobian inverse in :meth:`ToolTracker.tool_speed_limit`: near a singularity the speed stays finite."""


@dataclass(frozen=True)
class TrackStep:
    """One tick: joint command ``q`` (rad), the tool's 6D pose there, and the IK's report."""

    q: np.ndarray
    tool_pose6: np.ndarray
    ik: IkResult


class ToolTracker:
    """Drives the arm's tool through 6D points relative to the reference orientation ``R_ref``.

    model: the arm (default: the DRC-Hubo+ right arm); ik: its solver (default config);
    reference_rotation: R_ref (3x3), the orientation a 6D rotation of 0 means (default: the tool's
    orientation at the model's start configuration).
    """

    def __init__(self, model: ArmModel | None = None, ik: IkSolver | None = None, reference_rotation=None) -> None:
        self.model = model or load_arm_model()
        self.ik = ik or IkSolver(self.model)
        if reference_rotation is None:
            reference_rotation = self.model.fk(self.model.start_q)[1]
        self.reference_rotation = np.ascontiguousarray(finite_array("reference_rotation", reference_rotation, (3, 3)))
        self.q = np.array(self.model.start_q, dtype=np.float64)

    def tool_pose6(self, q=None) -> np.ndarray:
        """The tool's 6D pose (m, rad) at ``q`` (default: the current joint angles)."""
        p, R = self.model.fk(self.q if q is None else q)
        return pose6_from_pose(p, R, self.reference_rotation)

    def settle(self, pose6, *, dt: float = 0.01, max_ticks: int = 2000, tolerance_m: float = 1e-4, seed=None) -> np.ndarray:
        """Move (in simulation, within the velocity limits) to ``pose6`` and return the joint angles.

        This is how a task's pre-set initial configuration is found from its start pose; ``seed`` (rad, the
        study's ``start_joints_rad``) starts it from the lab's chosen posture, so it ends there. Raises
        ``SolverError`` if the pose is not reached within ``max_ticks``.
        """
        target = finite_array("start pose", pose6, (6,))
        if seed is not None:
            self.q = self.model.check_q(seed, "start joints").copy()
        p, R = pose_from_pose6(target, self.reference_rotation)
        for _ in range(max_ticks):
            result = self.ik.solve(p, R, self.q, dt)
            self.q = result.q
            if result.position_error_m < tolerance_m and result.rotation_error_rad < 10 * tolerance_m:
                self.ik.reset()
                return self.q.copy()
        raise SolverError(
            f"start pose {target.round(3).tolist()} not reached (error {result.position_error_m:.4f} m, "
            f"{result.rotation_error_rad:.4f} rad); choose a pose inside the arm's workspace"
        )

    def tool_speed_limit(self, direction6, length_per_radian_m: float) -> float:
        """The fastest the tool can move (m/s, scaled 6D) along ``direction6`` at the current joints.

        ``direction6``: a unit direction of the 6D point in the scaled space (rotation counted at
        ``length_per_radian_m``). The joint velocities of a damped least-squares solution
        ``J^T (J J^T + lambda^2 I)^-1 t`` for that tool twist, scaled until the first joint reaches its
        velocity limit (the world-frame angular velocity is taken as the rotation vector's rate).
        """
        d = np.asarray(direction6, dtype=np.float64)
        twist = np.concatenate([d[:3], d[3:] / length_per_radian_m])
        J = self.model.jacobian(self.q)
        qdot = J.T @ np.linalg.solve(J @ J.T + SPEED_DAMPING**2 * np.eye(6), twist)
        need = float(np.max(np.abs(qdot) / self.model.velocity_limit))
        return np.inf if need <= 0.0 else 1.0 / need

    def track(self, command6, dt: float) -> TrackStep:
        """One control tick toward the 6D point ``command6`` over ``dt`` seconds."""
        c = np.ascontiguousarray(command6, dtype=np.float64)
        if c.shape != (6,):
            c = finite_array("command6", c, (6,))  # raises, naming the shape
        target_R = np.empty((3, 3))
        rotation_of_point6(c, self.reference_rotation, target_R)  # R = exp(r) R_ref (NaN in, NaN out: the IK names it)
        result = self.ik.solve(c[:3], target_R, self.q, dt)
        self.q = result.q
        tool = np.empty(6)
        point6_of_pose(result.tool_position, result.tool_rotation, self.reference_rotation, tool)
        return TrackStep(self.q.copy(), tool, result)
