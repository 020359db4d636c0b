"""One task segment: its idealized curve, goal tolerance and the gripper state it needs."""

from __future__ import annotations

from dataclasses import dataclass

from solver.curves import IdealizedCurve
from solver.errors import SolverError
from solver.validation import number_in

GRIPPER_STATES = ("open", "closed", "any")


@dataclass(frozen=True)
class SegmentSpec:
    """A segment of a task.

    name: what the experimenter sees ("grasp block").
    curve: the idealized curve; an open curve is restarted from the current pose when the segment begins.
    goal_tolerance_m: the commanded position must come this close (m) to the goal.
    goal_tolerance_rad: the commanded orientation must come this close (rad) to the goal's.
    gripper: the gripper state the segment needs at its goal: "open", "closed" or "any".
    laps: for a closed curve, the laps around it that complete the segment (stirring: 5); 0 for open.
    """

    name: str
    curve: IdealizedCurve
    goal_tolerance_m: float = 0.015
    goal_tolerance_rad: float = 0.1
    gripper: str = "any"
    laps: int = 0

    def __post_init__(self) -> None:
        if not self.name:
            raise SolverError("segment name must not be empty")
        if not isinstance(self.curve, IdealizedCurve):
            raise SolverError(f"segment {self.name!r}: curve must be a Polyline or Circle")
        number_in(f"segment {self.name!r} goal_tolerance_m", self.goal_tolerance_m, 0.0, 1.0, low_open=True)
        number_in(f"segment {self.name!r} goal_tolerance_rad", self.goal_tolerance_rad, 0.0, 3.1416, low_open=True)
        if self.gripper not in GRIPPER_STATES:
            raise SolverError(
                f"segment {self.name!r}: unknown gripper state {self.gripper!r}; known: {', '.join(GRIPPER_STATES)}"
            )
        if self.curve.closed and (not isinstance(self.laps, int) or self.laps < 1):
            raise SolverError(f"segment {self.name!r}: a closed curve needs laps >= 1; got {self.laps!r}")
        if not self.curve.closed and self.laps != 0:
            raise SolverError(f"segment {self.name!r}: laps apply to closed curves only; got {self.laps!r}")

    def gripper_ok(self, gripper_closed: bool) -> bool:
        """Whether the gripper state satisfies this segment."""
        return self.gripper == "any" or (self.gripper == "closed") == bool(gripper_closed)
