"""The colours of the 3D scene, shared by the console and the Foxglove log (RGB 0..255).

Chosen so that no element of the solver's display has a colour of the arm (greys, near-black and the
gripper's orange, :attr:`solver.robot.visuals.ArmVisuals.colors`) and each is told from the others.
"""

from __future__ import annotations

import numpy as np

IDEAL_COLOR = (40, 180, 90)
"""The active segment's idealized curve, and its goal (green)."""
GOAL_COLOR = IDEAL_COLOR
CURVE_COLOR = (30, 120, 255)
"""The Shared Dynamic Curve (blue)."""
HAND_COLOR = (0, 200, 230)
"""The hand's mapped 6D point (cyan)."""
COMMAND_COLOR = (250, 200, 0)
"""The commanded point: the user point's projection on the SDC, where the tool is sent (gold)."""
PARTICLE_START_COLOR = (110, 40, 210)
PARTICLE_END_COLOR = (245, 70, 190)
"""Particles are coloured by rank along the curve: violet at its start, pink at its goal end."""
EDGE_BAND_COLOR = (230, 50, 50)
"""Stirring's edge band (red); an edge hit flashes it."""
LAST_TRIAL_ALPHA = 0.35
"""Opacity of the last trial's curves, kept dimmed until the next trial starts."""
LEGEND = (("idealized curve, goal", IDEAL_COLOR), ("Shared Dynamic Curve", CURVE_COLOR),
          ("particles (violet start → pink goal)", PARTICLE_END_COLOR), ("hand (mapped 6D point)", HAND_COLOR),
          ("commanded point", COMMAND_COLOR))


def particle_colors(n: int) -> np.ndarray:
    """(n, 3) uint8 colours by rank along the curve: particle 0 violet .. particle n-1 pink."""
    t = np.linspace(0.0, 1.0, n)[:, None] if n > 1 else np.zeros((n, 1))
    ramp = (1.0 - t) * np.array(PARTICLE_START_COLOR) + t * np.array(PARTICLE_END_COLOR)
    return np.round(ramp).astype(np.uint8)
