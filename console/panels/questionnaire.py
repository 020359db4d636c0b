"""The questionnaire after the three tasks: the study's items (the paper's 10, 7-point), one dropdown each."""

from __future__ import annotations

import html

from console.context import ConsoleContext, error_html, guarded
from console.questionnaire_options import UNANSWERED, answer_options, parse_answer

STATUS_ID = "sdc-questionnaire-error"


class QuestionnairePanel:
    """Shown for the selected participant once every trial is done; answers are stored once, never changed."""

    def __init__(self, gui, ctx: ConsoleContext) -> None:
        self.ctx = ctx
        model = ctx.session.study.model.questionnaire
        self.intro = gui.add_html("")
        self.items = []
        self.submit = None
        if model is not None:
            options = answer_options(model.points)
            for i, item in enumerate(model.items, start=1):
                self.items.append(gui.add_dropdown(f"{i}. {item.text}", options, initial_value=UNANSWERED))
            self.submit = gui.add_button("Submit questionnaire", color="blue")
            self.submit.on_click(lambda event: guarded(self.status, STATUS_ID, self._submit))
        self.status = gui.add_html(error_html(None, STATUS_ID))
        self._shown = None

    def answers(self) -> list[int | None]:
        return [parse_answer(d.value) for d in self.items]

    def _submit(self) -> None:
        pid = self.ctx.selected
        if pid is None:
            raise ValueError("pick a participant first")
        self.ctx.session.submit_questionnaire(pid, self.answers())
        for d in self.items:
            d.value = UNANSWERED
        self.refresh()

    def refresh(self) -> None:
        session, pid = self.ctx.session, self.ctx.selected
        if session.study.model.questionnaire is None:
            state = ("none", "This study has no questionnaire.")
        elif pid is None:
            state = ("none", "Pick a participant.")
        elif session.questionnaire(pid) is not None:
            state = ("submitted", f"{pid} has submitted the questionnaire (stored; answers never change).")
        elif not session.is_finished(pid):
            state = ("later", f"The questionnaire comes after {pid}'s three tasks.")
        else:
            state = ("open", f"{pid}: rate each statement (1 = strongly disagree, 7 = strongly agree).")
        if state == self._shown:
            return
        self._shown = state
        self.intro.content = (f'<div id="sdc-questionnaire" data-state="{state[0]}" style="font-size:0.9em">'
                              f"{html.escape(state[1])}</div>")
        for d in self.items:
            d.visible = state[0] == "open"
        if self.submit is not None:
            self.submit.visible = state[0] == "open"
