"""Bench section ``pipeline``: hand sample published -> joint command received, across real processes.

`sdc hubo --backend sim` and `sdc solver` run as their own processes on a private loopback port; this
process stands in for the mocap bridge (it publishes HandSamples exactly as the bridge does, lossless
and express) and, like the Hubo bridge, subscribes robot/command. A stirring trial (SDC, w1 = 0.4)
runs while the hand circles the pan slowly, so every sample goes through the mapping, the particle
flow, the task machine and IK. Latency = receive time - the sample's source timestamp (one clock).
"""

from __future__ import annotations

import socket
import threading
import time

import numpy as np

KEY = "pipeline"
RATES_HZ = (100, 1000)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _hand_position(t: float) -> np.ndarray:
    a = 2 * np.pi * t / 20.0  # one lap in 20 s: fewer than five laps in a minute, the trial keeps running
    return np.array([0.08 * (np.cos(a) - 1.0), 0.08 * np.sin(a), 1.1 - 0.0])


def run_rate(transport, keys, rate_hz: float, duration_s: float) -> dict:
    from bus import HandSample, JointCommand, TrialControl, now_ns

    received: dict[int, int] = {}
    lock = threading.Lock()

    def on_command(key, payload):
        t = now_ns()
        cmd = JointCommand.from_bytes(payload)
        with lock:
            received.setdefault(cmd.seq, t - cmd.t_ns)

    sub = transport.subscribe(keys.robot_command, on_command)
    pub = transport.declare_publisher(keys.mocap_hand, **vars(keys.delivery(keys.mocap_hand)))
    quat = np.array([0.0, 0.0, 0.0, 1.0])
    seq0 = int(time.time() * 1000) * 10000  # distinct from any earlier run's sequence numbers
    # Reset the arm to the stirring start and start a trial, feeding samples while it resets.
    transport.publish(keys.trial_control, TrialControl(action="reset", task="stirring").to_bytes())
    for k in range(200):
        pub.put(HandSample(seq=seq0 + k, t_ns=now_ns(), valid=True, position=_hand_position(0.0), quaternion=quat).to_bytes())
        time.sleep(0.01)
    transport.publish(keys.trial_control, TrialControl(action="start", task="stirring", trial=3, condition="sdc").to_bytes())
    time.sleep(0.1)
    with lock:
        received.clear()
    period = 1.0 / rate_hz
    count = int(duration_s * rate_hz)
    first = seq0 + 1000
    t_start = time.perf_counter()
    for k in range(count):
        lag = t_start + k * period - time.perf_counter()
        if lag > 0:
            time.sleep(lag)  # no busy wait: it would hold the GIL and delay this process's receive thread
        sample = HandSample(seq=first + k, t_ns=now_ns(), valid=True, position=_hand_position(k * period), quaternion=quat)
        pub.put(sample.to_bytes())
    time.sleep(0.5)
    transport.publish(keys.trial_control, TrialControl(action="stop").to_bytes())
    sub.close()
    pub.close()
    with lock:
        lat = np.array([v for s, v in received.items() if first <= s < first + count], dtype=np.float64) / 1000.0
    return {
        "rate_hz": rate_hz,
        "p50_us": round(float(np.percentile(lat, 50)), 1) if len(lat) else None,
        "p99_us": round(float(np.percentile(lat, 99)), 1) if len(lat) else None,
        "max_us": round(float(lat.max()), 1) if len(lat) else None,
        "sent": count,
        "received": int(len(lat)),
        "duration_s": duration_s,
    }


def run(quick: bool = False) -> list[dict]:
    from bus import RigKeys, load_rig_config
    from bus.liveliness import LivelinessMonitor
    from bus.rig_config import with_overrides
    from bus.zenoh_transport import ZenohTransport
    from sdc.supervisor import Supervisor

    port = _free_port()
    duration = 5.0 if quick else 60.0
    rig = with_overrides(load_rig_config(), zenoh={"port": port})
    keys = RigKeys(rig.name)
    with Supervisor(echo=False) as sup:
        sup.start("hubo", "hubo", "--backend", "sim", "--zenoh-port", str(port))
        sup.start("solver", "solver", "--zenoh-port", str(port))
        sup.wait_ready()
        with ZenohTransport.from_rig(rig) as transport:
            with LivelinessMonitor(transport, keys) as monitor:
                monitor.wait_for("solver", "main", 20.0)
                monitor.wait_for("hubo", "arm", 20.0)
            time.sleep(1.0)
            return [run_rate(transport, keys, rate, duration) for rate in RATES_HZ]


def describe(rows: list[dict]) -> str:
    lines = [f"{'rate Hz':>8} {'p50 us':>8} {'p99 us':>8} {'max us':>9} {'sent':>7} {'received':>9}"]
    for r in rows:
        lines.append(f"{r['rate_hz']:>8} {r['p50_us']:>8} {r['p99_us']:>8} {r['max_us']:>9} {r['sent']:>7} {r['received']:>9}")
    lines.append("targets: p99 <= 2000 us and received == sent at both rates")
    return "\n".join(lines)
