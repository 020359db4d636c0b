"""What both device bridges share: a fixed-rate schedule and a loop run on a background thread."""

from __future__ import annotations

import threading
import time


class FixedRate:
    """Deadlines every ``period_s`` (s) on the monotonic clock.

    ``wait(stop)`` sleeps until the next deadline (or until ``stop`` is set). A loop that fell more
    than one period behind restarts the schedule from now instead of running a burst of late ticks.
    """

    def __init__(self, period_s: float) -> None:
        self.period_s = float(period_s)
        self.restart()

    def restart(self) -> None:
        """Count deadlines from now (after a reconnect, say)."""
        self._next = time.monotonic()

    def wait(self, stop: threading.Event) -> None:
        self._next += self.period_s
        delay = self._next - time.monotonic()
        if delay < -self.period_s:
            self._next = time.monotonic()
        elif delay > 0:
            stop.wait(delay)


class BackgroundLoop:
    """Mixin: ``start()`` runs ``self.run()`` on a daemon thread; ``_stop_loop()`` ends and joins it.

    The class sets ``_stop`` (a threading.Event that ``run`` watches) and ``thread_name``.
    """

    _thread: threading.Thread | None = None
    _stop: threading.Event
    thread_name: str = "loop"

    def start(self):
        """Run the loop on a background thread; returns self."""
        self._thread = threading.Thread(target=self.run, name=self.thread_name, daemon=True)
        self._thread.start()
        return self

    def _stop_loop(self, timeout_s: float = 2.0) -> None:
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=timeout_s)
