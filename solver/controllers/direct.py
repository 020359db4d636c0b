"""Direct mimicry (the Underhelping baseline, and the pre/post tests): the command is the hand."""

from __future__ import annotations

import numpy as np

from solver.controllers.controller import Controller
from solver.validation import finite_array


class DirectMimicry(Controller):
    """Commands the hand point unchanged (Rakita et al.'s mimicry control)."""

    name = "direct"

    def update(self, u) -> np.ndarray:
        return finite_array("hand point u", u, (6,)).copy()
