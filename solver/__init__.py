"""The Shared Dynamic Curves algorithm (paper sections 3-4) and its baselines: a pure core.

No sockets, files or clocks here: every piece is ``update(input) -> output``.
"""

from solver.controllers.controller import Controller
from solver.controllers.direct import DirectMimicry
from solver.controllers.factory import CONTROLLER_KINDS, make_controller
from solver.controllers.virtual_fixture import ScaffoldedVirtualFixture
from solver.curves import Circle, IdealizedCurve, Polyline
from solver.errors import SolverError
from solver.sdc import SharedDynamicCurve
from solver.space import Metric6D
from solver.task import EdgeBand, LapCounter, SegmentSpec, TaskMachine, TaskStep
from solver.weights import goal_weights

__all__ = [
    "CONTROLLER_KINDS",
    "EdgeBand",
    "LapCounter",
    "SegmentSpec",
    "TaskMachine",
    "TaskStep",
    "make_controller",
    "Circle",
    "Controller",
    "DirectMimicry",
    "IdealizedCurve",
    "Metric6D",
    "Polyline",
    "ScaffoldedVirtualFixture",
    "SharedDynamicCurve",
    "SolverError",
    "goal_weights",
]
