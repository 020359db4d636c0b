"""Issue 13 (3)'s must-show in a real browser (Debian's chromium via Playwright): the questionnaire on the
participant's page, filled in with the 1..7 buttons, an incomplete submission refused naming the item, a
complete one stored after the confirm step; the experimenter's page shows progress, not answers.

The console and its participant view run in this process over a session on a fake clock whose
participant has done every trial (ended through the session server: no rig is needed here).
"""

from __future__ import annotations

import pytest

from console import Console, ConsoleConfig
from server import FakeClock, Session
from server.questionnaire import DECLINED

from console_helpers import chromium_missing_reason, free_port, launch_chromium, open_console, press, tab, wait_for_attribute

pytestmark = [pytest.mark.browser, pytest.mark.slow,
              pytest.mark.skipif(chromium_missing_reason() is not None, reason=chromium_missing_reason() or "")]

ANSWERS = [5, 6, 4, 4, 5, 6, 6, 5, 2]


@pytest.fixture()
def console(tmp_path):
    clock = FakeClock()
    session = Session.create(tmp_path / "session", "paper_hri2018", seed=5, practice="none", clock=clock)
    session.register_participant("P01")
    while session.next_slot("P01") is not None:
        slot = session.next_slot("P01")
        session.start("P01", slot.task, slot.number)
        clock.advance(slot.countdown_s + 1.0)
        session.fail("the simulated task failed")
    port = free_port(pair=True)
    c = Console(session, None, ConsoleConfig(port=port, participant_port=port + 1, speech="off")).start()
    c.ctx.selected = "P01"
    yield c, session
    c.close()
    session.close()


def _rating(page, item: int, label: str):
    """The button ``label`` of statement ``item`` (1-based): the rows come in statement order."""
    return page.get_by_role("button", name=label, exact=True).nth(item - 1)


@pytest.mark.timeout(300)
def test_the_participant_fills_the_questionnaire_and_only_a_complete_confirmed_one_is_stored(console):
    c, session = console
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = launch_chromium(playwright)
        try:
            experimenter = open_console(browser, f"http://127.0.0.1:{c.port}")
            tab(experimenter, "Questionnaire")
            press(experimenter.get_by_role("button", name="Show the questionnaire on the participant's screen"))

            viewer = browser.new_page(viewport={"width": 1000, "height": 900})
            viewer.goto(f"http://127.0.0.1:{c.participant_view.port}")
            viewer.wait_for_selector("#sdc-q-item-10", timeout=90_000)
            # Large type; a row of buttons per statement; nothing of the experimenter's panel.
            size = viewer.evaluate("parseFloat(getComputedStyle(document.querySelector('#sdc-q-item-1 > div')).fontSize)")
            assert size >= 24, f"statement font {size}px"
            assert "The robot and I worked fluently together as a team." in viewer.inner_text("#sdc-q-item-1")
            assert viewer.get_by_role("button", name="7", exact=True).count() == 10
            assert viewer.get_by_role("button", name="Prefer not to answer").count() == 10
            assert viewer.locator("select").count() == 0
            body = viewer.inner_text("body")
            for experimenter_only in ("E-STOP", "Register participant", "Export", "Start next trial", "P01"):
                assert experimenter_only not in body, experimenter_only

            for item, rating in enumerate(ANSWERS, start=1):
                press(_rating(viewer, item, str(rating)))
                wait_for_attribute(viewer, f"#sdc-q-item-{item}", "data-answer", str(rating), 15)
            # The experimenter sees progress, never the answers.
            wait_for_attribute(experimenter, "#sdc-questionnaire", "data-answered", "9", 15)
            assert "Your answer" not in experimenter.inner_text("body")

            # Incomplete: refused, naming statement 10; nothing stored.
            press(viewer.get_by_role("button", name="Review my answers"))
            viewer.wait_for_function("document.querySelector('#sdc-q-error').textContent.includes('statement 10')",
                                     timeout=15_000)
            assert session.questionnaire("P01") is None

            press(_rating(viewer, 10, "Prefer not to answer"))
            wait_for_attribute(viewer, "#sdc-q-item-10", "data-answer", DECLINED, 15)
            press(viewer.get_by_role("button", name="Review my answers"))
            viewer.wait_for_selector("#sdc-q-review", timeout=15_000)
            assert "prefer not to answer" in viewer.inner_text("#sdc-q-review")
            assert session.questionnaire("P01") is None  # not final before the confirm step
            press(viewer.get_by_role("button", name="Confirm and submit"))
            viewer.wait_for_selector("#sdc-q-done", timeout=15_000)
            assert session.questionnaire("P01") == ANSWERS + [DECLINED]
            wait_for_attribute(experimenter, "#sdc-questionnaire", "data-state", "submitted", 15)
            text = (session.directory / "summaries" / "questionnaire.csv").read_text().splitlines()
            assert text[1].endswith(",5,6,4,4,5,6,6,5,2,prefer_not_to_answer")
        finally:
            browser.close()
