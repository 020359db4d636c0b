"""The selected participant's sequence: every slot with its attempts and their status."""

from __future__ import annotations

import html

from server import DONE, TrialState

from console.context import ConsoleContext
from console.display_text import clock_text

STATE_COLORS = {
    TrialState.COMPLETED: "#2b8a3e", TrialState.TIMED_OUT: "#2b8a3e", TrialState.FAILED: "#a61e4d", TrialState.RUNNING: "#e8590c",
    TrialState.COUNTDOWN: "#e8590c", TrialState.ABORTED: "#868e96", TrialState.ESTOPPED: "#c92a2a",
    TrialState.INTERRUPTED: "#c92a2a",
}


class TrialListPanel:
    """An HTML table (``#sdc-trial-list``; each row carries ``data-task``, ``data-number``, ``data-state``)."""

    def __init__(self, gui, ctx: ConsoleContext) -> None:
        self.ctx = ctx
        self.table = gui.add_html("")
        self._shown = None

    def refresh(self) -> None:
        content = self._html()
        if content != self._shown:
            self._shown = content
            self.table.content = content

    def _html(self) -> str:
        session, pid = self.ctx.session, self.ctx.selected
        if pid is None:
            return '<div id="sdc-trial-list">No participant selected.</div>'
        attempts: dict[tuple[str, int], list] = {}
        for t in session.trials(pid):
            attempts.setdefault((t.task, t.number), []).append(t)
        rows = []
        for slot in session.plan(pid):
            tries = attempts.get((slot.task, slot.number), [])
            last = tries[-1] if tries else None
            state = "todo" if last is None else last.state.value
            color = "#adb5bd" if last is None else STATE_COLORS.get(last.state, "#495057")
            done = last is not None and last.state in DONE
            if last is None:
                result = ""
            elif slot.kind == "practice":
                result = clock_text(last.elapsed_s)
            else:
                result = f"{clock_text(last.elapsed_s)} · {last.segments_completed}/{last.segments_total} seg"
                if session.study.task(slot.task).edge_band is not None:
                    result += f" · {last.edge_hits} hits"
            setting = slot.controller + "".join(f" {k}={v:g}" for k, v in slot.parameters.items())
            mark = "✔" if done else ("▶" if last is not None and last.state.value in ("countdown", "running") else "")
            rows.append(
                f'<tr data-task="{html.escape(slot.task)}" data-number="{slot.number}" data-state="{html.escape(state)}" '
                f'data-attempts="{len(tries)}">'
                f"<td>{mark}</td><td>{html.escape(slot.task)}</td><td>{'P' if slot.kind == 'practice' else slot.number}</td>"
                f"<td>{html.escape(setting)}</td><td style='color:{color}'>{html.escape(state)}"
                f"{f' ×{len(tries)}' if len(tries) > 1 else ''}</td><td>{html.escape(result)}</td></tr>"
            )
        head = "<tr><th></th><th>task</th><th>#</th><th>controller</th><th>status</th><th>result</th></tr>"
        return (f'<table id="sdc-trial-list" data-participant="{html.escape(pid)}" style="font-size:0.8em;width:100%">'
                f"{head}{''.join(rows)}</table>")
