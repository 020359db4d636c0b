"""Kill -9 the console process (session server inside) mid-trial, restart ``sdc demo`` on the same data
directory: the session is at the same trial (offered again), and the partial MCAP log reads back."""

from __future__ import annotations

import pytest

from server import read_trial_log

from console_helpers import (skip_without_chromium, DemoProcess, button, press, field, launch_chromium, open_console, tab,
                             wait_for_attribute)

pytestmark = [pytest.mark.browser, pytest.mark.integration, pytest.mark.slow, skip_without_chromium]


def test_kill9_mid_trial_resumes_at_the_same_trial(tmp_path):
    from playwright.sync_api import sync_playwright

    data = tmp_path / "crash-session"
    with sync_playwright() as playwright:
        browser = launch_chromium(playwright)
        try:
            with DemoProcess(data, "--session-seed", "5", "--practice", "none", "--participant-port", "0") as demo:
                demo.wait_ready()
                page = open_console(browser, demo.url)
                field(page, "New participant ID").fill("P02")
                press(button(page, "Register participant"))
                wait_for_attribute(page, "#sdc-participant-info", "data-participant", "P02", 10)
                tab(page, "Trial")
                press(page.get_by_role("button", name="Start trial 1 of"))
                wait_for_attribute(page, "#sdc-console-display", "data-phase", "running", 40)
                task = page.locator("#sdc-trial-list tr[data-number='1']").first.get_attribute("data-task")
                page.wait_for_timeout(2500)  # the recorder flushes at least every second
                demo.kill9()
                port = demo.port

            log_path = data / "trials" / "P02" / task / "01_trial_a1.mcap"
            log = read_trial_log(log_path)
            topics = log.topics()
            assert any(t.endswith("robot/state") for t in topics), topics
            assert any(m.data.get("kind") == "trial.start" for m in log.messages if m.topic.endswith("events")) or \
                len(log.messages) > 50, f"{len(log.messages)} messages on {sorted(topics)}"

            # The same console port: the experimenter's page, still open, reconnects by itself.
            with DemoProcess(data, "--participant-port", "0", port=port) as demo:
                demo.wait_ready()
                assert any("interrupted" in line for line in demo.lines), demo.lines[-20:]
                wait_for_attribute(page, "#sdc-participant-info", "data-next", f"trial 1 of {task}", 60)
                tab(page, "Trial")
                row = f"#sdc-trial-list tr[data-task='{task}'][data-number='1']"
                assert wait_for_attribute(page, row, "data-state", "interrupted", 20) == "interrupted"
                start = page.get_by_role("button", name=f"Start trial 1 of {task}")
                start.wait_for(timeout=10_000)
                assert start.is_enabled()
        finally:
            browser.close()
