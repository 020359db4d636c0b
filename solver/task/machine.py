"""The task-segment state machine: chains segments, each with its own controller (design decision 7)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from solver.controllers.controller import Controller
from solver.curves import IdealizedCurve
from solver.errors import SolverError
from solver.rotations import rotation_distance
from solver.task.lap_counter import LapCounter
from solver.task.segment import SegmentSpec
from solver.validation import finite_array

ControllerFactory = Callable[[IdealizedCurve], Controller]


@dataclass(frozen=True)
class TaskStep:
    """What one tick of the machine produced.

    command: the commanded 6D point (m, rad); segment_index: the active segment (== count when done);
    completed: the segment completed on this tick (name in ``completed_name``); done: all segments
    completed; laps: laps so far on a closed segment (0 otherwise).
    """

    command: np.ndarray
    segment_index: int
    completed: bool
    completed_name: str | None
    done: bool
    laps: float


class TaskMachine:
    """Runs ``segments`` in order. Each segment's curve starts from the current commanded pose.

    controller_factory(curve) builds the controller (SDC, virtual fixtures, direct) for a segment.
    A segment completes when the command reaches its goal within tolerance with the right gripper
    state (open curves), or after its laps (closed curves), or when ``mark_complete()`` is called.
    With ``repeat`` (a per-task practice phase) the first segment starts again, from the current pose,
    after the last one: the machine is never done and the arm keeps following (``passes`` counts the
    rounds completed).
    """

    def __init__(self, segments: Sequence[SegmentSpec], controller_factory: ControllerFactory, start_pose6, *,
                 repeat: bool = False) -> None:
        if not segments:
            raise SolverError("a task needs at least one segment")
        self.segments = list(segments)
        self.factory = controller_factory
        self.pose = finite_array("start pose", start_pose6, (6,)).copy()
        self.index = 0
        self.repeat = repeat
        self.passes = 0
        self._marked = False
        self._begin(0)

    def _begin(self, index: int) -> None:
        if self.repeat and index >= len(self.segments):
            self.passes += 1
            index = 0
        self.index = index
        if index >= len(self.segments):
            self.controller = None
            self.curve = None
            self.laps = None
            return
        spec = self.segments[index]
        self.curve = spec.curve.restarted_at(self.pose)
        self._goal = self.curve.goal  # computed once per segment: the goal check runs every tick
        self.controller = self.factory(self.curve)
        self.laps = LapCounter(self.curve, self.pose) if self.curve.closed else None

    @property
    def done(self) -> bool:
        return self.index >= len(self.segments)

    @property
    def segment(self) -> SegmentSpec | None:
        return None if self.done else self.segments[self.index]

    def mark_complete(self) -> None:
        """The experimenter marks the active segment complete (applied on the next update)."""
        self._marked = True

    def goal_reached(self, command6, gripper_closed: bool) -> bool:
        """Whether ``command6`` completes the active open segment."""
        spec = self.segments[self.index]
        goal = self._goal
        pos_ok = float(np.linalg.norm(command6[:3] - goal[:3])) <= spec.goal_tolerance_m
        rot_ok = rotation_distance(command6[3:], goal[3:]) <= spec.goal_tolerance_rad
        return pos_ok and rot_ok and spec.gripper_ok(gripper_closed)

    def update(self, u, gripper_closed: bool = False) -> TaskStep:
        """One tick: the hand's 6D point ``u`` (m, rad) -> the commanded point and segment progress."""
        if self.done:
            return TaskStep(self.pose.copy(), self.index, False, None, True, 0.0)
        spec = self.segments[self.index]
        command = self.controller.update(u)
        self.pose = command
        laps = 0.0
        if self.laps is not None:
            laps = self.laps.update(command)
            reached = laps >= spec.laps and spec.gripper_ok(gripper_closed)
        else:
            reached = self.goal_reached(command, gripper_closed)
        if reached or self._marked:
            self._marked = False
            self._begin(self.index + 1)
            return TaskStep(command.copy(), self.index, True, spec.name, self.done, laps)
        return TaskStep(command.copy(), self.index, False, None, False, laps)
