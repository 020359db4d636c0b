"""The thin shell that runs the solver on the bus (``sdc solver``). The solver core never imports it."""

from solver.node.node import SolverNode
from solver.node.trial_run import TrialRun

__all__ = ["SolverNode", "TrialRun"]
