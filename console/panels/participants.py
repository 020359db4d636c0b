"""Register a participant (pseudonymous ID, validated by the server) or pick one; their condition and task order."""

from __future__ import annotations

import html

from console.context import ConsoleContext, error_html, guarded

NONE = "(none registered)"


class ParticipantPanel:
    """The participant folder: register, pick, and what the randomization gave them."""

    def __init__(self, gui, ctx: ConsoleContext) -> None:
        self.ctx = ctx
        session = ctx.session
        self.new_id = gui.add_text("New participant ID", initial_value="",
                                   hint="pseudonym: 1-4 capital letters then 1-4 digits, e.g. P07 (never a name)")
        self.register = gui.add_button("Register participant", icon="user-plus")
        self.status = gui.add_html(error_html(None, "sdc-participant-error"))
        ids = [p.id for p in session.participants()]
        self.pick = gui.add_dropdown("Participant", ids or [NONE], initial_value=(ids[-1] if ids else NONE))
        self.info = gui.add_html("")
        if ids:
            ctx.selected = ids[-1]
        self._shown_info = None
        self.register.on_click(lambda event: guarded(self.status, "sdc-participant-error", self._register))
        self.pick.on_update(lambda event: self._picked())
        self.refresh()

    def _register(self) -> None:
        participant = self.ctx.session.register_participant(self.new_id.value.strip())
        self.new_id.value = ""
        self._sync_options(select=participant.id)

    def _picked(self) -> None:
        value = self.pick.value
        if value != NONE and value != self.ctx.selected:
            with self.ctx.lock:
                self.ctx.selected = value
        self.refresh()

    def _sync_options(self, select: str | None = None) -> None:
        ids = [p.id for p in self.ctx.session.participants()]
        options = ids or [NONE]
        if tuple(self.pick.options) != tuple(options):
            self.pick.options = options
        if select is not None:
            with self.ctx.lock:
                self.ctx.selected = select
            self.pick.value = select
        self.refresh()

    def refresh(self) -> None:
        """Redraw the participant's summary (sent only when it changed)."""
        content = self._info_html()
        if content != self._shown_info:
            self._shown_info = content
            self.info.content = content

    def _info_html(self) -> str:
        session, pid = self.ctx.session, self.ctx.selected
        sizes = session.group_sizes()
        groups = ", ".join(f"{c} {n}" for c, n in sizes.items())
        if pid is None:
            return f'<div id="sdc-participant-info" data-condition="">No participant yet. Groups: {html.escape(groups)}</div>'
        p = session.participant(pid)
        condition = session.study.model.conditions[p.condition]
        tasks = [session.study.task(t).title for t in p.task_order]
        slot = session.next_slot(pid)
        next_text = "all tasks done: questionnaire" if slot is None else slot.label
        practice_s = session.study.model.practice_max_s
        practice = {"per_task": "before each task", "once": "before the first task", "none": "none in this session"}[session.practice]
        if session.practice != "none":
            practice += f": direct mimicry, up to {practice_s / 60:g} min; Stop ends it"
        rows = [
            ("Participant", p.id + ("" if p.status == "active" else f" ({p.status})")),
            ("Condition", condition_text(condition.title, p.condition)),
            ("Block", f"{p.block + 1}, position {p.block_position + 1}"),
            ("Task order", " → ".join(tasks)),
            ("Next", next_text),
            ("Practice", practice),
            ("Groups", groups),
        ]
        body = "".join(f"<tr><td style='color:#868e96;padding-right:8px'>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>"
                       for k, v in rows)
        return (f'<table id="sdc-participant-info" data-participant="{html.escape(p.id)}" '
                f'data-condition="{html.escape(p.condition)}" data-next="{html.escape(next_text)}" '
                f'style="font-size:0.9em">{body}</table>')


def condition_text(title: str, name: str) -> str:
    """``title (name)``, without repeating the name when the title already ends with it in brackets
    (``Underhelping (direct mimicry)`` + ``direct`` -> ``Underhelping (direct mimicry)``)."""
    t = title.strip()
    if t.endswith(")") and name.lower() in t[t.rfind("(") + 1:].lower():
        return t
    return f"{t} ({name})"
