"""Nothing moves that nobody supervises (issue 11), across real processes over real Zenoh.

``sdc hubo``, ``sdc solver`` and ``sdc mocap --backend synthetic`` run as processes; a stand-in
session server (tests/integration/supervisor_child.py) starts a stirring trial; then one process is
killed -9 mid-trial: the server, the Hubo bridge or the mocap bridge. The solver must report
``trial.interrupted`` naming the lost process and command nothing after it (the Hubo bridge's
watchdog holds the arm); a start from the dead server is refused; a killed bridge, started again,
rejoins and a new trial runs without restarting anything else.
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
from bus.liveliness import LivelinessMonitor
from helpers import LineReader, free_port
from sdc.supervisor import Supervisor
from test_rig import Bus

CHILD = Path(__file__).with_name("supervisor_child.py")
COMMANDS = {"hubo": ("hubo", "--backend", "sim"), "solver": ("solver",), "mocap": ("mocap", "--backend", "synthetic")}
LOST = {"server": "server/lab", "hubo": "hubo/arm", "mocap": "mocap/hand"}


@pytest.mark.integration
@pytest.mark.slow
@pytest.mark.timeout(240)
@pytest.mark.parametrize("victim", ["server", "hubo", "mocap"])
def test_kill_9_mid_trial_interrupts_it_the_arm_holds_and_a_restarted_process_rejoins(victim):
    port = free_port()
    with Supervisor(echo=False) as sup:
        children = {name: sup.start(name, *args, "--zenoh-port", str(port)) for name, args in COMMANDS.items()}
        sup.wait_ready(90)
        bus = Bus(port)
        server = subprocess.Popen([sys.executable, str(CHILD), str(port), "lab", "stirring"], stdout=subprocess.PIPE, text=True,
                                  env={**os.environ})
        try:
            first = LineReader(server.stdout).wait_for("", 60)  # a hung child fails here, not at the test's timeout
            assert first is not None and first.strip() == "started", first
            time.sleep(1.0)  # the trial runs: the arm follows the simulated hand
            pid = server.pid if victim == "server" else children[victim].process.pid
            t_kill = time.monotonic()
            os.kill(pid, signal.SIGKILL)
            got = bus.wait_event("trial.interrupted", 5.0, since=t_kill - 0.01, source="solver/main")
            assert got is not None, bus.event_kinds(t_kill)
            t_interrupted, event = got
            print(f"kill -9 of {victim} -> trial.interrupted: {1e3 * (t_interrupted - t_kill):.1f} ms")
            assert event.detail["reason"] == f"{LOST[victim]} lost" and event.detail["task"] == "stirring"
            time.sleep(0.5)
            with bus._lock:
                after = [c for t, c in bus.commands if t > t_interrupted + 0.02]
                held = [s for t, s in bus.states if t > t_interrupted + 0.3]
            assert not after, f"{len(after)} commands after the trial was interrupted"
            if victim != "hubo":
                assert held and all(s.held and s.hold_reason.name == "WATCHDOG" for s in held)
            if victim == "server":
                since = time.monotonic()
                bus.transport.publish(bus.keys.trial_control, TrialControl(
                    action="start", task="stirring", trial=3, condition="sdc", source="server/lab").to_bytes())
                rejected = bus.wait_event("control.rejected", 5.0, since=since)
                assert rejected is not None and "server/lab" in rejected[1].message
                return
            sup.start(f"{victim}-again", *COMMANDS[victim], "--zenoh-port", str(port))
            with LivelinessMonitor(bus.transport, bus.keys) as monitor:
                role, name = LOST[victim].split("/")
                assert monitor.wait_for(role, name, 60), f"{LOST[victim]} did not come back"
            since = bus.start_trial("stirring")
            time.sleep(1.5)
            followed, _ = bus.following(since + 0.3)
            assert len(followed) > 50, f"the arm does not follow after {victim} rejoined"
            assert all(c.process.poll() is None for n, c in children.items() if n != victim), "another process had to restart"
        finally:
            if server.poll() is None:
                server.kill()
            bus.close()
