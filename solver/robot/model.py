"""The DRC-Hubo+ right arm as a pinocchio model: limits, forward kinematics and the tool Jacobian.

The URDF (``drc_hubo_right_arm.urdf`` beside this file) has the seven arm joints and nine finger
joints; the arm model here is the URDF reduced to the seven arm joints (fingers locked straight),
so ``q`` is always the 7-vector ``[RSP, RSR, RSY, REP, RWY, RWP, RWR]`` in radians. The base is the
torso, which is also the task frame: x forward, y to the robot's left, z up (m).
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pinocchio as pin

from solver.errors import SolverError
from solver.validation import finite_array

URDF_PATH = Path(__file__).with_name("drc_hubo_right_arm.urdf")
"""The project's URDF of the arm, torso, head and gripper."""

ARM_JOINTS = ("RSP", "RSR", "RSY", "REP", "RWY", "RWP", "RWR")
"""The arm joints in chain order (shoulder pitch, roll, yaw, elbow pitch, wrist yaw, pitch, roll)."""

TOOL_FRAME = "tool"
"""Frame fixed 0.11 m below the RWR origin along RWR's -z axis, between the fingers."""

START_Q = (0.0, 0.0, 0.0, -1.57, 0.0, 0.0, 0.0)
"""Start configuration (rad): upper arm down, elbow bent ~90 deg, the hand pointing forward.

The tool is then near (0.482, -0.230, -0.124) m in the torso frame, with its -z axis forward.
"""


class ArmModel:
    """Kinematics of the 7-DOF right arm (build it through :func:`load_arm_model`).

    The FK/Jacobian methods share one pinocchio ``Data``: they are not thread-safe; an
    :class:`~solver.robot.ik.IkSolver` keeps its own.
    """

    def __init__(self, urdf_path: Path = URDF_PATH) -> None:
        full = pin.buildModelFromUrdf(str(urdf_path))
        missing = [n for n in ARM_JOINTS if not full.existJointName(n)]
        if missing:
            raise SolverError(f"URDF {urdf_path} lacks arm joints {missing}; expected {list(ARM_JOINTS)}")
        locked = [full.getJointId(n) for n in full.names[1:] if n not in ARM_JOINTS]
        self.finger_joint_names: tuple[str, ...] = tuple(n for n in full.names[1:] if n not in ARM_JOINTS)
        """Finger joints of the URDF (locked at 0 in this model; a viewer may still animate them)."""
        self.pin_model = pin.buildReducedModel(full, locked, pin.neutral(full))
        """The reduced pinocchio model (nq = nv = 7)."""
        if tuple(self.pin_model.names[1:]) != ARM_JOINTS:
            raise SolverError(f"arm joints out of chain order: {list(self.pin_model.names[1:])}")
        if not self.pin_model.existFrame(TOOL_FRAME):
            raise SolverError(f"URDF {urdf_path} has no frame {TOOL_FRAME!r}")
        self.urdf_path: Path = Path(urdf_path)
        self.tool_frame: str = TOOL_FRAME
        self.tool_frame_id: int = self.pin_model.getFrameId(TOOL_FRAME)
        self.joint_names: tuple[str, ...] = ARM_JOINTS
        self.lower = _frozen(self.pin_model.lowerPositionLimit)
        """Lower joint position limits (rad), shape (7,)."""
        self.upper = _frozen(self.pin_model.upperPositionLimit)
        """Upper joint position limits (rad), shape (7,)."""
        self.velocity_limit = _frozen(self.pin_model.velocityLimit)
        """Joint speed limits (rad/s), shape (7,): the URDF's safe study rate, not the hardware maximum."""
        self.neutral_q = _frozen(np.zeros(7))
        """All joints at 0 (rad): the arm hangs straight down, a singular configuration."""
        self.start_q = _frozen(np.array(START_Q))
        """Named start configuration (rad), see :data:`START_Q`."""
        self.joint_ids = tuple(self.pin_model.getJointId(n) for n in ARM_JOINTS)
        """Pinocchio joint ids of the arm joints (1..7)."""
        self._data = self.pin_model.createData()

    @property
    def nq(self) -> int:
        """Number of arm joints (7)."""
        return len(self.joint_names)

    def check_q(self, q, name: str = "q") -> np.ndarray:
        """``q`` as a finite float64 (7,) array, or a SolverError naming the problem."""
        return finite_array(name, q, (7,))

    def fk(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Tool pose in the torso frame at ``q`` (rad): (position (3,) m, rotation matrix (3, 3))."""
        qq = self.check_q(q)
        pin.framesForwardKinematics(self.pin_model, self._data, qq)
        placement = self._data.oMf[self.tool_frame_id]
        return placement.translation.copy(), placement.rotation.copy()

    def jacobian(self, q) -> np.ndarray:
        """Tool Jacobian (6, 7) at ``q``: rows [linear (m/rad); angular (rad/rad)], world-aligned at the tool."""
        qq = self.check_q(q)
        pin.computeJointJacobians(self.pin_model, self._data, qq)
        return pin.getFrameJacobian(self.pin_model, self._data, self.tool_frame_id, pin.LOCAL_WORLD_ALIGNED).copy()

    def joint_positions(self, q) -> dict[str, np.ndarray]:
        """World positions (m) of every arm joint origin and of the tool at ``q`` (for drawing and checks)."""
        qq = self.check_q(q)
        pin.framesForwardKinematics(self.pin_model, self._data, qq)
        out = {n: self._data.oMi[j].translation.copy() for n, j in zip(self.joint_names, self.joint_ids)}
        out[self.tool_frame] = self._data.oMf[self.tool_frame_id].translation.copy()
        return out

    def manipulability(self, q) -> float:
        """Yoshikawa's measure sqrt(det(J J^T)) of the tool Jacobian at ``q`` (0 at a singularity)."""
        jac = self.jacobian(q)
        return float(np.sqrt(max(np.linalg.det(jac @ jac.T), 0.0)))

    def limit_margin(self, q) -> float:
        """Smallest distance (rad) of any joint of ``q`` to one of its position limits (negative outside)."""
        qq = self.check_q(q)
        return float(np.min(np.minimum(qq - self.lower, self.upper - qq)))

    def within_limits(self, q, tol: float = 0.0) -> bool:
        """True when every joint of ``q`` lies in [lower - tol, upper + tol]."""
        qq = self.check_q(q)
        return bool(np.all(qq >= self.lower - tol) and np.all(qq <= self.upper + tol))

    def describe(self) -> dict:
        """JSON-able summary: URDF path, joints with limits, tool frame, start configuration."""
        return {
            "urdf": str(self.urdf_path),
            "tool_frame": self.tool_frame,
            "base_frame": "Body_Torso",
            "joints": [
                {"name": n, "lower_rad": float(lo), "upper_rad": float(up), "velocity_rad_s": float(v)}
                for n, lo, up, v in zip(self.joint_names, self.lower, self.upper, self.velocity_limit)
            ],
            "finger_joints": list(self.finger_joint_names),
            "start_q_rad": [float(x) for x in self.start_q],
            "start_tool_position_m": [float(x) for x in self.fk(self.start_q)[0]],
        }


@functools.cache
def load_arm_model() -> ArmModel:
    """The arm model of the project's URDF, built once per process."""
    return ArmModel(URDF_PATH)


def _frozen(values) -> np.ndarray:
    arr = np.array(values, dtype=np.float64)
    arr.setflags(write=False)
    return arr
