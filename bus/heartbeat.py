"""Heartbeats: a process that publishes no stream of its own says it is still running, several times a second.

    beat = Heartbeat(transport, keys, "server", "console")     # puts sdc/<rig>/heartbeat/server/console
    watch = HeartbeatWatch(transport, keys)                     # every heartbeat of the rig
    watch.silent_for(("server", "console"))                     # s since the last one, None if never heard
    beat.close(); watch.close()

Why, beside liveliness: a token goes away at once when its process dies (its sockets close), but a
process that hangs (SIGSTOP, a debugger, a frozen VM) keeps its sockets open and is dropped only when
its lease expires (``liveliness.lease_s``, 1 s). The lease cannot be much shorter: it must outlast a
TCP retransmission (Linux's minimum RTO is 200 ms) or one lost segment would drop a healthy link. A
heartbeat every :data:`PERIOD_S` notices a hang within a few periods instead, and its silence is
reversible: the solver pauses the trial while its supervisor is silent and resumes when it is heard
again, so a stalled link costs a short hold, never the trial (issue 11). The Hubo bridge and the mocap
bridge need none: their robot/state and mocap/hand streams already say they run.
"""

from __future__ import annotations

import json
import threading
import time

from bus.errors import KeyExprError
from bus.keys import RigKeys
from bus.transport import Transport, log

PERIOD_S = 0.04
"""Time between two heartbeats (s): 25 Hz, a silence of three periods is noticed in ~0.12 s."""
DELIVERY = {"reliable": False, "express": True, "priority": "interactive_high"}
"""Latest-wins (a heartbeat is superseded by the next; DROP never blocks the beating thread on a dead link)."""


class Heartbeat:
    """Puts ``heartbeat/<role>/<name>`` every ``period_s`` from its own thread, until closed."""

    def __init__(self, transport: Transport, keys: RigKeys, role: str, name: str, *, period_s: float = PERIOD_S) -> None:
        self.key = keys.heartbeat(role, name)
        self.period_s = period_s
        self._pub = transport.declare_publisher(self.key, **DELIVERY)
        self._stop = threading.Event()
        self.seq = 0
        self._thread = threading.Thread(target=self._run, name=f"heartbeat-{role}-{name}", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while True:
            self.seq += 1
            try:
                self._pub.put(json.dumps({"seq": self.seq}).encode())
            except Exception:  # noqa: BLE001 - closing concurrently, or a transport being rebuilt: beat on
                log.debug("bus: heartbeat put failed", exc_info=True)
            if self._stop.wait(self.period_s):
                return

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self._pub.close()


class HeartbeatWatch:
    """When every ``(role, name)`` of the rig was last heard (``time.monotonic()``, s)."""

    def __init__(self, transport: Transport, keys: RigKeys, *, clock=time.monotonic) -> None:
        self._keys = keys
        self._clock = clock
        self.last_heard: dict[tuple[str, str], float] = {}
        self._sub = transport.subscribe(keys.heartbeat_all, self._on_beat)

    def _on_beat(self, key: str, payload: bytes) -> None:
        try:
            node = self._keys.parse_heartbeat(key)
        except KeyExprError:
            return  # not a heartbeat key of this rig: nothing to believe
        self.last_heard = {**self.last_heard, node: self._clock()}  # replaced, never mutated: read without a lock

    def silent_for(self, node: tuple[str, str]) -> float | None:
        """Seconds since ``node``'s last heartbeat; None if it never sent one (it is watched by its lease only)."""
        last = self.last_heard.get(node)
        return None if last is None else self._clock() - last

    def close(self) -> None:
        self._sub.close()
