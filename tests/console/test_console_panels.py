"""The console's panels in process (a real viser server, no browser) over a session on a fake clock:
validation errors shown, the countdown spoken, trials listed, E-STOP latching, the questionnaire, export."""

from __future__ import annotations

import io
import zipfile

import pytest

from console import Console, ConsoleConfig
from console.context import guarded
from console.panels.questionnaire import DECLINE_LABEL
from server import FakeClock, Session
from server.questionnaire import DECLINED

from console_helpers import free_port


class Recorder:
    """A Speaker stand-in that only remembers what it was asked to say."""

    mode = "off"

    def __init__(self):
        self.spoken = []

    def say(self, text):
        self.spoken.append(text)

    def describe(self):
        return "recorder"

    def close(self):
        pass


@pytest.fixture
def console(tmp_path):
    clock = FakeClock()
    session = Session.create(tmp_path / "session", "paper_hri2018", seed=5, practice="none", clock=clock)
    c = Console(session, None, ConsoleConfig(port=free_port(), participant_port=0, speech="off"))
    c.speaker = c.ctx.speaker = Recorder()
    yield c, session, clock
    c.close()
    session.close()


def click(panel_status, element_id, fn, *args):
    """What a button's callback does: run through ``guarded`` (errors land in the status element)."""
    return guarded(panel_status, element_id, fn, *args)


def test_participant_validation_and_assignment(console):
    c, session, _ = console
    panel = c.participants
    for bad in ("John Smith", "p01", "", "P0000000", "<script>", "P01; DROP TABLE"):
        panel.new_id.value = bad
        click(panel.status, "sdc-participant-error", panel._register)
        assert "not allowed" in panel.status.content, bad
    assert session.participants() == []
    panel.new_id.value = "P01"
    click(panel.status, "sdc-participant-error", panel._register)
    assert "not allowed" not in panel.status.content and c.ctx.selected == "P01"
    panel.refresh()
    condition = session.participant("P01").condition
    assert f'data-condition="{condition}"' in panel.info.content
    assert "Task order" in panel.info.content and "none in this session" in panel.info.content
    panel.new_id.value = "P01"
    click(panel.status, "sdc-participant-error", panel._register)
    assert "already registered" in panel.status.content


def test_countdown_spoken_trial_listed_and_estop_latch(console):
    c, session, clock = console
    session.register_participant("P01")
    c.ctx.selected = "P01"
    tc = c.trial_control
    click(tc.status, "sdc-trial-error", tc._start_next)
    assert tc.status.content.endswith("></div>"), tc.status.content
    for _ in range(5):
        c.step_panels()
        clock.advance(1.0)
    c.step_panels()
    assert c.speaker.spoken == ["5", "4", "3", "2", "1", "Go"]
    assert c.current_display().phase == "running"
    click(tc.status, "sdc-trial-error", tc._start_next)
    assert "is running" in tc.status.content
    session.mark_segment()
    clock.advance(2.5)
    assert c.current_display().big == "0:02.5"
    c.step_panels()
    assert tc.stop.disabled and not tc.fail.disabled and not tc.abort.disabled  # a trial: no "End practice"
    click(tc.status, "sdc-trial-error", session.fail, "the block fell")
    c.step_panels()
    c.trial_list.refresh()
    assert 'data-number="1" data-state="failed"' in c.trial_list.table.content
    assert c.current_display().phase == "ended"

    click(c.estop_status, "sdc-estop-status", c._estop)
    assert c.ctx.estop_latched
    c.step_panels()
    assert c.release.visible
    click(tc.status, "sdc-trial-error", tc._start_next)
    assert "E-STOP is latched" in tc.status.content
    click(c.estop_status, "sdc-estop-status", c._release)
    assert not c.ctx.estop_latched
    tc.note.value = "   "
    click(tc.status, "sdc-trial-error", tc._note)
    assert "needs some text" in tc.status.content
    click(tc.status, "sdc-trial-error", session.mark_segment)
    assert "no trial is in progress" in tc.status.content


def test_questionnaire_after_all_tasks_then_export(tmp_path):
    # Issue 13 (3): on the participant's screen; refused when incomplete (naming the item); final after confirm.
    clock = FakeClock()
    session = Session.create(tmp_path / "session", "paper_hri2018", seed=5, practice="none", clock=clock)
    port = free_port(pair=True)
    c = Console(session, None, ConsoleConfig(port=port, participant_port=port + 1, speech="off"))
    try:
        _questionnaire_flow(c, session, clock)
    finally:
        c.close()
        session.close()


def _questionnaire_flow(c, session, clock):
    session.register_participant("P01")
    c.ctx.selected = "P01"
    q = c.questionnaire
    q.refresh()
    assert 'data-state="later"' in q.intro.content and not q.show_button.visible
    click(q.status, "sdc-questionnaire-error", q.open_for_selected)
    assert "comes after the tasks" in q.status.content and not q.participant.showing
    while session.next_slot("P01") is not None:
        slot = session.next_slot("P01")
        session.start("P01", slot.task, slot.number)
        clock.advance(slot.countdown_s + 1.0)
        session.fail()
    q.refresh()
    assert 'data-state="open"' in q.intro.content and q.show_button.visible
    click(q.status, "sdc-questionnaire-error", q.open_for_selected)
    page = q.participant
    assert page.showing and all(row.visible for row in page.rows) and len(page.rows) == 10
    assert page.rows[0].options == ("1", "2", "3", "4", "5", "6", "7", DECLINE_LABEL)  # a row of buttons, not a dropdown
    assert not c.participant_view._html.visible  # the clock steps aside
    for i, rating in enumerate([5, 6, 4, 4, 5, 6, 6, 5, 2], start=1):
        page._answer(i, str(rating))
    q.refresh()
    assert 'data-answered="9" data-total="10"' in q.intro.content and "9 of 10" in q.intro.content
    assert "5, 6, 4" not in q.intro.content and "Your answer" not in q.intro.content  # progress, not answers
    page._review()
    assert "statement 10" in page.error.content and not page.confirm_button.visible
    assert session.questionnaire("P01") is None
    page._answer(10, DECLINE_LABEL)
    page._review()
    assert page.confirm_button.visible and "prefer not to answer" in page.review.content
    assert session.questionnaire("P01") is None  # nothing is final before the confirm step
    page._confirm()
    assert session.questionnaire("P01") == [5, 6, 4, 4, 5, 6, 6, 5, 2, DECLINED]
    assert page.done.visible and not page.showing
    q.refresh()
    assert 'data-state="submitted"' in q.intro.content
    click(q.status, "sdc-questionnaire-error", q.open_for_selected)
    assert "already submitted" in q.status.content

    name, data = c.export.build()
    import datetime

    day = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")
    assert name == f"session_{day}.zip"  # named after the session and its date
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        names = archive.namelist()
    assert f"session_{day}/session.sqlite3" in names and f"session_{day}/summaries/codebook.md" in names and sum(n.endswith(".mcap") for n in names) == 18
    assert any(n.endswith("questionnaire.csv") for n in names)
