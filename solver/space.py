"""The 6D space of the solver: metres for position, radians for rotation, one length per radian.

Distances in 6D mix metres and radians, so every nearest point, rank, speed limit and tolerance in
6D is taken after scaling the rotation part by ``length_per_radian`` (m/rad, a study setting). The
solver's kernels work in these *scaled* coordinates; the public API takes and returns unscaled 6D
points ``[x, y, z, rx, ry, rz]`` (m, rad).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver.validation import number_in


@dataclass(frozen=True)
class Metric6D:
    """Scaling of 6D points.

    length_per_radian: metres that one radian of rotation counts as in 6D distances (m/rad), > 0.
    """

    length_per_radian: float = 0.1

    def __post_init__(self) -> None:
        number_in("length_per_radian", self.length_per_radian, 0.0, 100.0, low_open=True)
        s = self.length_per_radian
        weights = np.array([1.0, 1.0, 1.0, s, s, s])
        weights.setflags(write=False)
        object.__setattr__(self, "_weights", weights)  # built once: scale() runs on every control tick

    @property
    def weights(self) -> np.ndarray:
        """Per-component scale (6,): 1 for x, y, z and ``length_per_radian`` for rx, ry, rz (read-only)."""
        return self._weights

    def scale(self, points) -> np.ndarray:
        """Unscaled 6D point(s) (m, rad) -> scaled (m)."""
        return np.asarray(points, dtype=np.float64) * self._weights

    def unscale(self, points) -> np.ndarray:
        """Scaled 6D point(s) (m) -> unscaled (m, rad)."""
        return np.asarray(points, dtype=np.float64) / self._weights

    def distance(self, a, b) -> float:
        """6D distance (m) between two unscaled points, rotation counted at ``length_per_radian``."""
        return float(np.linalg.norm(self.scale(np.asarray(a) - np.asarray(b))))
