"""A recording peer for the fault suite: robot/state, robot/command and events as JSON lines, as seen from its namespace.

    python observer.py --out FILE --connect tcp/... [--connect ...] [--rig-config FILE]

Each line: ``{"t": monotonic s at arrival, "k": "state"|"cmd"|"event", ...}`` (every namespace shares the
kernel's clocks, so the times of two observers and the relays compare directly). Prints ``ready``.
"""

from __future__ import annotations

import argparse
import json
import signal
import threading
import time

from bus import Event, JointCommand, JointState, RigKeys, WireError, load_rig_config
from bus.rig_config import with_overrides
from bus.zenoh_transport import ZenohTransport


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", required=True)
    parser.add_argument("--connect", action="append", default=[])
    parser.add_argument("--rig-config")
    parser.add_argument("--mode", default="peer")
    args = parser.parse_args()
    rig = with_overrides(load_rig_config(args.rig_config), zenoh={"connect": args.connect, "listen": [], "mode": args.mode})
    keys = RigKeys(rig.name)
    out = open(args.out, "w", buffering=1)
    lock = threading.Lock()

    def write(record: dict) -> None:
        with lock:
            out.write(json.dumps(record) + "\n")

    def on_state(key, payload):
        s = JointState.from_bytes(payload)
        write({"t": time.monotonic(), "k": "state", "seq": s.seq, "t_ns": s.t_ns, "q": s.q.tolist(), "held": s.held,
               "reason": s.hold_reason.name, "cseq": s.command_seq})

    def on_command(key, payload):
        c = JointCommand.from_bytes(payload)
        write({"t": time.monotonic(), "k": "cmd", "seq": c.seq, "t_ns": c.t_ns})

    def on_event(key, payload):
        try:
            e = Event.from_bytes(payload)
        except WireError as exc:
            write({"t": time.monotonic(), "k": "bad_event", "reason": str(exc)})
            return
        write({"t": time.monotonic(), "k": "event", "kind": e.kind, "source": e.source, "level": e.level,
               "detail": e.detail, "message": e.message})

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *a: stop.set())
    with ZenohTransport.from_rig(rig, role="tool") as bus:
        bus.subscribe(keys.robot_state, on_state)
        bus.subscribe(keys.robot_command, on_command)
        bus.subscribe(keys.events, on_event)
        bus.watch_liveliness(keys.alive_all, lambda key, alive: write({"t": time.monotonic(), "k": "alive", "key": key, "alive": alive}))
        print("ready", flush=True)
        stop.wait()
    out.close()


if __name__ == "__main__":
    main()
