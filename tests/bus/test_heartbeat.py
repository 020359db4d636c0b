"""Heartbeats on an in-memory bus: heard while beating, silent once stopped, each node on its own."""

from __future__ import annotations

import time

from bus import RigKeys
from bus.heartbeat import PERIOD_S, Heartbeat, HeartbeatWatch
from bus.memory import MemoryHub, MemoryTransport
from helpers import wait_until


def test_a_watch_hears_each_beating_node_and_measures_its_silence_once_it_stops():
    keys = RigKeys("hb")
    hub = MemoryHub()
    a, b = MemoryTransport(hub), MemoryTransport(hub)
    watch = HeartbeatWatch(b, keys)
    assert watch.silent_for(("server", "console")) is None, "never heard: not judged"
    beat = Heartbeat(a, keys, "server", "console")
    other = Heartbeat(a, keys, "server", "demo-driver")
    try:
        assert wait_until(lambda: watch.silent_for(("server", "console")) is not None, 2.0)
        worst = 0.0
        t_end = time.monotonic() + 0.5
        while time.monotonic() < t_end:
            worst = max(worst, watch.silent_for(("server", "console")))
            time.sleep(0.005)
        assert worst < 3 * PERIOD_S, f"silent {worst:.3f} s while beating every {PERIOD_S} s"
        beat.close()
        time.sleep(0.3)
        assert watch.silent_for(("server", "console")) >= 0.3 - PERIOD_S
        assert watch.silent_for(("server", "demo-driver")) < 3 * PERIOD_S, "each node is judged on its own beats"
        a.publish(keys.key("heartbeat/server"), b"{}")  # not <role>/<name>: ignored
        assert set(watch.last_heard) == {("server", "console"), ("server", "demo-driver")}
    finally:
        other.close()
        watch.close()
        a.close()
        b.close()
