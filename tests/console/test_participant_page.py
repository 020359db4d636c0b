"""Issue 14: the participant's page (human task names, the speech hint only with browser speech, the
readout over viser's panel) and the condition's name without doubled brackets."""

from __future__ import annotations

from console import Console, ConsoleConfig
from console.display_text import Display
from console.panels.participants import condition_text
from console.participant_view import HINT, ParticipantView
from server import FakeClock, Session

from console_helpers import free_port


def test_the_speech_hint_shows_only_when_the_browser_speaks_and_the_readout_covers_the_panel():
    view = ParticipantView("127.0.0.1", free_port(), speech_hint=False)
    try:
        assert HINT not in view._html.content
        assert "z-index:2147483647" in view._html.content  # over viser's panel title and settings icon
        view.set_speech_hint(True)
        assert HINT in view._html.content
        view.show(Display("countdown", "3", "Trial 1: Toy on peg", 1))
        assert HINT in view._html.content and "Trial 1: Toy on peg" in view._html.content
    finally:
        view.close()


def test_the_participant_reads_the_task_s_human_name(tmp_path):
    clock = FakeClock()
    session = Session.create(tmp_path / "session", "paper_hri2018", seed=5, practice="per_task", clock=clock)
    console = Console(session, None, ConsoleConfig(port=free_port(), participant_port=0, speech="off"))
    try:
        session.register_participant("P01")
        info = session.start("P01")
        shown = console._participant_display(console.current_display())
        assert shown.caption == f"Practice: {session.study.task(info.task).title}"
        assert info.task not in shown.caption  # "toy_on_peg" is the experimenter's name
        assert shown.big == console.current_display().big
    finally:
        console.close()
        session.close()


def test_condition_names_are_not_bracketed_twice():
    assert condition_text("Underhelping (direct mimicry)", "direct") == "Underhelping (direct mimicry)"
    assert condition_text("Shared Dynamic Curves", "sdc") == "Shared Dynamic Curves (sdc)"
