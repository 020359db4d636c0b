"""The DRC-Hubo+ arm in the 3D scene: the URDF's primitive visuals, placed by pinocchio forward kinematics.

One scene frame per URDF joint (``/robot/<joint>``) carries that link's boxes, cylinders and spheres at
their fixed URDF placements; :meth:`RobotView.update` moves only the frames (8 small messages per
update), so the arm redraws at the scene rate. The base is the torso frame (x forward, y left, z up, m),
which is also the task frame of the study's objects and the solver's 6D points. No yourdfpy needed.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import viser

from solver.robot import load_arm_model

FINGER_CLOSED_RAD = -0.9
"""Finger joint angle (rad) drawn for a fully closed gripper (closure 1); 0 is open."""
STILL_RAD = 1e-5
"""Joint motion (rad) below which the arm is not redrawn (a still arm costs no messages)."""


def _wxyz(rotation: np.ndarray) -> np.ndarray:
    x, y, z, w = pin.Quaternion(np.asarray(rotation)).coeffs()
    return np.array([w, x, y, z])


class RobotView:
    """Draws the arm; ``update(q, gripper)`` with q (7,) rad and gripper closure in [0, 1]."""

    def __init__(self, scene, root: str = "/robot") -> None:
        arm = load_arm_model()
        self.model = pin.buildModelFromUrdf(str(arm.urdf_path))
        self.data = self.model.createData()
        visuals = pin.buildGeomFromUrdf(self.model, str(arm.urdf_path), pin.GeometryType.VISUAL)
        self._arm_idx_q = [self.model.joints[self.model.getJointId(n)].idx_q for n in arm.joint_names]
        self._finger_idx_q = [self.model.joints[self.model.getJointId(n)].idx_q for n in arm.finger_joint_names]
        self.q_full = pin.neutral(self.model)
        self.frames: dict[int, viser.FrameHandle] = {}
        self.root = root
        scene.add_frame(root, show_axes=False)
        for joint_id in range(1, self.model.njoints):
            self.frames[joint_id] = scene.add_frame(f"{root}/{self.model.names[joint_id]}", show_axes=False)
        for i, geom in enumerate(visuals.geometryObjects):
            parent = root if geom.parentJoint == 0 else f"{root}/{self.model.names[geom.parentJoint]}"
            self._add_shape(scene, f"{parent}/v{i}", geom)
        self.last_q: np.ndarray | None = None
        self.last_gripper = 0.0
        self.update(arm.start_q, 0.0)

    @staticmethod
    def _add_shape(scene, name: str, geom) -> None:
        color = tuple(int(round(255 * c)) for c in np.asarray(geom.meshColor)[:3])
        position = geom.placement.translation
        wxyz = _wxyz(geom.placement.rotation)
        shape = geom.geometry
        kind = type(shape).__name__
        if kind == "Box":
            scene.add_box(name, color=color, dimensions=tuple(2.0 * np.asarray(shape.halfSide)), position=position, wxyz=wxyz)
        elif kind == "Cylinder":
            scene.add_cylinder(name, radius=float(shape.radius), height=2.0 * float(shape.halfLength), color=color,
                               position=position, wxyz=wxyz)
        elif kind == "Sphere":
            scene.add_icosphere(name, radius=float(shape.radius), color=color, position=position, wxyz=wxyz)
        # other shapes (meshes) are not in the project's URDF; they are skipped

    def update(self, q, gripper: float = 0.0) -> bool:
        """Place the links for arm joints ``q`` (rad, (7,)) and gripper closure ``gripper`` (0 open .. 1 closed).

        Returns False (and sends nothing) for an invalid ``q`` or an arm that has not moved by :data:`STILL_RAD`.
        """
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (7,) or not np.all(np.isfinite(q)):
            return False
        g = float(np.clip(gripper, 0.0, 1.0)) if np.isfinite(gripper) else 0.0
        if self.last_q is not None and np.max(np.abs(q - self.last_q)) < STILL_RAD and abs(g - self.last_gripper) < 1e-3:
            return False
        self.q_full[self._arm_idx_q] = q
        self.q_full[self._finger_idx_q] = FINGER_CLOSED_RAD * g
        pin.forwardKinematics(self.model, self.data, self.q_full)
        for joint_id, frame in self.frames.items():
            placement = self.data.oMi[joint_id]
            frame.position = placement.translation.copy()
            frame.wxyz = _wxyz(placement.rotation)
        self.last_q = q.copy()
        self.last_gripper = g
        return True
