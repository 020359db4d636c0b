"""Publishing events from a process, with logging and rate-limited reports of rejected payloads.

    reporter = EventReporter(transport, keys, source="hubo/arm")
    reporter.event(EventKind.HUBO_HOLD, "watchdog: no command for 0.12 s", level="warning", reason="WATCHDOG")
    reporter.rejected(keys.robot_command, "JointCommand.q must be finite ...")   # logged and published
                                                                                 # rate-limited, counted
"""

from __future__ import annotations

import logging
import re
import threading
import time

from bus.errors import WireError
from bus.keys import RigKeys
from bus.rate_limited_log import RateLimitedLog
from bus.transport import Transport
from bus.wire.event import Event, EventKind

log = logging.getLogger("bus.events")

REJECTION_REPORT_PERIOD_S = 0.5
"""At most one ``payload.rejected`` event per key per this period (s); the others are counted."""

_LEVELS = {"info": logging.INFO, "warning": logging.WARNING, "error": logging.ERROR}

MAX_REASONS_LOGGED_PER_KEY = 16
"""Distinct rejection reasons per key that each get their first line; further ones share one topic."""
_QUOTED = re.compile(r"'[^']*'|\"[^\"]*\"")


_SEQ_LOCK = threading.Lock()
_SEQ: dict[str, int] = {}
"""The last :attr:`Event.seq` per source in this process: every reporter of one source shares the count."""


def next_seq(source: str) -> int:
    """The next event number of ``source`` in this process (1 first)."""
    with _SEQ_LOCK:
        _SEQ[source] = _SEQ.get(source, 0) + 1
        return _SEQ[source]


class EventReporter:
    """Logs and publishes :class:`bus.wire.Event` on ``keys.events`` as ``source`` (``<role>/<name>``).

    Publishing never raises: an event that cannot be sent (e.g. during shutdown) is only logged.
    """

    def __init__(self, transport: Transport, keys: RigKeys, source: str, *, clock=time.monotonic) -> None:
        self.transport = transport
        self.keys = keys
        self.source = source
        self._clock = clock
        self._lock = threading.Lock()
        self._last_report: dict[str, float] = {}
        self._pending: dict[str, int] = {}
        self.rejections: dict[str, int] = {}
        """Rejected payloads per key since start."""
        self.quiet = RateLimitedLog(log, clock=clock)
        """Rejections are logged through this: the first of each reason per key, then a summary at most every 10 s."""
        self._reasons: dict[str, set[str]] = {}

    def event(self, kind: str, message: str = "", *, level: str = "info", **detail) -> Event:
        """Log and publish one event; returns it."""
        event = Event(kind=kind, source=self.source, level=level, message=message[:1024], detail=detail, seq=next_seq(self.source))
        log.log(_LEVELS[level], "%s %s: %s %s", self.source, kind, message, detail or "")
        return self._publish(event)

    def _publish(self, event: Event) -> Event:
        try:
            self.transport.publish(self.keys.events, event.to_bytes())
        except Exception as exc:  # noqa: BLE001 - reporting must never take the process down
            log.debug("could not publish event %s: %s", event.kind, exc)
        return event

    def _topic(self, key: str, reason: str) -> str:
        """The log topic of a rejection: its key and reason (quoted values left out), at most 16 per key."""
        template = _QUOTED.sub("...", reason)[:120]
        with self._lock:
            seen = self._reasons.setdefault(key, set())
            if template not in seen and len(seen) >= MAX_REASONS_LOGGED_PER_KEY:
                template = "other reasons"
            seen.add(template)
        return f"rejected on {key} ({template})"

    def decode(self, key: str, payload: bytes, wire_type):
        """``wire_type.from_bytes(payload)``, or None after reporting the payload on ``key`` as rejected."""
        try:
            return wire_type.from_bytes(payload)
        except WireError as exc:
            self.rejected(key, str(exc))
            return None

    def rejected(self, key: str, reason: str) -> None:
        """A payload on ``key`` was rejected for ``reason``: counted, logged and published rate-limited."""
        now = self._clock()
        with self._lock:
            self.rejections[key] = self.rejections.get(key, 0) + 1
            count = self._pending.get(key, 0) + 1
            due = now - self._last_report.get(key, -1e9) >= REJECTION_REPORT_PERIOD_S
            if due:
                self._last_report[key] = now
                self._pending[key] = 0
            else:
                self._pending[key] = count
        self.quiet.warning(self._topic(key, reason), "%s rejected a payload on %s: %s", self.source, key, reason)
        if due:  # logged above (rate-limited), so published without a line of its own
            self._publish(Event(kind=EventKind.PAYLOAD_REJECTED, source=self.source, level="warning",
                                message=f"rejected a payload on {key}: {reason}"[:1024],
                                detail={"key": key, "reason": reason[:512], "count": count}, seq=next_seq(self.source)))
