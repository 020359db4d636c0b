"""Task segments and the finite state machine that chains them (paper section 3.1, design decision 7)."""

from solver.task.edge_band import EdgeBand
from solver.task.free_space import FREE_SPACE_SEGMENT, FreeSpaceMachine
from solver.task.lap_counter import LapCounter
from solver.task.machine import TaskMachine, TaskStep
from solver.task.segment import GRIPPER_STATES, SegmentSpec

__all__ = ["EdgeBand", "FREE_SPACE_SEGMENT", "FreeSpaceMachine", "GRIPPER_STATES", "LapCounter", "SegmentSpec", "TaskMachine", "TaskStep"]
