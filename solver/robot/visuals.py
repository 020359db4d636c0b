"""An arm's look for viewers: the URDF's primitive visuals and the joint frames that carry them.

    visuals = ArmVisuals.of_model(load_arm_model())
    for shape in visuals.shapes: ...                        # box / cylinder / sphere in its joint frame
    frames = visuals.frames(q, gripper)                     # {joint name: (position (3,) m, wxyz)}

Both the console's 3D scene and the Foxglove log draw the arm from this one place, so they agree;
another arm (another URDF) is another ``ArmVisuals``. Frames are in the URDF's root (the torso, x
forward, y left, z up, m); the frame of a shape on the root link is :data:`ROOT_FRAME`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

FINGER_CLOSED_RAD = -0.9
"""Finger joint angle (rad) drawn for a fully closed gripper (closure 1); 0 is open."""
ROOT_FRAME = "base"
"""Name of the URDF's root frame (the torso: the task frame)."""


def wxyz_of(rotation: np.ndarray) -> np.ndarray:
    """The unit quaternion [w, x, y, z] of a rotation matrix."""
    x, y, z, w = pin.Quaternion(np.asarray(rotation, dtype=np.float64)).coeffs()
    return np.array([w, x, y, z])


@dataclass(frozen=True)
class Shape:
    """One primitive visual: ``kind`` box (``size`` = full extents, m), cylinder (``size`` = (radius,
    height), along its z), sphere (``size`` = (radius,)); placed at ``position``/``wxyz`` in ``frame``;
    ``color`` RGB 0..255."""

    frame: str
    kind: str
    size: tuple[float, ...]
    position: np.ndarray
    wxyz: np.ndarray
    color: tuple[int, int, int]


class ArmVisuals:
    """The shapes of a URDF and its joint frames at a configuration (see the module docstring).

    ``arm_joints``: the names of the 7 (or n) joints of ``q``; ``finger_joints``: joints closed together
    by the gripper closure (0 open .. 1 closed, angle :data:`FINGER_CLOSED_RAD` at 1).
    """

    def __init__(self, urdf_path: str | Path, arm_joints, finger_joints=()) -> None:
        self.urdf_path = Path(urdf_path)
        self.model = pin.buildModelFromUrdf(str(self.urdf_path))
        self.data = self.model.createData()
        self.arm_joints = tuple(arm_joints)
        self._arm_idx_q = [self.model.joints[self.model.getJointId(n)].idx_q for n in self.arm_joints]
        self._finger_idx_q = [self.model.joints[self.model.getJointId(n)].idx_q for n in finger_joints]
        self.joint_names: tuple[str, ...] = tuple(self.model.names[1:])
        """Every joint frame (movable and finger joints), in the URDF's order."""
        self.q_full = pin.neutral(self.model)
        primitive_urdf, self.mesh_count = _without_mesh_visuals(self.urdf_path.read_text())
        """Mesh visuals of the URDF (skipped here, never loaded: a viewer that draws meshes reads the URDF itself)."""
        geometry = pin.buildGeomFromUrdfString(self.model, primitive_urdf, pin.GeometryType.VISUAL)
        self.shapes: tuple[Shape, ...] = tuple(s for s in (self._shape(g) for g in geometry.geometryObjects) if s)
        """The URDF's boxes, cylinders and spheres (the project's DRC-Hubo+ URDF has only these)."""

    @classmethod
    def of_model(cls, model) -> "ArmVisuals":
        """From a :class:`solver.robot.ArmModel` (its URDF, arm and finger joints)."""
        return cls(model.urdf_path, model.joint_names, model.finger_joint_names)

    def _shape(self, geom) -> Shape | None:
        frame = ROOT_FRAME if geom.parentJoint == 0 else self.model.names[geom.parentJoint]
        color = tuple(int(round(255 * c)) for c in np.asarray(geom.meshColor)[:3])
        position = np.array(geom.placement.translation)
        wxyz = wxyz_of(geom.placement.rotation)
        shape = geom.geometry
        kind = type(shape).__name__
        if kind == "Box":
            size = tuple(float(v) for v in 2.0 * np.asarray(shape.halfSide))
            return Shape(frame, "box", size, position, wxyz, color)
        if kind == "Cylinder":
            return Shape(frame, "cylinder", (float(shape.radius), 2.0 * float(shape.halfLength)), position, wxyz, color)
        if kind == "Sphere":
            return Shape(frame, "sphere", (float(shape.radius),), position, wxyz, color)
        return None

    @property
    def colors(self) -> set[tuple[int, int, int]]:
        """Every colour the arm is drawn in (RGB 0..255)."""
        return {s.color for s in self.shapes}

    def frames(self, q, gripper: float = 0.0) -> dict[str, tuple[np.ndarray, np.ndarray]] | None:
        """Each joint frame's (position (3,) m, wxyz) in the root frame at arm joints ``q`` (rad) and
        gripper closure ``gripper`` (0..1); None for a ``q`` of the wrong shape or not finite."""
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (len(self.arm_joints),) or not np.all(np.isfinite(q)):
            return None
        g = float(np.clip(gripper, 0.0, 1.0)) if np.isfinite(gripper) else 0.0
        self.q_full[self._arm_idx_q] = q
        self.q_full[self._finger_idx_q] = FINGER_CLOSED_RAD * g
        pin.forwardKinematics(self.model, self.data, self.q_full)
        return {name: (self.data.oMi[i + 1].translation.copy(), wxyz_of(self.data.oMi[i + 1].rotation))
                for i, name in enumerate(self.joint_names)}


def _without_mesh_visuals(urdf_text: str) -> tuple[str, int]:
    """The URDF with its mesh <visual> elements removed (so no mesh file is loaded), and how many there were."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(urdf_text)
    removed = 0
    for link in root.iter("link"):
        for visual in list(link.findall("visual")):
            if visual.find("geometry/mesh") is not None:
                link.remove(visual)
                removed += 1
    return ET.tostring(root, encoding="unicode"), removed
