"""Per-tick IK of the right arm: track a tool pose within hard joint position and velocity bounds.

Each call to :meth:`IkSolver.solve` is one control tick. Starting from ``q_previous`` (warm start)
it runs up to ``max_iterations`` Gauss-Newton steps, each a small bounded QP (see
``solver.robot.ik_kernel`` for the cost: weighted pose error, Levenberg-Marquardt and
singularity damping, joint velocity and acceleration penalties in the spirit of Relaxed-IK,
a null-space posture term, and linearised clearance constraints against the torso, head and
left arm). The bounds are hard: every command lies inside the joint limits, and no joint moves
more than ``velocity_limit * dt`` in one tick. A goal out of reach ends in the closest pose the
arm can take, with ``reachable=False``; nothing returns NaN.

Pinocchio computes the forward kinematics and Jacobians; the QP runs in numba.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from pydantic import BaseModel, ConfigDict, Field

from solver.errors import SolverError
from solver.robot import ik_kernel as K
from solver.robot.model import ArmModel
from solver.robot.self_collision import FOREARM_RADIUS_M, HAND_RADIUS_M, OBSTACLES, obstacle_array
from solver.validation import finite_array, number_in

Q_PREVIOUS_TOLERANCE_RAD = 1e-6
"""``q_previous`` may exceed a joint limit by this much (rounding); it is clipped, beyond it is an error."""

ROTATION_TOLERANCE = 1e-6
"""A target rotation matrix must satisfy max |R^T R - I| <= this, and det(R) > 0."""


class IkConfig(BaseModel):
    """Weights and tolerances of the IK (frozen; every field has a unit)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    rotation_weight_m_per_rad: float = Field(
        0.2, gt=0, description="Length (m) that one radian of orientation error counts as, against position error (m)."
    )
    velocity_weight: float = Field(
        1e-4, ge=0, description="Penalty (m^2/rad^2) on the tick's joint step: stay near the previous solution."
    )
    acceleration_weight: float = Field(
        1e-4, ge=0, description="Penalty (m^2/rad^2) on the change of the joint step from the last tick."
    )
    posture_weight: float = Field(
        1e-5, ge=0, description="Pull (m^2/rad^2) toward posture_q, acting only in the task's null space."
    )
    posture_q: tuple[float, ...] | None = Field(
        None, description="Rest posture (rad, 7 values) for the redundant DOF; None = the model's start_q."
    )
    damping_min: float = Field(1e-8, ge=0, description="Constant damping (m^2/rad^2) of the Gauss-Newton step.")
    damping_error_gain: float = Field(
        1e-3, ge=0, description="Levenberg-Marquardt damping per squared weighted error (1/rad^2): big errors, short steps."
    )
    singular_damping_max: float = Field(
        1e-2, ge=0, description="Extra damping (m^2/rad^2) at zero manipulability, fading to 0 at manipulability_threshold."
    )
    manipulability_threshold: float = Field(
        0.01, gt=0, description="Manipulability sqrt(det(J J^T)) below which singularity damping starts (start_q: ~0.044)."
    )
    collision_margin_m: float = Field(
        0.02, ge=0, description="Clearance (m) the arm capsules keep from the torso, head and left arm."
    )
    collision_activation_m: float = Field(
        0.10, gt=0, description="Pairs closer than this (m) get a clearance constraint in the tick's QP."
    )
    max_task_step: float = Field(
        0.1, gt=0, description="Largest weighted pose error (m) one Gauss-Newton step aims to remove."
    )
    max_iterations: int = Field(3, ge=1, le=50, description="Gauss-Newton steps per tick at most.")
    qp_max_iterations: int = Field(60, ge=1, description="Active-set iterations per QP at most.")
    converged_position_m: float = Field(
        2e-6, gt=0, description="Position error (m) below which (with converged_rotation_rad) a tick stops iterating."
    )
    converged_rotation_rad: float = Field(
        2e-5, gt=0, description="Rotation error (rad) below which (with converged_position_m) a tick stops iterating."
    )
    reach_position_m: float = Field(
        1e-3, gt=0, description="A goal counts as reached (reachable=True) within this position error (m)..."
    )
    reach_rotation_rad: float = Field(1e-2, gt=0, description="...and within this rotation error (rad).")


@dataclass(frozen=True, slots=True)
class IkResult:
    """Outcome of one tick."""

    q: np.ndarray
    """Joint command (rad, (7,)), always within limits and within velocity_limit*dt of q_previous."""
    reachable: bool
    """True when the tool reached the goal within IkConfig.reach_* this tick."""
    position_error_m: float
    """Distance (m) from the tool to the goal position at ``q``."""
    rotation_error_rad: float
    """Angle (rad) between the tool and goal orientations at ``q``."""
    clipped: bool
    """A joint position or velocity bound was active in the tick's final step."""
    manipulability: float
    """sqrt(det(J J^T)) of the tool Jacobian at ``q`` (0 at a singularity)."""
    clipped_joints: tuple[str, ...]
    """Names of the joints held by a bound (empty unless ``clipped``)."""
    collision_active: bool
    """A clearance constraint against the body was active in the tick's final step."""
    min_clearance_m: float
    """Smallest surface distance (m) between the forearm/hand capsules and the body at ``q``."""
    iterations: int
    """Gauss-Newton steps taken this tick."""
    tool_position: np.ndarray
    """Tool position (m, (3,)) at ``q`` in the torso frame."""
    tool_rotation: np.ndarray
    """Tool rotation matrix (3, 3) at ``q`` in the torso frame."""


class IkSolver:
    """Tracks tool goals tick by tick on one :class:`ArmModel` (one solver per control loop).

    The solver remembers the last step it commanded, for the acceleration penalty; when
    ``q_previous`` is not its own last output the memory is dropped (as after :meth:`reset`).
    """

    def __init__(self, model: ArmModel, config: IkConfig | None = None) -> None:
        if not isinstance(model, ArmModel):
            raise SolverError(f"model must be an ArmModel (see load_arm_model()); got {type(model).__name__}")
        self.model = model
        self.config = config if config is not None else IkConfig()
        if not isinstance(self.config, IkConfig):
            raise SolverError(f"config must be an IkConfig; got {type(self.config).__name__}")
        cfg = self.config
        posture = model.start_q if cfg.posture_q is None else finite_array("posture_q", cfg.posture_q, (7,))
        if np.any(posture < model.lower) or np.any(posture > model.upper):
            raise SolverError(f"posture_q must lie within the joint limits; got {list(posture)}")
        self.posture_q = np.array(posture, dtype=np.float64)
        self._pm = model.pin_model
        self._data = self._pm.createData()
        self._fid = model.tool_frame_id
        self._jid_rep = model.joint_ids[3]
        self._jid_rwp = model.joint_ids[5]
        self._lower = np.array(model.lower)
        self._upper = np.array(model.upper)
        self._vel = np.array(model.velocity_limit)
        self._obstacles = obstacle_array(OBSTACLES)
        p = np.zeros(K.N_PARAMS)
        p[K.P_W_POS] = 1.0
        p[K.P_W_ROT] = cfg.rotation_weight_m_per_rad
        p[K.P_W_VEL] = cfg.velocity_weight
        p[K.P_W_ACC] = cfg.acceleration_weight
        p[K.P_W_POST] = cfg.posture_weight
        p[K.P_DAMP_MIN] = cfg.damping_min
        p[K.P_DAMP_ERR] = cfg.damping_error_gain
        p[K.P_DAMP_SING] = cfg.singular_damping_max
        p[K.P_MANIP_THRESHOLD] = cfg.manipulability_threshold
        p[K.P_MARGIN] = cfg.collision_margin_m
        p[K.P_ACTIVATION] = max(cfg.collision_activation_m, cfg.collision_margin_m)
        p[K.P_MAX_TASK_STEP] = cfg.max_task_step
        p[K.P_FOREARM_R] = FOREARM_RADIUS_M
        p[K.P_HAND_R] = HAND_RADIUS_M
        p[K.P_QP_ITER] = cfg.qp_max_iterations
        p[K.P_CONV_POS] = cfg.converged_position_m
        p[K.P_CONV_ROT] = cfg.converged_rotation_rad
        self._params = p
        self._max_iter = cfg.max_iterations
        self._info = np.zeros(K.N_INFO)
        self._active = np.zeros(14 + 2 * 2 * len(OBSTACLES), dtype=np.bool_)
        self._out_x = np.zeros(7)
        self._zero7 = np.zeros(7)
        self._eval_q = None
        self._last_q = None
        self._last_velocity = np.zeros(7)
        # warm up the compiled kernels (first call compiles or loads the cache)
        q0 = np.array(model.start_q)
        p0, R0 = model.fk(q0)
        self.solve(p0, R0, q0, 0.01)
        self.reset()

    def reset(self) -> None:
        """Forget the last commanded step (e.g. when control restarts from a measured state)."""
        self._last_q = None
        self._last_velocity = np.zeros(7)

    # -- one tick -----------------------------------------------------------------------------
    def solve(self, target_position, target_rotation_matrix, q_previous, dt) -> IkResult:
        """One tick: joints (rad) that bring the tool toward the goal pose (torso frame, m).

        ``q_previous`` (rad, (7,)) is the last command; ``dt`` (s, in (0, 1]) the control period,
        so each joint moves at most ``velocity_limit * dt`` this tick. Raises SolverError (a
        ValueError) on NaN/inf, wrong shapes, a non-rotation target or q_previous beyond limits.
        """
        target_p = _vector("target_position", target_position, (3,))
        target_R = _vector("target_rotation_matrix", target_rotation_matrix, (3, 3))
        defect, det = K.rotation_defect(target_R)
        if defect > ROTATION_TOLERANCE or det <= 0.0:
            raise SolverError(
                f"target_rotation_matrix must be a rotation (orthonormal, det +1); got max|R^T R - I| = {defect:.3g}, det = {det:.6g}"
            )
        q_prev = _vector("q_previous", q_previous, (7,))
        dt = number_in("dt", dt, 0.0, 1.0, low_open=True)
        lower, upper = self._lower, self._upper
        if np.any(q_prev < lower - Q_PREVIOUS_TOLERANCE_RAD) or np.any(q_prev > upper + Q_PREVIOUS_TOLERANCE_RAD):
            bad = int(np.argmax(np.maximum(lower - q_prev, q_prev - upper)))
            raise SolverError(
                f"q_previous[{bad}] ({self.model.joint_names[bad]}) = {q_prev[bad]!r} rad is outside "
                f"[{lower[bad]}, {upper[bad]}]"
            )
        q_prev = np.minimum(np.maximum(q_prev, lower), upper)
        vdt = self._vel * dt
        lo_abs = np.maximum(lower, q_prev - vdt)
        hi_abs = np.minimum(upper, q_prev + vdt)
        lo = lo_abs - q_prev
        hi = hi_abs - q_prev
        if self._last_q is not None and (q_prev == self._last_q).all():
            x_prev_tick = self._last_velocity * dt
        else:
            x_prev_tick = self._zero7
        posture_offset = self.posture_q - q_prev
        params, info, active, out_x, obstacles = self._params, self._info, self._active, self._out_x, self._obstacles

        if self._eval_q is None or not (q_prev == self._eval_q).all():
            self._evaluate(q_prev)
        x_k = np.zeros(7)
        steps = 0
        bound_active = False
        collision_active = False
        clipped_joints: tuple[str, ...] = ()
        clearance_start = None
        for it in range(self._max_iter + 1):
            do_step = it < self._max_iter
            ret = K.ik_iteration(
                self._J_tool, self._J_world, self._p_tool, self._R_tool, self._p_rep, self._p_rwp,
                target_p, target_R, x_k, x_prev_tick, posture_offset, lo, hi, obstacles, params,
                do_step, out_x, active, info,
            )
            if clearance_start is None:
                clearance_start = info[K.I_CLEARANCE]
            if ret == 0:
                break
            x_new = np.minimum(np.maximum(q_prev + out_x, lo_abs), hi_abs) - q_prev
            bound_active = info[K.I_BOUND_ACTIVE] > 0.0
            collision_active = info[K.I_COLLISION_ACTIVE] > 0.0
            if bound_active:
                clipped_joints = self._clipped_joints(active)
            moved = np.max(np.abs(x_new - x_k))
            if moved <= 1e-12:
                break
            x_k = x_new
            steps += 1
            self._evaluate(q_prev + x_k)
        # info now holds the errors and clearance at x_k (the last pass evaluated, or made no progress)
        if info[K.I_CLEARANCE] < 0.0 and info[K.I_CLEARANCE] < clearance_start - 1e-12:
            x_k = self._back_off(x_k, q_prev, clearance_start, target_p, target_R, x_prev_tick, posture_offset, lo, hi)
        q = np.minimum(np.maximum(q_prev + x_k, lo_abs), hi_abs)
        self._last_q = q
        self._last_velocity = (q - q_prev) / dt
        pos_err = float(info[K.I_POS_ERR])
        rot_err = float(info[K.I_ROT_ERR])
        cfg = self.config
        return IkResult(
            q=q.copy(),
            reachable=bool(pos_err <= cfg.reach_position_m and rot_err <= cfg.reach_rotation_rad),
            position_error_m=pos_err,
            rotation_error_rad=rot_err,
            clipped=bool(bound_active),
            manipulability=float(info[K.I_MANIP]),
            clipped_joints=clipped_joints,
            collision_active=bool(collision_active),
            min_clearance_m=float(info[K.I_CLEARANCE]),
            iterations=steps,
            tool_position=self._p_tool.copy(),
            tool_rotation=self._R_tool.copy(),
        )

    # -- internals ----------------------------------------------------------------------------
    def _evaluate(self, q: np.ndarray) -> None:
        """FK and Jacobians at ``q`` (pinocchio), kept for the next kernel call."""
        pm, data = self._pm, self._data
        pin.computeJointJacobians(pm, data, q)
        self._J_tool = pin.getFrameJacobian(pm, data, self._fid, pin.LOCAL_WORLD_ALIGNED)
        self._J_world = data.J.copy()
        tool = data.oMf[self._fid]
        self._p_tool = tool.translation.copy()
        self._R_tool = tool.rotation.copy()
        self._p_rep = data.oMi[self._jid_rep].translation.copy()
        self._p_rwp = data.oMi[self._jid_rwp].translation.copy()
        self._eval_q = q.copy()

    def _clipped_joints(self, active: np.ndarray) -> tuple[str, ...]:
        names = self.model.joint_names
        return tuple(names[s] for s in range(7) if active[2 * s] or active[2 * s + 1])

    def _back_off(self, x_k, q_prev, clearance_start, target_p, target_R, x_prev_tick, posture_offset, lo, hi):
        """Halve the step until the arm is no deeper in the body than at q_previous (rare safety net)."""
        floor = min(0.0, clearance_start)
        for _ in range(8):
            x_k = 0.5 * x_k
            self._evaluate(q_prev + x_k)
            K.ik_iteration(
                self._J_tool, self._J_world, self._p_tool, self._R_tool, self._p_rep, self._p_rwp,
                target_p, target_R, x_k, x_prev_tick, posture_offset, lo, hi, self._obstacles, self._params,
                False, self._out_x, self._active, self._info,
            )
            if self._info[K.I_CLEARANCE] >= floor:
                return x_k
        x_k = np.zeros(7)
        self._evaluate(q_prev)
        K.ik_iteration(
            self._J_tool, self._J_world, self._p_tool, self._R_tool, self._p_rep, self._p_rwp,
            target_p, target_R, x_k, x_prev_tick, posture_offset, lo, hi, self._obstacles, self._params,
            False, self._out_x, self._active, self._info,
        )
        return x_k


def _vector(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    """Fast path of ``finite_array`` for float64 arrays of the right shape (the per-tick case)."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == shape:
        if np.isfinite(value).all():
            return value
    return finite_array(name, value, shape)
