"""The solver's display state in the 3D scene: the SDC curve and its particles, the active idealized
curve, the mapped hand and the projected goal (all from ``solver/state``, task frame, m and rad)."""

from __future__ import annotations

import numpy as np

from bus import SolverState
from solver.robot import load_arm_model

from console.geometry import polyline_segments, pose_of_point6

CURVE_COLOR = (30, 120, 255)
PARTICLE_COLOR = (255, 140, 0)
IDEAL_COLOR = (40, 180, 90)
HAND_COLOR = (220, 40, 160)
GOAL_COLOR = (240, 200, 0)


class SolverView:
    """Draws one :class:`bus.SolverState` at a time under ``/solver``; ``update(None)`` hides it."""

    def __init__(self, scene, root: str = "/solver") -> None:
        self.scene = scene
        self.root = root
        model = load_arm_model()
        self.reference_rotation = model.fk(model.start_q)[1]
        """The task's reference orientation: the robot's initial tool orientation (rotation vectors are relative to it)."""
        empty = np.zeros((0, 2, 3), dtype=np.float32)
        self.curve = scene.add_line_segments(f"{root}/curve", empty, CURVE_COLOR, thickness=0.006)
        self.ideal = scene.add_line_segments(f"{root}/ideal", empty, IDEAL_COLOR, thickness=0.004)
        self.particles = scene.add_point_cloud(f"{root}/particles", np.zeros((1, 3), dtype=np.float32),
                                               PARTICLE_COLOR, point_size=0.012, point_shape="circle", visible=False)
        self.hand = scene.add_frame(f"{root}/hand", axes_length=0.05, axes_radius=0.003, origin_radius=0.01,
                                    origin_color=HAND_COLOR, visible=False)
        self.goal = scene.add_icosphere(f"{root}/goal", radius=0.012, color=GOAL_COLOR, visible=False)
        self.goal_axes = scene.add_frame(f"{root}/goal/axes", axes_length=0.04, axes_radius=0.002, show_axes=True)
        self.last_seq: int | None = None

    def update(self, state: SolverState | None) -> None:
        """Show ``state`` (None: hide the dynamic parts)."""
        if state is None:
            for h in (self.particles, self.hand, self.goal):
                h.visible = False
            self.curve.points = np.zeros((0, 2, 3), dtype=np.float32)
            self.ideal.points = np.zeros((0, 2, 3), dtype=np.float32)
            self.last_seq = None
            return
        if state.seq == self.last_seq:
            return
        self.last_seq = state.seq
        self.curve.points = polyline_segments(state.curve)
        self.ideal.points = polyline_segments(state.ideal)
        particles = np.asarray(state.particles)[:, :3]
        particles = particles[np.all(np.isfinite(particles), axis=1)]
        if len(particles):
            self.particles.points = particles.astype(np.float32)
            self.particles.colors = np.tile(np.array(PARTICLE_COLOR, dtype=np.uint8), (len(particles), 1))
        self.particles.visible = bool(len(particles))
        self._place(self.hand, state.hand)
        self._place(self.goal, state.projection)

    def _place(self, handle, point6) -> None:
        pose = pose_of_point6(point6, self.reference_rotation)
        if pose is None:
            handle.visible = False
            return
        handle.position, handle.wxyz = pose
        handle.visible = True
