"""What the console's panels share: the session server, the rig link, the speaker, the selection."""

from __future__ import annotations

import html
import logging
import threading
from dataclasses import dataclass, field

from server import ServerError, Session

from console.config import ConsoleConfig
from console.errors import ConsoleError
from console.rig_link import RigLink
from console.speech import Speaker

log = logging.getLogger("console")

EXPECTED_ERRORS = (ServerError, ConsoleError, ValueError)
"""Errors that are the experimenter's to read (shown in the panel), not bugs (those are logged too)."""


@dataclass
class ConsoleContext:
    """Shared state of one console (all panels, all browser tabs of the experimenter)."""

    session: Session
    link: RigLink | None
    speaker: Speaker
    config: ConsoleConfig
    selected: str | None = None
    """The participant the experimenter works with (a registered ID)."""
    preparing: str | None = None
    """What the console is doing before a countdown (e.g. moving the robot), shown instead of the clock."""
    estop_latched: bool = False
    """True after an E-STOP until the experimenter releases it (no trial starts meanwhile)."""
    last_trial_id: int | None = None
    """The trial most recently started from this console (shown after it ends)."""
    lock: threading.RLock = field(default_factory=threading.RLock)


def error_html(message: str | None, element_id: str) -> str:
    """A red line (empty element when ``message`` is None), with a stable id for tests."""
    text = "" if not message else html.escape(message)
    return f'<div id="{element_id}" style="color:#c92a2a;font-size:0.85em;min-height:0.5em;">{text}</div>'


def guarded(status, element_id: str, fn, *args):
    """Clear ``status`` (an HTML handle), run ``fn(*args)``; show an error there and return None on failure."""
    status.content = error_html(None, element_id)
    try:
        return fn(*args)
    except EXPECTED_ERRORS as exc:
        status.content = error_html(str(exc), element_id)
    except Exception as exc:  # noqa: BLE001 - a console button must never take the console down
        log.exception("console action failed")
        status.content = error_html(f"internal error: {exc}", element_id)
    return None
