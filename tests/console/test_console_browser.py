"""Issue 5's must-show, in a real browser (Debian's chromium via Playwright) against a real ``sdc demo``:
register a participant, see the condition, run the practice and a simulated trial through the spoken
countdown to completion, see it marked done, download the export, and a non-blank 3D scene."""

from __future__ import annotations

import sqlite3
import zipfile

import pytest

from console_helpers import (skip_without_chromium, DemoProcess, SceneRecorder, button, press, canvas_variance, field, launch_chromium,
                             open_console, tab, wait_for_attribute)

pytestmark = [pytest.mark.browser, pytest.mark.integration, pytest.mark.slow, skip_without_chromium]


SPEECH_SPY = """(() => { window.__speakCalls = [];
    const synth = window.speechSynthesis, speak = synth.speak.bind(synth);
    synth.speak = (utterance) => { window.__speakCalls.push(utterance.text); return speak(utterance); }; })()"""
"""Installed before the participant view loads: records every utterance handed to speechSynthesis.speak."""


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    # Session seed 5: the first participant gets toy-on-peg first (the quickest task to simulate).
    with DemoProcess(tmp_path_factory.mktemp("console") / "demo-session", "--session-seed", "5") as process:
        process.wait_ready()
        yield process


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        chromium = launch_chromium(playwright)
        yield chromium
        chromium.close()


def test_register_run_trial_export_and_scene(demo, browser, tmp_path):
    scene = SceneRecorder()
    page = open_console(browser, demo.url, scene)
    viewer = browser.new_page(viewport={"width": 900, "height": 700})
    viewer.add_init_script(SPEECH_SPY)
    viewer.goto(demo.participant_url)
    viewer.wait_for_selector("#sdc-participant-display", timeout=90_000)
    viewer.mouse.click(450, 350)  # one click lets the page speak

    # A name is refused with the rule shown; a pseudonym is registered and gets a condition.
    field(page, "New participant ID").fill("John Smith")
    press(button(page, "Register participant"))
    page.wait_for_function("document.querySelector('#sdc-participant-error').textContent.includes('not allowed')")
    field(page, "New participant ID").fill("P01")
    press(button(page, "Register participant"))
    condition = wait_for_attribute(page, "#sdc-participant-info", "data-condition", lambda v: bool(v), 10)
    assert condition in ("sdc", "svf", "direct", "overhelp")
    assert "Condition" in page.locator("#sdc-participant-info").inner_text()

    # Practice: countdown (shown large in both views), control, stop.
    tab(page, "Trial")
    press(page.get_by_role("button", name="Start practice"))
    wait_for_attribute(page, "#sdc-console-display", "data-phase", "countdown", 30)
    wait_for_attribute(viewer, "#sdc-participant-display", "data-phase", "countdown", 5)
    wait_for_attribute(page, "#sdc-console-display", "data-phase", "running", 10)
    page.wait_for_timeout(1000)
    press(button(page, "End practice (completed)"))
    first_task = page.locator("#sdc-trial-list tr[data-number='0']").first.get_attribute("data-task")
    wait_for_attribute(page, f"#sdc-trial-list tr[data-task='{first_task}'][data-number='0']", "data-state", "completed", 10)

    # Trial 1: the simulated participant completes it; the list marks it done.
    press(page.get_by_role("button", name="Start trial 1 of"))
    wait_for_attribute(page, "#sdc-console-display", "data-phase", "countdown", 30)
    wait_for_attribute(page, "#sdc-console-display", "data-phase", "running", 10)
    running = scene.mark()
    page.wait_for_timeout(1500)
    # The 3D scene follows the trial: the arm's links and the hand's frame are moved, not just drawn.
    moved = scene.values_since(running, "/robot/")
    assert sum(len(v) >= 3 for v in moved.values()) >= 3, moved.keys()
    assert len(scene.values_since(running, "/solver/hand").get("/solver/hand position", ())) >= 3
    assert scene.undecodable == 0
    variance = canvas_variance(page)
    page.screenshot(path=str(tmp_path / "console.png"))
    assert variance > 50.0, f"the 3D scene looks blank (grey variance {variance:.1f})"
    trial_row = f"#sdc-trial-list tr[data-task='{first_task}'][data-number='1']"
    wait_for_attribute(page, trial_row, "data-state", "completed", 90)
    row = page.locator(trial_row)
    assert "✔" in row.inner_text()
    # Spoken for real: what reached speechSynthesis.speak (the spy), not what the app says it did.
    spoken = viewer.evaluate("window.__speakCalls || []")
    assert ["5", "4", "3", "2", "1", "Go"] == spoken[-6:], spoken
    assert spoken == viewer.evaluate("window.__sdcSpoken || []")

    # Health shows the three rig processes alive.
    tab(page, "Health")
    alive = page.locator("#sdc-health").get_attribute("data-alive")
    assert {"hubo/arm", "solver/main", "mocap/hand"} <= set(alive.split())

    # The export: a zip with the database (both trials in it) and the trials' MCAP logs.
    tab(page, "Export")
    with page.expect_download(timeout=30_000) as download_info:
        press(button(page, "Download export (.zip)"))
    target = tmp_path / download_info.value.suggested_filename
    download_info.value.save_as(target)
    with zipfile.ZipFile(target) as archive:
        names = archive.namelist()
        assert archive.testzip() is None
        db_name = next(n for n in names if n.endswith("/session.sqlite3"))
        (tmp_path / "db.sqlite3").write_bytes(archive.read(db_name))
    assert sum(n.endswith(".mcap") for n in names) >= 2, names
    with sqlite3.connect(tmp_path / "db.sqlite3") as db:
        states = dict(db.execute("SELECT number, state FROM trials WHERE participant = 'P01'").fetchall())
    assert states == {0: "completed", 1: "completed"}
