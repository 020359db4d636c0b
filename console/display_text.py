"""What the countdown and the clock read, as plain text (shared by the console and the participant view)."""

from __future__ import annotations

import html
import math
from dataclasses import dataclass


def clock_text(seconds: float | None) -> str:
    """``m:ss.s`` for a time in s (``-:--.-`` for None or a non-finite value)."""
    if seconds is None or not math.isfinite(seconds) or seconds < 0:
        return "-:--.-"
    minutes, rest = divmod(float(seconds), 60.0)
    return f"{int(minutes)}:{rest:04.1f}"


def countdown_number(remaining_s: float) -> int:
    """The number shown during a countdown: 5, 4, ... 1 (ceil of the remaining seconds, at least 1)."""
    return max(1, int(math.ceil(remaining_s - 1e-9)))


@dataclass(frozen=True)
class Display:
    """The big readout: ``phase`` (idle, countdown, running, ended), the big text and a caption."""

    phase: str
    big: str
    caption: str = ""
    trial_id: int | None = None
    """The trial it is about (None when idle)."""

    def html(self, *, size: str, element_id: str, fullscreen: bool = False, footnote: str = "") -> str:
        """The readout as HTML: ``size`` is a CSS font size (e.g. ``64px``, ``28vh``); ``fullscreen`` centres it
        over the whole window (the participant view), covering viser's panel too (clicks pass through);
        ``footnote``: a small line at the bottom."""
        colors = {"countdown": "#e8590c", "running": "#2b8a3e", "ended": "#1c7ed6", "idle": "#868e96"}
        color = colors.get(self.phase, "#868e96")
        box = ("position:fixed;inset:0;display:flex;flex-direction:column;align-items:center;justify-content:center;"
               "background:#fff;z-index:2147483647;pointer-events:none;") if fullscreen else "padding:8px 0;"
        return (
            f'<div id="{element_id}" data-phase="{html.escape(self.phase)}" style="{box}text-align:center;'
            f'font-family:system-ui,sans-serif;">'
            f'<div class="sdc-big" style="font-size:{size};font-weight:700;line-height:1.05;color:{color};'
            f'font-variant-numeric:tabular-nums;">{html.escape(self.big)}</div>'
            f'<div class="sdc-caption" style="font-size:max(14px, calc({size} / 5));color:#495057;">'
            f"{html.escape(self.caption)}</div>"
            + (f'<div class="sdc-footnote" style="position:absolute;bottom:16px;font-size:14px;color:#868e96;">'
               f"{html.escape(footnote)}</div>" if footnote else "")
            + "</div>"
        )
