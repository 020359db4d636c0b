"""Issue 14's must-show, in Debian's chromium via Playwright against a real ``sdc demo`` at 1600x1000:
the table's share of the view at the default camera, the block carried to peg B by a completed
toy_on_peg trial, and the trial's MCAP read back with each Foxglove channel valid against Foxglove's
JSON schemas; then the SDC trial replayed from its log, paused and scrubbed to its middle: the arm
where the log says and particle pixels in a colour no robot part has (a replay, paused: a live trial
outruns a screenshot on a loaded machine). Screenshots: the test's tmp_path."""

from __future__ import annotations

import numpy as np
import pytest
from trial_logs import foxglove_validation_errors

from console_helpers import (DemoProcess, button, chromium_missing_reason, field, launch_chromium, press, tab,
                             wait_for_attribute)
from scene_pixels import block_mask, canvas_rgb, particle_mask, project
from console.camera import view_preset
from server import read_trial_log
from solver.robot import load_arm_model
from solver.robot.visuals import ArmVisuals
from studies import load_study

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.integration,
              pytest.mark.skipif(chromium_missing_reason() is not None, reason=chromium_missing_reason() or "")]

W, H = 1600, 1000
SCENE_Y, SCENE_X = slice(170, 950), slice(360, 1190)
"""The canvas region read for colours: clear of viser's panel (its legend swatches) on the right, the
software-WebGL notice at the top left, the live plots' window and the axes gizmo at the bottom left (px)."""


def _scene(rgb: np.ndarray) -> np.ndarray:
    return rgb[SCENE_Y, SCENE_X]


ORANGE = (217, 115, 26)
"""The gripper housing's (and the chest plate's) colour in the URDF."""


def _orange_mask(rgb: np.ndarray) -> np.ndarray:
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    return (r > 120) & (g > 0.35 * r) & (g < 0.75 * r) & (b < 0.35 * r)


def _orange_shapes():
    visuals = ArmVisuals.of_model(load_arm_model())
    return visuals, [s for s in visuals.shapes if s.color == ORANGE]


def _world(visuals, shape, q) -> np.ndarray:
    import pinocchio as pin

    if shape.frame == "base":
        return np.asarray(shape.position)
    p, wxyz = visuals.frames(np.asarray(q))[shape.frame]
    R = pin.Quaternion(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).toRotationMatrix()
    return p + R @ shape.position


def _gripper_housing_px(q, pose, shape_hw) -> np.ndarray:
    visuals, shapes = _orange_shapes()
    housing = [s for s in shapes if s.frame != "base"]
    points = np.array([_world(visuals, s, q) for s in housing])
    return project(points, pose, shape_hw[1], shape_hw[0]).mean(axis=0)


def _torso_orange_px(pose, shape_hw) -> np.ndarray:
    """Pixels (n, 2) of the orange shapes fixed to the torso (the chest plate, the left hand)."""
    _, shapes = _orange_shapes()
    return project(np.array([s.position for s in shapes if s.frame == "base"]), pose, shape_hw[1], shape_hw[0])


def _table_mask(rgb: np.ndarray) -> np.ndarray:
    """The table's brown (150, 120, 90) under the scene's lights: r > g > b, red ahead of blue by 35..110."""
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    return (r > g + 8) & (g > b + 8) & (r - b > 35) & (r - b < 110) & (r > 90)


@pytest.mark.timeout(900)
def test_scene_block_on_peg_b_foxglove_log_and_a_replay_scrubbed_to_its_middle(tmp_path):
    study = load_study()
    task = study.task("toy_on_peg")
    objects = {o.name: o for o in task.objects}
    from playwright.sync_api import sync_playwright

    # Session seed 5: the first participant starts with toy_on_peg, trial 1 direct, trial 2 SDC.
    with DemoProcess(tmp_path / "session", "--session-seed", "5", "--practice", "none") as demo, \
            sync_playwright() as playwright:
        demo.wait_ready(240)
        browser = launch_chromium(playwright)
        page = browser.new_page(viewport={"width": W, "height": H})
        page.goto(demo.url)
        page.wait_for_selector("#sdc-console-display", timeout=90_000)
        page.wait_for_timeout(3000)
        assert "Shared Dynamic Curve" in page.locator("#sdc-legend").inner_text()

        # 1. The default camera frames the task: the table spans at least a third of the view's width.
        rgb, box = canvas_rgb(page)
        page.screenshot(path=str(tmp_path / "1_default_camera.png"))
        assert abs(box["width"] - W) < 2, box
        columns = np.flatnonzero(_table_mask(rgb).sum(axis=0) >= 8)
        share = (columns.max() - columns.min()) / rgb.shape[1]
        assert share >= 1 / 3, f"the table spans {share:.0%} of the view's width"
        assert particle_mask(_scene(rgb)).sum() < 20  # nothing in the particles' colours before a trial

        # 2. Trial 1 (toy_on_peg, direct): the block is carried and left on peg B.
        field(page, "New participant ID").fill("P01")
        press(button(page, "Register participant"))
        wait_for_attribute(page, "#sdc-participant-info", "data-condition", lambda v: bool(v), 20)
        tab(page, "Trial")
        press(page.get_by_role("button", name="Start trial 1 of toy_on_peg"))
        row = "#sdc-trial-list tr[data-task='toy_on_peg'][data-number='1']"
        wait_for_attribute(page, row, "data-state", "completed", 150)
        page.wait_for_timeout(2500)
        rgb, _ = canvas_rgb(page)
        page.screenshot(path=str(tmp_path / "2_block_on_peg_b.png"))
        pose = view_preset("task", task)
        tops = {name: np.asarray(objects[name].center_m) + [0, 0, objects[name].size_m[2] / 2] for name in ("peg A", "peg B")}
        peg_px = {name: project(p, pose, rgb.shape[1], rgb.shape[0])[0] for name, p in tops.items()}
        ys, xs = np.nonzero(block_mask(_scene(rgb)))
        assert len(xs) >= 30, f"the red block is not in view ({len(xs)} px)"
        centroid = np.array([xs.mean() + SCENE_X.start, ys.mean() + SCENE_Y.start])
        d = {name: float(np.linalg.norm(centroid - px)) for name, px in peg_px.items()}
        assert d["peg B"] < 45 and d["peg B"] < d["peg A"] / 3, f"block at {centroid}, pegs at {peg_px}"

        # 3. Trial 2 (toy_on_peg, SDC) runs live, then is replayed from its log: paused, scrubbed to the middle.
        press(page.get_by_role("button", name="Start trial 2 of toy_on_peg"))
        wait_for_attribute(page, "#sdc-trial-list tr[data-task='toy_on_peg'][data-number='2']", "data-state", "completed", 150)
        tab(page, "Replay")
        page.locator("xpath=//label[normalize-space()='Trial']/ancestor::div[.//input][1]//input").first.click(force=True)
        press(page.get_by_role("option", name="trial 2 (#2"))
        press(button(page, "Load trial"))
        wait_for_attribute(page, "#sdc-replay", "data-state", lambda v: v in ("playing", "paused"), 20)
        press(button(page, "Pause", exact=True))
        wait_for_attribute(page, "#sdc-replay", "data-state", "paused", 20)
        track = page.locator(".mantine-Slider-root").first.bounding_box()
        page.mouse.click(track["x"] + track["width"] / 2, track["y"] + track["height"] / 2)
        duration = float(page.locator("#sdc-replay").get_attribute("data-duration"))
        t = float(wait_for_attribute(page, "#sdc-replay", "data-t",
                                     lambda v: v is not None and abs(float(v) - duration / 2) < 0.15 * duration, 20))
        page.wait_for_timeout(2500)  # the scene settles at the scrubbed time
        assert page.locator("#sdc-replay").get_attribute("data-t") == f"{t:.3f}"  # still paused there
        rgb, _ = canvas_rgb(page)
        page.screenshot(path=str(tmp_path / "4_replay_middle.png"))
        replayed_trial = int(page.locator("#sdc-replay").get_attribute("data-trial"))
        start_ns = int(page.locator("#sdc-replay").get_attribute("data-start-ns"))
        browser.close()

    # The replayed frame shows the arm where the log says at that time, with the SDC's particles.
    log_path = next((tmp_path / "session" / "trials" / "P01" / "toy_on_peg").glob("02_trial_a*.mcap"))
    log = read_trial_log(log_path)
    states = log.on("/robot/state")
    started = next(m.log_time for m in log.on("/server/events") if m.data["kind"] == "trial.start")
    assert started - 2e9 < start_ns <= started  # the replay starts just before the trial's start
    q = [m for m in states if (m.log_time - start_ns) / 1e9 <= t][-1].data["q"]
    px, px_end = (_gripper_housing_px(qq, view_preset("task", task), rgb.shape) for qq in (q, states[-1].data["q"]))
    assert np.linalg.norm(px - px_end) > 40, "the arm is drawn at its end pose mid-trial: the check could not tell"
    ys, xs = np.nonzero(_orange_mask(_scene(rgb)))
    xs, ys = xs + SCENE_X.start, ys + SCENE_Y.start
    keep = np.ones(len(xs), dtype=bool)
    for u, v in _torso_orange_px(view_preset("task", task), rgb.shape):  # not the torso's orange parts
        keep &= np.hypot(xs - u, ys - v) > 60
    assert keep.sum() >= 30, "no gripper in view"
    centroid = np.array([xs[keep].mean(), ys[keep].mean()])
    assert np.linalg.norm(centroid - px) < 45, f"gripper drawn at {centroid}, the log puts it at {px} (t={t:.2f} s)"
    n = int(particle_mask(_scene(rgb)).sum())
    assert n >= 150, f"only {n} pixels in the particles' colours in the replayed SDC trial (#{replayed_trial})"
    assert not any(particle_mask(np.array([[c]], dtype=np.uint8))[0, 0]
                   for c in ArmVisuals.of_model(load_arm_model()).colors | {tuple(o.color) for o in task.objects})

    # 4. Trial 1's log: each Foxglove channel read back and valid against Foxglove's JSON schemas.
    logs = sorted((tmp_path / "session" / "trials" / "P01" / "toy_on_peg").glob("01_trial_a*.mcap"))
    assert logs, list((tmp_path / "session").rglob("*.mcap"))
    counts = foxglove_validation_errors(logs[-1])
    assert counts["/tf"] > 50 and counts["/foxglove/solver"] > 20, counts
