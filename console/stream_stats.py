"""Rate and latency of one stream, over a sliding window (thread-safe)."""

from __future__ import annotations

import collections
import threading
import time


class StreamStats:
    """Counts arrivals of one stream: rate (Hz) and latency (s) over the last ``window_s`` seconds."""

    def __init__(self, window_s: float = 2.0, clock=time.monotonic) -> None:
        self.window_s = float(window_s)
        self._clock = clock
        self._arrivals: collections.deque[tuple[float, float | None]] = collections.deque()
        self._lock = threading.Lock()
        self.total = 0
        """Messages seen since the start."""
        self.rejected = 0
        """Payloads that failed to decode."""
        self.last_rx: float | None = None
        """Monotonic time (s) of the last arrival."""

    def record(self, latency_s: float | None = None) -> None:
        """One arrival now; ``latency_s``: its source-to-here delay (s), if known."""
        now = self._clock()
        with self._lock:
            self._arrivals.append((now, latency_s))
            self.total += 1
            self.last_rx = now
            self._trim(now)

    def reject(self) -> None:
        with self._lock:
            self.rejected += 1

    def _trim(self, now: float) -> None:
        while self._arrivals and now - self._arrivals[0][0] > self.window_s:
            self._arrivals.popleft()

    def rate_hz(self) -> float:
        """Arrivals per second over the window (Hz)."""
        with self._lock:
            self._trim(self._clock())
            return len(self._arrivals) / self.window_s

    def latency_s(self) -> float | None:
        """Mean latency (s) over the window (None when nothing carried one)."""
        with self._lock:
            self._trim(self._clock())
            values = [lat for _, lat in self._arrivals if lat is not None]
        return sum(values) / len(values) if values else None

    def age_s(self) -> float | None:
        """Seconds since the last arrival (None before the first)."""
        return None if self.last_rx is None else self._clock() - self.last_rx
