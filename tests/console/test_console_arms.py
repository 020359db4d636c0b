"""Issue 15's must-show in a real browser: ``sdc demo --robot panda`` draws the Panda from its URDF meshes
(viser's ViserUrdf), frames its workspace, and runs a trial on it to completion; the screenshots are kept
in the test's tmp output (console-panda-*.png)."""

from __future__ import annotations

import pytest

from console_helpers import (skip_without_chromium, DemoProcess, button, press, field, launch_chromium,
                             open_console, tab, wait_for_attribute)
from solver.robot.description import example_robot_data_installed

pytestmark = [
    pytest.mark.browser, pytest.mark.integration, pytest.mark.slow, skip_without_chromium,
    pytest.mark.skipif(not example_robot_data_installed(), reason="example-robot-data not installed (pip install -e '.[arms]')"),
]


def _screenshot_pixels(page, path):
    from io import BytesIO

    import numpy as np
    from PIL import Image

    data = page.screenshot(path=str(path), timeout=180_000)  # software WebGL on a loaded machine: meshes take a while
    return np.asarray(Image.open(BytesIO(data)).convert("L"), dtype=np.float64)


@pytest.mark.timeout(600)
def test_demo_on_the_panda_draws_the_arm_and_completes_a_trial(tmp_path):
    from playwright.sync_api import sync_playwright

    with DemoProcess(tmp_path / "demo-session", "--session-seed", "5", "--robot", "panda") as demo:
        demo.wait_ready(timeout_s=240)
        assert any("robot=panda" in line for line in demo.lines), "\n".join(demo.lines[-20:])
        with sync_playwright() as playwright:
            browser = launch_chromium(playwright)
            try:
                page = open_console(browser, demo.url)
                page.wait_for_timeout(3000)  # the meshes arrive
                still = _screenshot_pixels(page, tmp_path / "console-panda-start.png")
                assert float(still.var()) > 50.0, "the 3D scene looks blank"
                field(page, "New participant ID").fill("P01")
                press(button(page, "Register participant"))
                wait_for_attribute(page, "#sdc-participant-info", "data-condition", lambda v: bool(v), 10)
                tab(page, "Trial")
                press(page.get_by_role("button", name="Start practice"))
                wait_for_attribute(page, "#sdc-console-display", "data-phase", "running", 40)
                page.wait_for_timeout(1000)
                press(button(page, "End practice (completed)"))
                first_task = page.locator("#sdc-trial-list tr[data-number='0']").first.get_attribute("data-task")
                press(page.get_by_role("button", name="Start trial 1 of"))
                wait_for_attribute(page, "#sdc-console-display", "data-phase", "running", 40)
                page.wait_for_timeout(2500)
                moving = _screenshot_pixels(page, tmp_path / "console-panda-trial.png")
                # the arm moved between the two pictures: the scene changed where it is drawn
                changed = float((abs(moving - still) > 30).mean())
                assert changed > 0.002, f"only {changed:.4%} of the pixels changed while the Panda ran a trial"
                trial_row = f"#sdc-trial-list tr[data-task='{first_task}'][data-number='1']"
                wait_for_attribute(page, trial_row, "data-state", "completed", 120)
                tab(page, "Health")
                assert {"hubo/arm", "solver/main", "mocap/hand"} <= set(page.locator("#sdc-health").get_attribute("data-alive").split())
            finally:
                browser.close()
