"""One process of the routing-fault test: publishes its keys, subscribes to the others', and records
every sample's arrival with the key it was published on (in the payload) and the key it arrived on.

    python tests/integration/routing_fault_child.py NAME LISTEN DURATION_S OUT.json CONNECT...
"""

from __future__ import annotations

import json
import sys
import threading
import time

from bus.rig_config import LivelinessSettings, ZenohSettings
from bus.zenoh_transport import ZenohTransport

ROOT = "sdc/rf/"
OWN = {"a": ["robot/command", "solver/state"], "b": ["robot/state"], "c": ["mocap/hand"]}
"""Each process's declared (latest-wins) streams, as the solver, the Hubo bridge and the mocap bridge."""
RATE_HZ = 200.0


def main() -> None:
    me, listen, duration, out, connect = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4], sys.argv[5:]
    bus = ZenohTransport(ZenohSettings(listen=[listen], connect=connect), LivelinessSettings())
    theirs = [k for other, keys in OWN.items() if other != me for k in keys] + ["events", "trial/control"]
    lock = threading.Lock()
    arrivals: dict[str, list[float]] = {k: [] for k in theirs}
    wrong: list[tuple[str, str, str]] = []

    def subscriber(key: str):
        def on_sample(arrived_on: str, payload: bytes) -> None:
            try:
                published_on = json.loads(payload)["key"]
            except (ValueError, KeyError, TypeError):
                published_on = f"<{len(payload)} bytes, not ours>"
            with lock:
                if published_on != key or arrived_on != ROOT + key:
                    wrong.append((key, arrived_on, published_on))
                else:
                    arrivals[key].append(time.monotonic())
        return on_sample

    for key in theirs:
        bus.subscribe(ROOT + key, subscriber(key))
    pubs = {k: bus.declare_publisher(ROOT + k, reliable=False, express=True, priority="real_time") for k in OWN[me]}
    bus.declare_liveliness(ROOT + f"alive/tool/{me}")
    t0 = time.monotonic()
    n = 0
    while time.monotonic() - t0 < duration:
        n += 1
        for key, pub in pubs.items():
            pub.put(json.dumps({"key": key, "n": n}).encode())
        if n % 10 == 0:  # one-shot reliable puts, as events and trial control are sent
            bus.publish(ROOT + "events", json.dumps({"key": "events", "n": n}).encode())
            bus.publish(ROOT + "trial/control", json.dumps({"key": "trial/control", "n": n}).encode())
        time.sleep(1.0 / RATE_HZ)
    with lock:
        result = {"arrivals": arrivals, "wrong": wrong[:20], "wrong_count": len(wrong), "misrouted_dropped": getattr(bus, "misrouted", None),
                  "rebuilds": getattr(bus, "rebuilds", None)}
    with open(out, "w") as f:
        json.dump(result, f)
    bus.close()


if __name__ == "__main__":
    main()
