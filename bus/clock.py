"""Source timestamps of the bus: integer nanoseconds since the Unix epoch (UTC).

Every process stamps what it measures or decides with :func:`now_ns` (``time.time_ns``: the system
realtime clock, shared by all processes on one machine; across machines it is as good as their NTP/PTP
synchronisation). Local timeouts (watchdogs, stale samples) use ``time.monotonic`` instead and never
compare clocks of two machines.
"""

from __future__ import annotations

import time


def now_ns() -> int:
    """Current time in ns since the Unix epoch (u64 on the wire)."""
    return time.time_ns()
