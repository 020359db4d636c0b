"""Where a task's movable objects are, from the tool's pose and the gripper: kinematic, no physics.

    objects = TaskObjects(study.task("toy_on_peg"))
    poses = objects.update(tool_position, tool_rotation, gripper)   # {name: (position (3,) m, R (3, 3))}

Rules (stated in the README): an object marked ``graspable`` in the study is picked up when the
gripper closes (closure >= :data:`CLOSED`) with the tool within :data:`GRASP_RADIUS_M` of its centre;
while held it keeps its pose relative to the tool (so a cup tilts with the tool); when the gripper
opens it is left there: over a peg or a stand (within :data:`SEAT_RADIUS_M` horizontally, above it)
it is seated upright on it (it slides down), as deep as it started on its own seat; anywhere else it drops
straight down onto the table, keeping its orientation's yaw. :meth:`reset` puts everything back.
"""

from __future__ import annotations

import numpy as np

CLOSED = 0.5
"""Gripper closure (0 open .. 1 closed) at and above which it holds an object."""
GRASP_RADIUS_M = 0.04
"""The tool must be this close (m) to a graspable object's centre to pick it up."""
SEAT_RADIUS_M = 0.025
"""A released object seats on a peg or stand whose axis is this close (m) horizontally."""
SEATS = ("peg", "stand")
"""Objects whose name starts with one of these hold a released object (pegs, a cup's stand)."""


def _yaw_only(R: np.ndarray) -> np.ndarray:
    yaw = np.arctan2(R[1, 0], R[0, 0])
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class TaskObjects:
    """The poses of one task's objects (see the module docstring)."""

    def __init__(self, task) -> None:
        self.task = task
        self.start = {o.name: np.asarray(o.center_m, dtype=np.float64) for o in task.objects}
        self.graspable = [o for o in task.objects if getattr(o, "graspable", False)]
        self.seats = [o for o in task.objects if o.name.lower().startswith(SEATS)]
        tables = [o for o in task.objects if o.name.lower() == "table"]
        self.table_top = (tables[0].center_m[2] + tables[0].size_m[2] / 2) if tables else None
        self.poses: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self.held: str | None = None
        self._grip: tuple[np.ndarray, np.ndarray] | None = None  # object pose in the tool frame
        self._was_closed = False
        self.reset()

    def reset(self) -> None:
        """Every object back where the study puts it, nothing held."""
        self.poses = {name: (c.copy(), np.eye(3)) for name, c in self.start.items()}
        self.held = None
        self._grip = None
        self._was_closed = False

    def _rest_offset(self, obj) -> float:
        """Height (m) of a graspable object's centre above its own seat's top at the start (0: none)."""
        for seat in self.seats:
            if np.linalg.norm(np.subtract(seat.center_m[:2], obj.center_m[:2])) <= SEAT_RADIUS_M:
                return float(obj.center_m[2] - (seat.center_m[2] + seat.size_m[2] / 2))
        return float(obj.size_m[2] / 2)

    def update(self, tool_position, tool_rotation, gripper: float) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Advance with the tool at ``tool_position`` (m), ``tool_rotation`` (3x3) and ``gripper`` closure."""
        p = np.asarray(tool_position, dtype=np.float64)
        R = np.asarray(tool_rotation, dtype=np.float64)
        if p.shape != (3,) or R.shape != (3, 3) or not (np.all(np.isfinite(p)) and np.all(np.isfinite(R))):
            return self.poses
        closed = bool(np.isfinite(gripper) and gripper >= CLOSED)
        if self.held is not None and self._grip is not None:  # it moves with the tool, then may be let go
            offset, rel = self._grip
            self.poses[self.held] = (p + R @ offset, R @ rel)
        if closed and not self._was_closed and self.held is None:
            self._pick(p, R)
        elif not closed and self.held is not None:
            self._release()
        self._was_closed = closed
        return self.poses

    def _pick(self, p: np.ndarray, R: np.ndarray) -> None:
        best, best_d = None, GRASP_RADIUS_M
        for obj in self.graspable:
            d = float(np.linalg.norm(self.poses[obj.name][0] - p))
            if d <= best_d:
                best, best_d = obj, d
        if best is None:
            return
        position, rotation = self.poses[best.name]
        self.held = best.name
        self._grip = (R.T @ (position - p), R.T @ rotation)

    def _release(self) -> None:
        name = self.held
        obj = next(o for o in self.graspable if o.name == name)
        position, rotation = self.poses[name]
        self.held = None
        self._grip = None
        for seat in self.seats:
            top = seat.center_m[2] + seat.size_m[2] / 2
            if (np.linalg.norm(position[:2] - np.asarray(seat.center_m[:2])) <= SEAT_RADIUS_M
                    and position[2] >= seat.center_m[2] - seat.size_m[2] / 2):  # anywhere along it: it slides down
                seated = np.array([seat.center_m[0], seat.center_m[1], top + self._rest_offset(obj)])
                self.poses[name] = (seated, np.eye(3))
                return
        if self.table_top is not None:
            self.poses[name] = (np.array([position[0], position[1], self.table_top + obj.size_m[2] / 2]),
                                _yaw_only(rotation))

    def tilt_rad(self, name: str) -> float:
        """Angle (rad) between an object's up axis and the vertical (a cup pours past ~1 rad)."""
        R = self.poses[name][1]
        return float(np.arccos(np.clip(R[2, 2], -1.0, 1.0)))
