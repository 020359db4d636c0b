"""An arm in the 3D scene: its URDF's primitive visuals (:class:`solver.robot.visuals.ArmVisuals`),
placed by forward kinematics.

    view = RobotView(scene)                                   # the project's DRC-Hubo+ arm
    view = RobotView(scene, ArmVisuals(urdf, joints, fingers))  # another arm: the same interface
    view.update(q, gripper)

One scene frame per URDF joint (``/robot/<joint>``) carries that link's boxes, cylinders and spheres at
their fixed URDF placements; :meth:`RobotView.update` moves only the frames (a few small messages per
update), so the arm redraws at the scene rate. The base is the torso frame (x forward, y left, z up, m),
which is also the task frame of the study's objects and the solver's 6D points.
"""

from __future__ import annotations

import numpy as np
import viser

from solver.robot import load_arm_model
from solver.robot.visuals import ROOT_FRAME, ArmVisuals

STILL_RAD = 1e-5
"""Joint motion (rad) below which the arm is not redrawn (a still arm costs no messages)."""


class RobotView:
    """Draws an arm; ``update(q, gripper)`` with q (n,) rad and gripper closure in [0, 1]."""

    def __init__(self, scene, visuals: ArmVisuals | None = None, root: str = "/robot") -> None:
        model = load_arm_model()
        self.visuals = visuals or ArmVisuals.of_model(model)
        self.root = root
        scene.add_frame(root, show_axes=False)
        self.frames: dict[str, viser.FrameHandle] = {
            name: scene.add_frame(f"{root}/{name}", show_axes=False) for name in self.visuals.joint_names}
        for i, shape in enumerate(self.visuals.shapes):
            parent = root if shape.frame == ROOT_FRAME else f"{root}/{shape.frame}"
            self._add_shape(scene, f"{parent}/v{i}", shape)
        self.last_q: np.ndarray | None = None
        self.last_gripper = 0.0
        self.update(model.start_q if visuals is None else np.zeros(len(self.visuals.arm_joints)), 0.0)

    @staticmethod
    def _add_shape(scene, name: str, shape) -> None:
        common = dict(color=shape.color, position=shape.position, wxyz=shape.wxyz)
        if shape.kind == "box":
            scene.add_box(name, dimensions=shape.size, **common)
        elif shape.kind == "cylinder":
            scene.add_cylinder(name, radius=shape.size[0], height=shape.size[1], **common)
        elif shape.kind == "sphere":
            scene.add_icosphere(name, radius=shape.size[0], **common)

    def update(self, q, gripper: float = 0.0) -> bool:
        """Place the links for arm joints ``q`` (rad) and gripper closure ``gripper`` (0 open .. 1 closed).

        Returns False (and sends nothing) for an invalid ``q`` or an arm that has not moved by :data:`STILL_RAD`.
        """
        q = np.asarray(q, dtype=np.float64)
        g = float(np.clip(gripper, 0.0, 1.0)) if np.isfinite(gripper) else 0.0
        if (self.last_q is not None and q.shape == self.last_q.shape and np.max(np.abs(q - self.last_q)) < STILL_RAD
                and abs(g - self.last_gripper) < 1e-3):
            return False
        frames = self.visuals.frames(q, g)
        if frames is None:
            return False
        for name, (position, wxyz) in frames.items():
            handle = self.frames[name]
            handle.position = position
            handle.wxyz = wxyz
        self.last_q = q.copy()
        self.last_gripper = g
        return True
