"""The console's panels in process (a real viser server, no browser) over a session on a fake clock:
validation errors shown, the countdown spoken, trials listed, E-STOP latching, the questionnaire, export."""

from __future__ import annotations

import io
import zipfile

import pytest

from console import Console, ConsoleConfig
from console.context import guarded
from console.questionnaire_options import UNANSWERED, answer_options
from server import FakeClock, Session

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


def test_questionnaire_after_all_tasks_then_export(console):
    c, session, clock = console
    session.register_participant("P01")
    c.ctx.selected = "P01"
    q = c.questionnaire
    q.refresh()
    assert 'data-state="later"' in q.intro.content and not q.submit.visible
    while session.next_slot("P01") is not None:
        slot = session.next_slot("P01")
        session.start("P01", slot.task, slot.number)
        clock.advance(slot.countdown_s + 1.0)
        session.fail()
    q.refresh()
    assert 'data-state="open"' in q.intro.content and q.submit.visible and len(q.items) == 10
    options = answer_options(7)
    for item, rating in zip(q.items, [5, 6, 4, 4, 5, 6, 6, 5, 2, None]):
        item.value = UNANSWERED if rating is None else options[rating]
    click(q.status, "sdc-questionnaire-error", q._submit)
    assert "item 10" in q.status.content and session.questionnaire("P01") is None  # incomplete: refused, named
    q.items[9].value = options[3]
    click(q.status, "sdc-questionnaire-error", q._submit)
    assert session.questionnaire("P01") == [5, 6, 4, 4, 5, 6, 6, 5, 2, 3]
    q.refresh()
    assert 'data-state="submitted"' in q.intro.content
    click(q.status, "sdc-questionnaire-error", session.submit_questionnaire, "P01", [4] * 10)
    assert "already submitted" in q.status.content

    name, data = c.export.build()
    import datetime

    day = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")
    assert name == f"session_{day}.zip"  # named after the session and its date
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        names = archive.namelist()
    assert f"session_{day}/session.sqlite3" in names and f"session_{day}/summaries/codebook.md" in names and sum(n.endswith(".mcap") for n in names) == 18
    assert any(n.endswith("questionnaire.csv") for n in names)
