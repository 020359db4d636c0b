"""Issue 14: the default camera frames the task's workspace (console/camera.py); the browser test
measures the same on real pixels (test_console_scene_browser.py)."""

from __future__ import annotations

import numpy as np
import pytest
from scene_pixels import box_corners, project

from console.camera import PRESETS, view_preset
from studies import load_study


@pytest.mark.parametrize("task", ["toy_on_peg", "pouring", "stirring"])
def test_the_task_view_shows_the_table_across_at_least_a_third_of_the_width(task):
    model = load_study().task(task)
    table = next(o for o in model.objects if o.name == "table")
    uv = project(box_corners(table.center_m, table.size_m), view_preset("task", model), 1600, 1000)
    assert (uv[:, 0].max() - uv[:, 0].min()) / 1600 >= 1 / 3
    assert uv[:, 0].min() > 0 and uv[:, 0].max() < 1200 and uv[:, 1].max() < 1000  # whole, left of the panel


def test_presets_are_distinct_and_unknown_ones_are_refused():
    model = load_study().task("toy_on_peg")
    positions = {tuple(np.round(view_preset(p, model).position, 3)) for p in PRESETS}
    assert len(positions) == len(PRESETS)
    assert view_preset("participant", model).position[0] < 0  # behind the robot
    with pytest.raises(ValueError, match="known: task, robot, participant"):
        view_preset("top", model)
