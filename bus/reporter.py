"""Publishing events from a process, with logging and rate-limited reports of rejected payloads.

    reporter = EventReporter(transport, keys, source="hubo/arm")
    reporter.event(EventKind.HUBO_HOLD, "watchdog: no command for 0.12 s", level="warning", reason="WATCHDOG")
    reporter.rejected(keys.robot_command, "JointCommand.q must be finite ...")   # logged every time,
                                                                                 # published <= 2/s per key
"""

from __future__ import annotations

import logging
import threading
import time

from bus.errors import WireError
from bus.keys import RigKeys
from bus.transport import Transport
from bus.wire.event import Event, EventKind

log = logging.getLogger("bus.events")

REJECTION_REPORT_PERIOD_S = 0.5
"""At most one ``payload.rejected`` event per key per this period (s); the others are counted."""

_LEVELS = {"info": logging.INFO, "warning": logging.WARNING, "error": logging.ERROR}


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

    def event(self, kind: str, message: str = "", *, level: str = "info", **detail) -> Event:
        """Log and publish one event; returns it."""
        event = Event(kind=kind, source=self.source, level=level, message=message[:1024], detail=detail)
        log.log(_LEVELS[level], "%s %s: %s %s", self.source, kind, message, detail or "")
        try:
            self.transport.publish(self.keys.events, event.to_bytes())
        except Exception as exc:  # noqa: BLE001 - reporting must never take the process down
            log.debug("could not publish event %s: %s", kind, exc)
        return event

    def decode(self, key: str, payload: bytes, wire_type):
        """``wire_type.from_bytes(payload)``, or None after reporting the payload on ``key`` as rejected."""
        try:
            return wire_type.from_bytes(payload)
        except WireError as exc:
            self.rejected(key, str(exc))
            return None

    def rejected(self, key: str, reason: str) -> None:
        """A payload on ``key`` was rejected for ``reason``: always logged, published rate-limited."""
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
        log.warning("%s rejected a payload on %s: %s", self.source, key, reason)
        if due:
            self.event(EventKind.PAYLOAD_REJECTED, f"rejected a payload on {key}: {reason}", level="warning",
                       key=key, reason=reason[:512], count=count)
