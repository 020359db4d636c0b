"""Who is alive on the rig: a watch over ``sdc/<rig>/alive/**`` with a set of live nodes.

    monitor = LivelinessMonitor(transport, keys, on_change=lambda role, name, alive: ...)
    monitor.wait_for("hubo", "arm", timeout_s=5.0)   # True once alive/hubo/arm is seen
    ("hubo", "arm") in monitor.alive

With ``report_source`` set (e.g. ``"solver/main"``), lost and found peers are also published as
``peer.lost`` / ``peer.found`` events on the rig's events key.
"""

from __future__ import annotations

import threading
import time
from typing import Callable

from bus.errors import KeyExprError
from bus.keys import RigKeys
from bus.transport import Transport, log, safe_call
from bus.wire.event import Event, EventKind

NodeCallback = Callable[[str, str, bool], None]
"""``on_change(role, name, alive)``."""


class LivelinessMonitor:
    """Tracks the live ``(role, name)`` nodes of a rig; calls ``on_change`` on every change."""

    def __init__(self, transport: Transport, keys: RigKeys, on_change: NodeCallback | None = None, *, report_source: str | None = None) -> None:
        self._transport = transport
        self._keys = keys
        self._on_change = on_change
        self._report_source = report_source
        self._cond = threading.Condition()
        self.alive: set[tuple[str, str]] = set()
        """Nodes alive now (read it under no lock: it is replaced, never mutated in place)."""
        self.last_change_monotonic: dict[tuple[str, str], float] = {}
        """``time.monotonic()`` (s) of each node's last change, for latency measurements."""
        self._sub = transport.watch_liveliness(keys.alive_all, self._changed)

    def _changed(self, key: str, alive: bool) -> None:
        now = time.monotonic()
        try:
            node = self._keys.parse_alive(key)
        except KeyExprError:
            log.warning("bus: ignoring liveliness key %s (not alive/<role>/<name>)", key)
            return
        with self._cond:
            self.alive = (self.alive | {node}) if alive else (self.alive - {node})
            self.last_change_monotonic[node] = now
            self._cond.notify_all()
        if self._on_change is not None:
            safe_call(self._on_change, node[0], node[1], alive)
        if self._report_source is not None and not self._transport.closed:
            kind = EventKind.PEER_FOUND if alive else EventKind.PEER_LOST
            event = Event(kind=kind, source=self._report_source, level="info" if alive else "warning",
                          message=f"{node[0]}/{node[1]} {'is alive' if alive else 'is gone'}",
                          detail={"role": node[0], "name": node[1]})
            try:
                self._transport.publish(self._keys.events, event.to_bytes())
            except Exception:  # closing concurrently
                log.debug("bus: could not report %s", kind, exc_info=True)

    def wait_for(self, role: str, name: str, timeout_s: float, *, alive: bool = True) -> bool:
        """Block until ``(role, name)`` is alive (or gone, with ``alive=False``); False on timeout (s)."""
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while ((role, name) in self.alive) != alive:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._cond.wait(left)
            return True

    def close(self) -> None:
        """Stop watching."""
        self._sub.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()
