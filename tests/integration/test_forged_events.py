"""Issue 11: a forged or malformed event never stops a stream; it is rejected with a reason, quietly.

The rig runs as real processes (`sdc hubo --backend sim`, `sdc solver`, `sdc mocap --backend synthetic`)
on a private loopback port; this test joins as one more peer and publishes, mid-trial, the payload that
once stopped the simulated participant's hand stream (IndexError every tick, 1494 tracebacks).
"""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from bus import Event, HandSample, RigKeys, TrialControl, WireError, load_rig_config
from bus.liveliness import LivelinessMonitor
from bus.rig_config import with_overrides
from bus.zenoh_transport import ZenohTransport
from sdc.supervisor import Supervisor

from helpers import free_port

FORGED = b'{"v":1,"kind":"segment.complete","source":"someone/else","detail":{"segment":-10}}'
MALFORMED = [
    FORGED,
    b'{"v":1,"kind":"segment.complete","source":"solver/main","detail":{"segment":-10}}',
    b'{"v":1,"kind":"segment.complete","source":"solver/main","detail":{"segment":"x"}}',
    b'{"v":1,"kind":"segment.complete","source":"solver/main","detail":{}}',
    b'{"v":1,"kind":"trial.completed","source":"mocap/hand","detail":{"segments":3}}',
]

pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.timeout(180)]


def test_the_forged_segment_event_mid_trial_neither_stops_the_hand_stream_nor_the_trial():
    port = free_port()
    rig = with_overrides(load_rig_config(), zenoh={"port": port})
    keys = RigKeys(rig.name)
    with Supervisor(echo=False) as sup:
        for name, args in (("hubo", ("hubo", "--backend", "sim")), ("solver", ("solver",)), ("mocap", ("mocap", "--backend", "synthetic"))):
            sup.start(name, *args, "--zenoh-port", str(port))
        sup.wait_ready(90)
        lock = threading.Lock()
        events: list[tuple[float, Event]] = []
        hands: list[tuple[float, HandSample]] = []

        def on_event(key, payload):
            try:
                e = Event.from_bytes(payload)
            except WireError:
                return  # our own forgeries
            with lock:
                events.append((time.monotonic(), e))

        def on_hand(key, payload):
            with lock:
                hands.append((time.monotonic(), HandSample.from_bytes(payload)))

        def wait(kind, since, timeout_s):
            deadline = time.monotonic() + timeout_s
            while time.monotonic() < deadline:
                with lock:
                    hit = [e for t, e in events if t >= since and e.kind == kind]
                if hit:
                    return hit[0]
                time.sleep(0.02)
            return None

        with ZenohTransport.from_rig(rig) as bus:
            bus.subscribe(keys.events, on_event)
            bus.subscribe(keys.mocap_hand, on_hand)
            with LivelinessMonitor(bus, keys) as monitor:
                for role, name in (("solver", "main"), ("hubo", "arm"), ("mocap", "hand")):
                    assert monitor.wait_for(role, name, 30)
            supervisor = bus.declare_liveliness(keys.alive("server", "test"))  # the solver moves only for a live server
            control = lambda **f: bus.publish(keys.trial_control, TrialControl(source="server/test", **f).to_bytes())
            deadline = time.monotonic() + 30
            while not wait("robot.reset_done", time.monotonic() - 0.01, 1.0) and time.monotonic() < deadline:
                control(action="reset", task="toy_on_peg")
            t_start = time.monotonic()
            control(action="start", task="toy_on_peg", trial=3, condition="sdc", parameters={"seed": 5.0})
            assert wait("trial.started", t_start, 10) is not None
            time.sleep(1.0)
            t_forge = time.monotonic()
            for _ in range(40):  # 2 s of forgeries at 100 Hz, mid-trial
                for payload in MALFORMED:
                    bus.publish(keys.events, payload)
                time.sleep(0.05)
            t_forged = time.monotonic()
            done = wait("trial.completed", t_start, 90)
            with lock:
                kinds = [e.kind for t, e in events if t >= t_start]
                rejected = [e for t, e in events if t >= t_forge and e.kind == "payload.rejected" and e.detail.get("key") == keys.events]
                during = [(t, h) for t, h in hands if t_forge <= t <= t_forged + 1.0]
            assert done is not None, kinds
            assert kinds.count("segment.complete") == 3, kinds
            # the hand stream went on, valid, at its rate: no gap longer than 0.1 s while forged events arrived
            times = np.array([t for t, _ in during])
            assert len(during) >= 0.8 * 100 * (t_forged + 1.0 - t_forge), len(during)
            assert np.max(np.diff(times)) < 0.1, np.max(np.diff(times))
            assert all(h.valid for _, h in during)
            # refused with the reason, by the participant's process among others
            reasons = {(e.source, e.detail["reason"]) for e in rejected}
            assert any(s == "mocap/hand" and "segment.complete must come from solver/<name>" in r for s, r in reasons), reasons
            assert not sup.failed()
        mocap = next(c for c in sup.children if c.name == "mocap")
        assert not [line for line in mocap.lines if "Traceback" in line or "IndexError" in line]
        # quiet: 200 forgeries of 5 kinds on one key are one line per kind of problem in each log
        for child in sup.children:
            noisy = [line for line in child.lines if "rejected a payload on" in line]
            assert len(noisy) <= len(MALFORMED), (child.name, noisy)
