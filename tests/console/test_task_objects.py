"""Issue 14: the task's objects move with the task, kinematically (console/task_objects.py)."""

from __future__ import annotations

import numpy as np
import pytest

from console.task_objects import TaskObjects
from studies import load_study


def _rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def test_the_block_is_carried_from_peg_a_and_left_on_peg_b():
    task = load_study().task("toy_on_peg")
    objects = TaskObjects(task)
    block0 = objects.poses["block"][0].copy()
    R = np.eye(3)
    path = [([0.45, -0.15, -0.20], 0.0), ([0.45, -0.15, -0.20], 1.0), ([0.45, -0.15, -0.05], 1.0),
            ([0.45, -0.40, -0.05], 1.0), ([0.45, -0.40, -0.195], 1.0)]
    for p, g in path:
        objects.update(np.array(p), R, g)
    assert objects.held == "block"
    assert objects.poses["block"][0] == pytest.approx([0.45, -0.40, -0.195])  # carried with the tool
    objects.update(np.array([0.45, -0.40, -0.195]), R, 0.0)  # the gripper opens over peg B
    assert objects.held is None
    assert objects.poses["block"][0] == pytest.approx([0.45, -0.40, block0[2]])  # seated as deep as on peg A
    objects.update(np.array([0.40, -0.22, -0.05]), R, 0.0)  # the arm leaves: the block stays
    assert objects.poses["block"][0] == pytest.approx([0.45, -0.40, block0[2]])
    objects.reset()
    assert objects.poses["block"][0] == pytest.approx(block0)


def test_closing_far_from_the_block_picks_nothing_and_a_drop_off_the_pegs_lands_on_the_table():
    task = load_study().task("toy_on_peg")
    objects = TaskObjects(task)
    objects.update(np.array([0.40, -0.22, -0.05]), np.eye(3), 1.0)
    assert objects.held is None
    objects.update(np.array([0.40, -0.22, -0.05]), np.eye(3), 0.0)
    objects.update(np.array([0.45, -0.15, -0.20]), np.eye(3), 1.0)
    objects.update(np.array([0.35, -0.30, -0.10]), np.eye(3), 1.0)
    objects.update(np.array([0.35, -0.30, -0.10]), np.eye(3), 0.0)
    table_top = -0.33 + 0.02
    assert objects.poses["block"][0] == pytest.approx([0.35, -0.30, table_top + 0.01])


def test_the_cup_tilts_with_the_tool():
    task = load_study().task("pouring")
    objects = TaskObjects(task)
    objects.update(np.array([0.42, -0.15, -0.18]), np.eye(3), 1.0)
    assert objects.held == "cup A"
    objects.update(np.array([0.45, -0.33, -0.02]), _rot_x(1.75), 1.0)
    assert objects.tilt_rad("cup A") == pytest.approx(1.75)
    objects.update(np.array([0.42, -0.15, -0.18]), np.eye(3), 0.0)  # back over its stand, released
    assert objects.tilt_rad("cup A") == pytest.approx(0.0) and objects.poses["cup A"][0] == pytest.approx([0.42, -0.15, -0.18])
