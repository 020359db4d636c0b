"""Clock offsets and link latency between rig processes, by a ping exchange on the bus.

    responder = ClockResponder(transport, keys, "hubo/arm")     # every rig process answers pings
    probe = ClockProbe(transport, keys, "hubo/arm").start()     # pings every period_s
    probe.offset("mocap/hand")   # PeerClock(offset_s, uncertainty_s, rtt_s, age_s) or None

Why not Zenoh's timestamps: a peer only stamps samples when ``timestamping`` is on, and its hybrid
logical clock moves itself forward on samples from a clock ahead of it, so it measures no offset. A
ping measures it directly: the asker sends ``t1`` (its epoch clock) on ``clock/ping``; each responder
answers on ``clock/pong`` with its own epoch clock ``t2``; the asker notes ``t3`` on arrival. Then
``offset = t2 - (t1 + t3) / 2`` (the responder's clock minus the asker's, s) and the true offset lies
within ``rtt / 2`` of it (``rtt = t3 - t1``). The kept estimate per responder is the one with the
smallest round trip among the last :data:`KEEP` pings (queueing only ever adds to a round trip).
"""

from __future__ import annotations

import collections
import itertools
import json
import os
import socket
import threading
import time
from dataclasses import dataclass

from bus.clock import now_ns
from bus.keys import RigKeys
from bus.transport import Transport, log

KEEP = 10
"""Pings kept per responder; the estimate is the one with the smallest round trip among them."""
PONG_DELIVERY = {"reliable": False, "express": True, "priority": "interactive_high"}


@dataclass(frozen=True)
class PeerClock:
    """What one responder's clock looks like from here."""

    offset_s: float
    """Its epoch clock minus ours (s), at the best recent ping."""
    uncertainty_s: float
    """Half that ping's round trip (s): the true offset lies within ``offset_s +- uncertainty_s``."""
    rtt_s: float
    """Smallest recent round trip (s): twice the link latency, plus both processes' reaction time."""
    age_s: float
    """Time since the last answer (s)."""
    host: str = ""
    """The responder's host name (as it reports it)."""
    pid: int = 0
    """The responder's process id on its host."""


class ClockResponder:
    """Answers ``clock/ping`` with this process's epoch clock, as ``source`` (``<role>/<name>``)."""

    def __init__(self, transport: Transport, keys: RigKeys, source: str, *, clock_ns=now_ns) -> None:
        self.source = source
        self._clock_ns = clock_ns
        self._where = {"host": socket.gethostname()[:128], "pid": os.getpid()}
        self._pub = transport.declare_publisher(keys.clock_pong, **PONG_DELIVERY)
        self._sub = transport.subscribe(keys.clock_ping, self._on_ping)

    def _on_ping(self, key: str, payload: bytes) -> None:
        t2 = self._clock_ns()
        try:
            ping = json.loads(payload)
            reply = {"asker": str(ping["asker"])[:128], "id": int(ping["id"]), "t1": int(ping["t1"]), "t2": t2,
                     "responder": self.source, **self._where}
        except (ValueError, KeyError, TypeError):
            return
        try:
            self._pub.put(json.dumps(reply).encode())
        except Exception:  # noqa: BLE001 - closing
            pass

    def close(self) -> None:
        self._sub.close()
        self._pub.close()


class ClockProbe:
    """Pings every ``period_s`` (s) as ``asker`` and keeps each responder's :class:`PeerClock`."""

    def __init__(self, transport: Transport, keys: RigKeys, asker: str, *, period_s: float = 1.0, clock_ns=now_ns) -> None:
        self.asker = asker
        self.period_s = period_s
        self._transport = transport
        self._keys = keys
        self._clock_ns = clock_ns
        self._ids = itertools.count(1)
        self._lock = threading.Lock()
        self._samples: dict[str, collections.deque] = {}
        self._last: dict[str, float] = {}
        self._where: dict[str, tuple[str, int]] = {}
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._sub = transport.subscribe(keys.clock_pong, self._on_pong)

    def start(self) -> "ClockProbe":
        self._thread = threading.Thread(target=self._run, name="clock-probe", daemon=True)
        self._thread.start()
        return self

    def ping(self) -> None:
        """Send one ping now."""
        payload = json.dumps({"asker": self.asker, "id": next(self._ids), "t1": self._clock_ns()}).encode()
        try:
            self._transport.publish(self._keys.clock_ping, payload, reliable=False)
        except Exception:  # noqa: BLE001 - closing
            log.debug("clock ping failed", exc_info=True)

    def _run(self) -> None:
        while not self._stop.is_set():
            self.ping()
            self._stop.wait(self.period_s)

    def _on_pong(self, key: str, payload: bytes) -> None:
        t3 = self._clock_ns()
        try:
            pong = json.loads(payload)
            if pong["asker"] != self.asker:
                return
            t1, t2, who = int(pong["t1"]), int(pong["t2"]), str(pong["responder"])[:128]
            where = (str(pong.get("host", ""))[:128], int(pong.get("pid", 0)))
        except (ValueError, KeyError, TypeError):
            return
        rtt = t3 - t1
        if rtt < 0:
            return
        with self._lock:
            self._samples.setdefault(who, collections.deque(maxlen=KEEP)).append((rtt, t2 - (t1 + t3) / 2))
            self._last[who] = time.monotonic()
            self._where[who] = where

    def offset(self, responder: str) -> PeerClock | None:
        """The responder's clock as seen from here (None before its first answer)."""
        with self._lock:
            samples = list(self._samples.get(responder, ()))
            last = self._last.get(responder)
            host, pid = self._where.get(responder, ("", 0))
        if not samples:
            return None
        rtt, offset = min(samples)
        return PeerClock(offset_s=offset / 1e9, uncertainty_s=rtt / 2e9, rtt_s=rtt / 1e9, age_s=time.monotonic() - last,
                         host=host, pid=pid)

    def responders(self) -> list[str]:
        """Every responder heard from so far."""
        with self._lock:
            return sorted(self._samples)

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2.0)
        self._sub.close()
