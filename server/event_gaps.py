"""Which rig events never arrived: gaps in each sender's event numbers (:attr:`bus.wire.Event.seq`).

    gaps = EventGaps()
    gaps.saw("solver/main", 7, at=12.0)     # on the transport thread, for every event received
    gaps.lost_since(10.0)                   # {"solver/main": 2} if 5 and 6 are still missing

A number skipped is missing from the moment a later one arrives; one that arrives late after all (two
threads of the sender raced to publish) is no longer missing; a number not above the last one and not
missing means the sender restarted (its count began again), and what it had left missing stays lost.
A session server writes the count of a trial's lost events into its record, so a reviewer sees that
the trial's event stream has holes (a link down past the lease), not just fewer events.
"""

from __future__ import annotations

import threading

MAX_GAP = 10_000
"""A jump above this many numbers is counted, but only this many are remembered one by one."""


class EventGaps:
    """Missing event numbers per sender (see the module docstring). Thread-safe."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._last: dict[str, int] = {}
        self._epoch: dict[str, int] = {}
        self._missing: dict[tuple[str, int, int], float] = {}
        """(source, epoch, seq) -> when it was found missing (session clock, s)."""

    def saw(self, source: str, seq: int | None, at: float) -> None:
        """Event number ``seq`` of ``source`` arrived at ``at`` (s); None: the sender does not count."""
        if seq is None:
            return
        with self._lock:
            last = self._last.get(source)
            epoch = self._epoch.setdefault(source, 0)
            if last is None:
                self._last[source] = seq  # the first one heard: what came before it is before our time
            elif seq > last:
                for missing in range(max(last + 1, seq - MAX_GAP), seq):
                    self._missing[(source, epoch, missing)] = at
                self._last[source] = seq
            elif self._missing.pop((source, epoch, seq), None) is None:
                self._epoch[source] = epoch + 1  # a restart: its count began again
                self._last[source] = seq

    def lost_since(self, since: float) -> dict[str, int]:
        """Per sender, the event numbers found missing at or after ``since`` (s) that never arrived."""
        with self._lock:
            out: dict[str, int] = {}
            for (source, _, _), at in self._missing.items():
                if at >= since:
                    out[source] = out.get(source, 0) + 1
            return out
