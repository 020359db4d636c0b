"""A task's objects (pegs and block, cups, bundt pan, table) and its idealized curves in the 3D scene.

Objects come from the study file (``tasks.<name>.objects``: centre and size in metres, task frame);
the idealized curves of every segment (``Study.segments(task)``) are drawn faint, so the experimenter
sees the whole task before a trial starts. ``show(task)`` replaces what was drawn for another task.
"""

from __future__ import annotations

import numpy as np

from studies import Study

from console.geometry import polyline_segments, ring_mesh

IDEAL_COLOR = (120, 140, 160)
"""Colour of the faint idealized curves of all segments."""


class TaskScene:
    """Draws one task at a time under ``/task``."""

    def __init__(self, scene, study: Study, root: str = "/task") -> None:
        self.scene = scene
        self.study = study
        self.root = root
        self.task: str | None = None
        self._handles: list = []

    def show(self, task: str | None) -> None:
        """Draw ``task`` (None or an unknown name: nothing); a no-op when it is already shown."""
        if task == self.task:
            return
        for handle in self._handles:
            handle.remove()
        self._handles = []
        self.task = task
        if task is None or task not in self.study.task_names:
            return
        model = self.study.task(task)
        for i, obj in enumerate(model.objects):
            self._handles.append(self._add_object(f"{self.root}/obj{i}", obj))
        for i, segment in enumerate(self.study.segments(task)):
            n = 200 if segment.laps else 60
            points = segment.curve.sample(n)
            self._handles.append(self.scene.add_line_segments(
                f"{self.root}/ideal{i}", polyline_segments(points), IDEAL_COLOR, thickness=0.003))
        self._handles.append(self.scene.add_label(f"{self.root}/title", model.title,
                                                  position=np.asarray(model.objects[0].center_m) + [0, 0, 0.05]
                                                  if model.objects else (0.4, -0.2, 0.1)))

    def _add_object(self, name: str, obj):
        center = np.asarray(obj.center_m, dtype=np.float64)
        size = np.asarray(obj.size_m, dtype=np.float64)
        color = tuple(int(c) for c in obj.color)
        if obj.shape == "box":
            return self.scene.add_box(name, color=color, dimensions=tuple(size), position=center)
        if obj.shape == "cylinder":
            return self.scene.add_cylinder(name, radius=float(size[0]), height=float(size[2]), color=color, position=center)
        vertices, faces = ring_mesh(size[0], size[1], size[2])
        return self.scene.add_mesh_simple(name, vertices, faces, color=color, side="double", position=center)
