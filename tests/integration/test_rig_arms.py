"""Issue 15 across real processes: the rig (sdc hubo, mocap, solver over real Zenoh) on the UR5, whose 6-joint
commands and states cross the bus, and on the Panda; each runs a pouring trial to completion."""

from __future__ import annotations

import subprocess
import sys

import pytest

from helpers import free_port
from solver.robot.description import example_robot_data_installed

pytestmark = [
    pytest.mark.integration, pytest.mark.slow,
    pytest.mark.skipif(not example_robot_data_installed(), reason="example-robot-data not installed (pip install -e '.[arms]')"),
]


@pytest.mark.timeout(400)
@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_sdc_demo_headless_on_another_arm(robot):
    port = free_port()
    done = subprocess.run([sys.executable, "-m", "sdc", "demo", "--headless", "--robot", robot, "--task", "pouring",
                           "--condition", "svf", "--trials", "2", "--seed", "3", "--zenoh-port", str(port)],
                          stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=380)
    assert done.returncode == 0, done.stderr[-3000:]
    assert f"robot={robot}" in done.stderr, done.stderr[-3000:]  # the bridge drives that arm's limits
    assert "  -> completed in" in done.stdout, done.stdout
    assert done.stdout.count("segment.complete") == 4, done.stdout  # pouring's four segments
    assert "rejected a payload" not in done.stderr, done.stderr[-3000:]  # every command fitted the arm
