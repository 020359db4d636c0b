"""Length units and up-axis conventions of the trackers' exports, converted to the project's (m, Z up)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

LENGTH_UNITS = {"m": 1.0, "meters": 1.0, "metres": 1.0, "cm": 0.01, "centimeters": 0.01, "centimetres": 0.01,
                "mm": 0.001, "millimeters": 0.001, "millimetres": 0.001}
"""Unit name (as the exports spell it, lower case) -> metres per unit."""

Y_UP_TO_Z_UP = Rotation.from_euler("x", 90.0, degrees=True)
"""+90 deg about X: a Y-up right-handed frame (Motive's) to Z up; (x, y, z) -> (x, -z, y)."""


def metres_per(unit: str) -> float | None:
    """Metres per ``unit`` (``"mm"``, ``"Millimeters"``, ...), or None when the unit is unknown."""
    return LENGTH_UNITS.get(unit.strip().lower())


def y_up_to_z_up(pose: np.ndarray) -> np.ndarray:
    """``pose`` (n, 7) in a Y-up frame expressed in the Z-up frame (NaN rows stay NaN)."""
    out = np.full_like(pose, np.nan)
    ok = np.all(np.isfinite(pose), axis=1)
    out[ok, :3] = Y_UP_TO_Z_UP.apply(pose[ok, :3])
    out[ok, 3:] = (Y_UP_TO_Z_UP * Rotation.from_quat(pose[ok, 3:])).as_quat()
    return out
