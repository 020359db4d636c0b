"""Free-space practice (paper section 5.3): direct mimicry with no task segments, never done."""

from __future__ import annotations

import numpy as np

from solver.controllers.direct import DirectMimicry
from solver.task.machine import TaskStep
from solver.validation import finite_array

FREE_SPACE_SEGMENT = -1
"""The segment index a free-space practice reports (no segment is active; ``SolverState.segment``)."""


class FreeSpaceMachine:
    """A stand-in for :class:`solver.task.machine.TaskMachine` with no segments: the command is the hand.

    The participant moves an empty bottle about for up to four minutes; nothing ends the phase but the
    experimenter or its time limit, so ``done`` is never true and the arm follows the whole time.
    """

    segments: list = []
    curve = None
    laps = None
    index = 0
    """Segments completed (none: there are none)."""
    passes = 0
    done = False
    segment = None

    def __init__(self, start_pose6) -> None:
        self.pose = finite_array("start pose", start_pose6, (6,)).copy()
        self.controller = DirectMimicry()

    def mark_complete(self) -> None:
        """Nothing to complete in free space (kept for the TaskMachine interface)."""

    def update(self, u, gripper_closed: bool = False) -> TaskStep:
        """One tick: the hand's 6D point ``u`` (m, rad) is the command."""
        self.pose = self.controller.update(u)
        return TaskStep(self.pose.copy(), FREE_SPACE_SEGMENT, False, None, False, 0.0)
