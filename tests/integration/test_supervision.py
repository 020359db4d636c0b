"""Nothing moves that nobody supervises (issue 11), across real processes over real Zenoh.

``sdc hubo``, ``sdc solver`` and ``sdc mocap --backend synthetic`` run as processes; a stand-in
session server (tests/integration/supervisor_child.py) starts a stirring trial and is killed -9
mid-trial. The solver must report ``trial.interrupted`` naming the lost server and command nothing
after it, so the Hubo bridge's watchdog holds the arm.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bus import TrialControl
from helpers import free_port
from sdc.supervisor import Supervisor
from test_rig import Bus

CHILD = Path(__file__).with_name("supervisor_child.py")


@pytest.mark.integration
@pytest.mark.slow
@pytest.mark.timeout(180)
def test_kill_9_of_the_session_server_mid_trial_interrupts_it_and_the_arm_holds():
    port = free_port()
    with Supervisor(echo=False) as sup:
        for name, args in (("hubo", ("hubo", "--backend", "sim")), ("solver", ("solver",)), ("mocap", ("mocap", "--backend", "synthetic"))):
            sup.start(name, *args, "--zenoh-port", str(port))
        sup.wait_ready(60)
        bus = Bus(port)
        server = subprocess.Popen([sys.executable, str(CHILD), str(port), "lab", "stirring"], stdout=subprocess.PIPE, text=True,
                                  env={**os.environ})
        try:
            assert server.stdout.readline().strip() == "started"
            time.sleep(1.0)  # the trial runs: the arm follows the simulated hand
            t_kill = time.monotonic()
            os.kill(server.pid, signal.SIGKILL)
            server.wait()
            got = bus.wait_event("trial.interrupted", 5.0, since=t_kill - 0.01, source="solver/main")
            assert got is not None, bus.event_kinds(t_kill)
            t_interrupted, event = got
            print(f"kill -9 of the server -> trial.interrupted: {1e3 * (t_interrupted - t_kill):.1f} ms")
            assert event.detail["reason"] == "server/lab lost" and event.detail["task"] == "stirring"
            time.sleep(0.5)
            with bus._lock:
                after = [c for t, c in bus.commands if t > t_interrupted + 0.02]
                held = [s for t, s in bus.states if t > t_interrupted + 0.3]
            assert not after, f"{len(after)} commands after the trial was interrupted"
            assert held and all(s.held and s.hold_reason.name == "WATCHDOG" for s in held)
            # A start from the dead server's name is refused (it is not alive), with the reason.
            since = time.monotonic()
            bus.transport.publish(bus.keys.trial_control, TrialControl(
                action="start", task="stirring", trial=3, condition="sdc", source="server/lab").to_bytes())
            rejected = bus.wait_event("control.rejected", 5.0, since=since)
            assert rejected is not None and "server/lab" in rejected[1].message
        finally:
            if server.poll() is None:
                server.kill()
            bus.close()
