"""The questionnaire after the three tasks, answered on the participant's screen (issue 13).

- The experimenter's panel (:class:`QuestionnairePanel`) puts the questionnaire on the participant's
  screen for the selected participant once every trial is done, and shows its *progress* (items
  answered, at the confirm step, submitted), never the answers.
- The participant's page (:class:`ParticipantQuestionnaire`, on the participant view's own viser server)
  shows each statement in large type with a row of buttons 1..points and "Prefer not to answer"; the
  answer given is shown under the statement. "Review my answers" refuses an incomplete set naming the
  items; otherwise it lists the answers for a last look, and only "Confirm and submit" stores them
  (final: answers never change). Nothing of the experimenter's panel is on that page.
"""

from __future__ import annotations

import html
import threading
from typing import Callable

from server.errors import QuestionnaireError
from server.questionnaire import DECLINED, QuestionnaireDraft
from studies.schema import QuestionnaireModel

from console.context import ConsoleContext, error_html, guarded

STATUS_ID = "sdc-questionnaire-error"
PARTICIPANT_ERROR_ID = "sdc-q-error"
DECLINE_LABEL = "Prefer not to answer"
STATEMENT_SIZE = "1.7rem"
"""CSS font size of a statement on the participant's screen."""


def _answer_text(value, points: int) -> str:
    if value is None:
        return "not answered yet"
    if value == DECLINED:
        return "prefer not to answer"
    suffix = " (strongly disagree)" if value == 1 else (" (strongly agree)" if value == points else "")
    return f"{value}{suffix}"


class ParticipantQuestionnaire:
    """The questionnaire on the participant's page (hidden until :meth:`open`)."""

    def __init__(self, gui, model: QuestionnaireModel, on_confirmed: Callable[[QuestionnaireDraft], None],
                 on_visible: Callable[[bool], None] = lambda shown: None) -> None:
        self.model = model
        self.on_confirmed = on_confirmed
        self.on_visible = on_visible
        self.draft: QuestionnaireDraft | None = None
        self._lock = threading.Lock()
        points = model.points
        self.options = [str(k) for k in range(1, points + 1)] + [DECLINE_LABEL]
        self.intro = gui.add_html(
            f'<div id="sdc-q-intro" style="font-size:1.3rem;line-height:1.4;padding:6px 0;">How much do you agree? '
            f"1 = strongly disagree, {points} = strongly agree.</div>", visible=False)
        self.statements = []
        self.rows = []
        for i, item in enumerate(model.items, start=1):
            self.statements.append(gui.add_html(self._statement(i, None), visible=False))
            row = gui.add_button_group(f"{i}", self.options, visible=False)
            row.on_click(lambda event, i=i: self._answer(i, event.target.value))
            self.rows.append(row)
        self.review_button = gui.add_button("Review my answers", color="blue", visible=False)
        self.review_button.on_click(lambda event: self._review())
        self.review = gui.add_html("", visible=False)
        self.confirm_button = gui.add_button("Confirm and submit", color="green", visible=False)
        self.confirm_button.on_click(lambda event: self._confirm())
        self.change_button = gui.add_button("Change my answers", visible=False)
        self.change_button.on_click(lambda event: self._back())
        self.error = gui.add_html(error_html(None, PARTICIPANT_ERROR_ID), visible=False)
        self.done = gui.add_html('<div id="sdc-q-done" style="font-size:2rem;padding:1em 0;">Thank you! Your answers '
                                 "are saved.</div>", visible=False)

    def _statement(self, i: int, value) -> str:
        text = self.model.items[i - 1].text
        answered = "" if value is None else (DECLINED if value == DECLINED else str(value))
        return (f'<div id="sdc-q-item-{i}" data-answer="{html.escape(answered)}" style="padding:14px 0 2px;">'
                f'<div style="font-size:{STATEMENT_SIZE};line-height:1.3;font-weight:600;">{i}. {html.escape(text)}</div>'
                f'<div style="font-size:1.1rem;color:#495057;">Your answer: {html.escape(_answer_text(value, self.model.points))}'
                "</div></div>")

    # -- shown / hidden ------------------------------------------------------------------------------------
    @property
    def showing(self) -> bool:
        return self.draft is not None

    def open(self, draft: QuestionnaireDraft) -> None:
        """Show a fresh questionnaire for ``draft``'s participant."""
        with self._lock:
            self.draft = draft
            for i, s in enumerate(self.statements, start=1):
                s.content = self._statement(i, None)
            self._show_form(True)
            self.done.visible = False
            self.error.content = error_html(None, PARTICIPANT_ERROR_ID)
        self.on_visible(True)

    def close(self, *, thanks: bool = False) -> None:
        with self._lock:
            self.draft = None
            self._show_form(False)
            self._show_review(False)
            self.done.visible = thanks
        self.on_visible(False)

    def _show_form(self, shown: bool) -> None:
        for element in (self.intro, *self.statements, *self.rows, self.review_button, self.error):
            element.visible = shown

    def _show_review(self, shown: bool) -> None:
        for element in (self.review, self.confirm_button, self.change_button):
            element.visible = shown

    # -- the participant's clicks ------------------------------------------------------------------------
    def _answer(self, i: int, option: str) -> None:
        draft = self.draft
        if draft is None:
            return
        value = DECLINED if option == DECLINE_LABEL else int(option)
        draft.set(i, value)
        self.statements[i - 1].content = self._statement(i, value)
        self._show_review(False)
        self.review_button.visible = True
        self.error.content = error_html(None, PARTICIPANT_ERROR_ID)

    def _review(self) -> None:
        draft = self.draft
        if draft is None:
            return
        try:
            values = draft.review()
        except QuestionnaireError as exc:
            missing = draft.unanswered()
            self.error.content = error_html(
                f"Please answer {'statement' if len(missing) == 1 else 'statements'} "
                f"{', '.join(str(k) for k in missing)} (or choose '{DECLINE_LABEL}'). {exc}", PARTICIPANT_ERROR_ID)
            return
        rows = "".join(f"<li>{html.escape(item.text)} <b>{html.escape(_answer_text(v, self.model.points))}</b></li>"
                       for item, v in zip(self.model.items, values))
        self.review.content = (f'<div id="sdc-q-review" style="font-size:1.2rem;line-height:1.5;">'
                               f"<p><b>Your answers.</b> Once you confirm, they are final.</p><ol>{rows}</ol></div>")
        self.error.content = error_html(None, PARTICIPANT_ERROR_ID)
        self.review_button.visible = False
        self._show_review(True)

    def _back(self) -> None:
        if self.draft is not None:
            self.draft.back()
        self._show_review(False)
        self.review_button.visible = True

    def _confirm(self) -> None:
        draft = self.draft
        if draft is None:
            return
        try:
            self.on_confirmed(draft)
        except QuestionnaireError as exc:
            self.error.content = error_html(str(exc), PARTICIPANT_ERROR_ID)
            return
        self.close(thanks=True)


class QuestionnairePanel:
    """The experimenter's side: put the questionnaire on the participant's screen, follow its progress."""

    def __init__(self, gui, ctx: ConsoleContext, participant_gui=None,
                 on_participant_screen: Callable[[bool], None] = lambda shown: None) -> None:
        self.ctx = ctx
        model = ctx.session.study.model.questionnaire
        self.model = model
        self.intro = gui.add_html("")
        self.show_button = gui.add_button("Show the questionnaire on the participant's screen", color="blue", visible=False)
        self.hide_button = gui.add_button("Take it off the participant's screen", visible=False,
                                          hint="nothing is stored until the participant confirms")
        self.status = gui.add_html(error_html(None, STATUS_ID))
        self.show_button.on_click(lambda event: guarded(self.status, STATUS_ID, self.open_for_selected))
        self.hide_button.on_click(lambda event: guarded(self.status, STATUS_ID, self.take_off))
        self.participant: ParticipantQuestionnaire | None = None
        if model is not None and participant_gui is not None:
            self.participant = ParticipantQuestionnaire(participant_gui, model, self._store, on_participant_screen)
        self._shown = None
        self._thanked: str | None = None

    def open_for_selected(self) -> QuestionnaireDraft:
        session, pid = self.ctx.session, self.ctx.selected
        if self.model is None:
            raise QuestionnaireError("this study has no questionnaire")
        if self.participant is None:
            raise QuestionnaireError("there is no participant view (the console runs with --participant-port 0)")
        if pid is None:
            raise QuestionnaireError("pick a participant first")
        if session.questionnaire(pid) is not None:
            raise QuestionnaireError(f"{pid} has already submitted the questionnaire; answers never change")
        p = session.participant(pid)
        if p.status == "active" and not session.is_finished(pid):
            raise QuestionnaireError(f"the questionnaire comes after the tasks: {pid} still has {session.next_slot(pid).label}")
        draft = QuestionnaireDraft(self.model, pid)
        self.participant.open(draft)
        self.refresh()
        return draft

    def take_off(self) -> None:
        if self.participant is not None:
            self.participant.close()
        self.refresh()

    def _store(self, draft: QuestionnaireDraft) -> None:
        self.ctx.session.submit_questionnaire(draft.participant, draft.confirmed())
        self._thanked = draft.participant

    def refresh(self) -> None:
        session, pid = self.ctx.session, self.ctx.selected
        draft = self.participant.draft if self.participant is not None else None
        if self.participant is not None and self._thanked is not None and (pid != self._thanked or session.active_trial):
            self.participant.done.visible = False  # the thanks go with the participant they were for
            self._thanked = None
        answered = total = 0
        if self.model is None:
            state = ("none", "This study has no questionnaire.")
        elif draft is not None:
            answered, total, reviewing = draft.progress()
            step = "at the confirm step" if reviewing else "answering"
            state = ("answering", f"{draft.participant} is {step} on the participant's screen: {answered} of {total} "
                                  "items answered (answers are not shown here).")
        elif pid is None:
            state = ("none", "Pick a participant.")
        elif session.questionnaire(pid) is not None:
            state = ("submitted", f"{pid} has submitted the questionnaire (stored; answers never change).")
        elif session.participant(pid).status == "active" and not session.is_finished(pid):
            state = ("later", f"The questionnaire comes after {pid}'s three tasks.")
        elif self.participant is None:
            state = ("open", "No participant view is running: start the console with a participant port.")
        else:
            state = ("open", f"{pid} has done every task: show the questionnaire on the participant's screen.")
        key = (state, answered, total)
        if key == self._shown:
            return
        self._shown = key
        self.intro.content = (f'<div id="sdc-questionnaire" data-state="{state[0]}" data-answered="{answered}" '
                              f'data-total="{total}" style="font-size:0.9em">{html.escape(state[1])}</div>')
        self.show_button.visible = state[0] == "open" and self.participant is not None
        self.hide_button.visible = state[0] == "answering"
