"""The controller interface shared by the SDC and its baselines."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class Controller(ABC):
    """Maps the hand's 6D point ``u`` (m, rad, task frame) to the 6D point the robot is commanded to.

    One controller serves one task segment; the task machine builds a new one (from the current pose)
    when the segment changes.
    """

    name: str = "controller"

    @abstractmethod
    def update(self, u) -> np.ndarray:
        """The commanded 6D point (shape (6,), m and rad) for the hand point ``u``."""

    def display(self) -> dict:
        """Arrays for the live view (unscaled 6D): subclasses add particles and curves."""
        return {}
