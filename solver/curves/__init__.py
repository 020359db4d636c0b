"""Idealized 6D curves: the known-good paths of a task segment (paper section 3.1)."""

from solver.curves.circle import Circle
from solver.curves.curve import IdealizedCurve
from solver.curves.polyline import Polyline

__all__ = ["IdealizedCurve", "Polyline", "Circle"]
