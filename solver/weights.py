"""The goal-point weights of paper sections 4.1 and 4.4 (design decision 1)."""

from __future__ import annotations

import numpy as np

from solver.errors import SolverError
from solver.validation import finite_array, number_in


def goal_weights(w1: float, ratios=(1.0, 1.0, 1.0)) -> np.ndarray:
    """(w1, w2, w3, w4), summing to 1: w1 is the scaffolding dial, w2..w4 keep ``ratios`` and share 1 - w1.

    w1 in [0, 1]: 0 = the curve ignores the hand (strongest assistance), 1 = pure user motion.
    ``ratios`` (3 non-negative numbers, not all zero) fix w2 : w3 : w4 (default equal).
    """
    w1 = number_in("w1", w1, 0.0, 1.0)
    r = finite_array("weight ratios", ratios, (3,))
    if np.any(r < 0) or r.sum() <= 0:
        raise SolverError(f"weight ratios must be non-negative and not all zero; got {r.tolist()}")
    rest = (1.0 - w1) * r / r.sum()
    return np.array([w1, rest[0], rest[1], rest[2]])
