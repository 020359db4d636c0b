"""The solver's display state in the 3D scene (from ``solver/state``, task frame, m and rad).

The active segment's idealized curve (green) with small orientation frames along it (its rotation
half: x red, y green, z blue), the Shared Dynamic Curve (blue), its particles as small spheres
coloured by rank along the curve (violet at the start, pink at the goal end), the mapped hand (cyan,
with its axes), the commanded point (gold: the hand's projection on the SDC, where the tool is sent)
and the segment's goal with its position tolerance (a translucent green sphere). Colours:
:mod:`server.scene_style`, shared with the Foxglove log. When the solver goes quiet (a trial ended)
the last curves stay, dimmed (:meth:`SolverView.dim`), until the next state arrives.
"""

from __future__ import annotations

import html

import numpy as np

from bus import SolverState
from server.scene_style import (COMMAND_COLOR, CURVE_COLOR, GOAL_COLOR, HAND_COLOR, IDEAL_COLOR, LAST_TRIAL_ALPHA,
                                LEGEND, particle_colors)
from solver.robot import load_arm_model

from console.geometry import icosphere_mesh, polyline_segments, pose_of_point6

PARTICLE_RADIUS_M = 0.006
"""Radius (m) of a particle's sphere."""
ORIENTATION_FRAMES = 6
"""Orientation frames drawn along the idealized curve."""
MAX_PARTICLES = 200


def _dimmed(rgb) -> tuple[int, int, int]:
    """``rgb`` blended toward white (the scene's background) by :data:`LAST_TRIAL_ALPHA`."""
    return tuple(int(round(255 - LAST_TRIAL_ALPHA * (255 - c))) for c in rgb)


def _set_line(handle, segments: np.ndarray, rgb) -> None:
    """Line segments (n, 2, 3) in one colour (viser wants a colour per segment end)."""
    handle.points = segments
    handle.colors = np.tile(np.array(rgb, dtype=np.uint8), (*np.shape(segments)[:2], 1))


class SolverView:
    """Draws one :class:`bus.SolverState` at a time under ``/solver``.

    ``goal_tolerances``: the active task's per-segment goal tolerance (m; None for a closed segment
    without a goal), set with :meth:`set_task`. ``update(None)`` hides the dynamic parts.
    """

    def __init__(self, scene, root: str = "/solver") -> None:
        self.scene = scene
        self.root = root
        model = load_arm_model()
        self.reference_rotation = model.fk(model.start_q)[1]
        """The task's reference orientation: the robot's initial tool orientation (rotation vectors are relative to it)."""
        self.goal_tolerances: list[float | None] = []
        empty = np.zeros((0, 2, 3), dtype=np.float32)
        self.curve = scene.add_line_segments(f"{root}/curve", empty, CURVE_COLOR, thickness=0.006)
        self.ideal = scene.add_line_segments(f"{root}/ideal", empty, IDEAL_COLOR, thickness=0.004)
        self._sphere = icosphere_mesh(PARTICLE_RADIUS_M)
        self.particles = None
        self._n_particles = -1
        self.orientation = None
        self.hand = scene.add_frame(f"{root}/hand", axes_length=0.05, axes_radius=0.003, origin_radius=0.012,
                                    origin_color=HAND_COLOR, visible=False)
        self.command = scene.add_icosphere(f"{root}/command", radius=0.009, color=COMMAND_COLOR, visible=False)
        self.goal = scene.add_icosphere(f"{root}/goal", radius=0.006, color=GOAL_COLOR, visible=False)
        self.tolerance = scene.add_icosphere(f"{root}/goal/tolerance", radius=1.0, color=GOAL_COLOR, opacity=0.25,
                                             scale=0.015)
        self.last_seq: int | None = None
        self.dimmed = False
        self.last_particles = np.zeros((0, 3))
        """The particle positions drawn last (m), for the tests and the replay."""

    def set_task(self, goal_tolerances) -> None:
        """The active task's per-segment goal tolerances (m; None: a closed segment, no goal drawn)."""
        self.goal_tolerances = list(goal_tolerances)

    def update(self, state: SolverState | None) -> None:
        """Show ``state`` (None: hide the dynamic parts)."""
        if state is None:
            self.clear()
            return
        if state.seq == self.last_seq and not self.dimmed:
            return
        self.last_seq = state.seq
        self.dimmed = False
        _set_line(self.curve, polyline_segments(state.curve), CURVE_COLOR)
        ideal = np.asarray(state.ideal, dtype=np.float64)
        _set_line(self.ideal, polyline_segments(ideal), IDEAL_COLOR)
        self._draw_particles(np.asarray(state.particles)[:MAX_PARTICLES, :3])
        self._draw_orientation(ideal)
        self._place(self.hand, state.hand)
        self._place(self.command, state.projection)
        self._draw_goal(ideal, state.segment)

    def dim(self) -> None:
        """Keep the last curves, dimmed (the trial ended); hide the moving points. The next state undims."""
        if self.dimmed or self.last_seq is None:
            return
        self.dimmed = True
        _set_line(self.curve, self.curve.points, _dimmed(CURVE_COLOR))
        _set_line(self.ideal, self.ideal.points, _dimmed(IDEAL_COLOR))
        for h in (self.hand, self.command):
            h.visible = False
        if self.particles is not None:
            self.particles.batched_colors = np.tile(np.array(_dimmed(CURVE_COLOR), dtype=np.uint8),
                                                    (max(self._n_particles, 1), 1))

    def clear(self) -> None:
        """Remove everything (a new trial starts, or another task is shown)."""
        for h in (self.hand, self.command, self.goal):
            h.visible = False
        _set_line(self.curve, np.zeros((0, 2, 3), dtype=np.float32), CURVE_COLOR)
        _set_line(self.ideal, np.zeros((0, 2, 3), dtype=np.float32), IDEAL_COLOR)
        self._draw_particles(np.zeros((0, 3)))
        if self.orientation is not None:
            self.orientation.visible = False
        self.last_seq = None
        self.dimmed = False

    # -- parts --------------------------------------------------------------------------------------------
    def _draw_particles(self, points: np.ndarray) -> None:
        points = points[np.all(np.isfinite(points), axis=1)] if len(points) else np.zeros((0, 3))
        self.last_particles = points.copy()
        n = len(points)
        if n != self._n_particles:  # the instance count is fixed per handle: rebuild on a change
            if self.particles is not None:
                self.particles.remove()
                self.particles = None
            self._n_particles = n
            if n:
                vertices, faces = self._sphere
                self.particles = self.scene.add_batched_meshes_simple(
                    f"{self.root}/particles", vertices, faces, batched_wxyzs=np.tile([1.0, 0, 0, 0], (n, 1)),
                    batched_positions=points.astype(np.float32), batched_colors=particle_colors(n),
                    material="toon3", cast_shadow=False, receive_shadow=False, lod="off")
            return
        if n:
            self.particles.batched_positions = points.astype(np.float32)
            self.particles.batched_colors = particle_colors(n)

    def _draw_orientation(self, ideal: np.ndarray) -> None:
        if ideal.ndim != 2 or ideal.shape[1] != 6 or len(ideal) < 2 or not np.all(np.isfinite(ideal)):
            if self.orientation is not None:
                self.orientation.visible = False
            return
        idx = np.linspace(0, len(ideal) - 1, ORIENTATION_FRAMES).round().astype(int)
        wxyzs, positions = [], []
        for i in idx:
            pose = pose_of_point6(ideal[i], self.reference_rotation)
            positions.append(pose[0])
            wxyzs.append(pose[1])
        if self.orientation is None:
            self.orientation = self.scene.add_batched_axes(f"{self.root}/orientation", np.array(wxyzs), np.array(positions),
                                                           axes_length=0.03, axes_radius=0.0015)
        else:
            self.orientation.batched_wxyzs = np.array(wxyzs)
            self.orientation.batched_positions = np.array(positions)
            self.orientation.visible = True

    def _draw_goal(self, ideal: np.ndarray, segment: int) -> None:
        tolerance = self.goal_tolerances[segment] if 0 <= segment < len(self.goal_tolerances) else None
        if tolerance is None or ideal.ndim != 2 or len(ideal) < 2 or not np.all(np.isfinite(ideal[-1, :3])):
            self.goal.visible = False
            return
        self.goal.position = ideal[-1, :3]
        self.tolerance.scale = float(tolerance)
        self.goal.visible = True

    def _place(self, handle, point6) -> None:
        pose = pose_of_point6(point6, self.reference_rotation)
        if pose is None:
            handle.visible = False
            return
        handle.position, handle.wxyz = pose
        handle.visible = True


LEGEND_ID = "sdc-legend"


def legend_html() -> str:
    """One line of colour swatches naming the solver's display (``#sdc-legend``)."""
    items = "".join(
        f"<span style='white-space:nowrap;margin-right:10px'><span style='display:inline-block;width:10px;height:10px;"
        f"border-radius:5px;background:rgb{rgb};margin-right:3px'></span>{html.escape(name)}</span>"
        for name, rgb in LEGEND)
    return (f'<div id="{LEGEND_ID}" style="font-size:0.78em;line-height:1.5;padding:0 8px">{items}'
            "<span style='white-space:nowrap'>axes: orientation (x red, y green, z blue)</span></div>")
