"""The README's router recipe across three simulated hosts (issue 11, item 4): everyone given only the
router's endpoint. As peers (``--connect``) they saw each other's liveliness tokens and exchanged no
data (a Zenoh 1.10 router relays nothing between peers, and peers listening on loopback cannot reach
each other); with ``--router`` they join as the router's clients and a trial runs.

Hosts: ``a`` runs ``sdc hubo``, ``b`` ``sdc solver``, ``c`` ``sdc router`` and ``sdc mocap``; this test's
bus joins from the bridge's address.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from netns_hosts import simulated_hosts, unavailable

from bus.liveliness import LivelinessMonitor
from helpers import free_port
from test_rig import Bus

pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.netns]


@pytest.mark.timeout(240)
def test_a_trial_runs_across_three_hosts_when_everyone_joins_the_router(tmp_path):
    why = unavailable()
    if why:
        pytest.skip(f"network namespaces unavailable: {why}")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(Path(__file__).parents[2]), os.environ.get("PYTHONPATH")]))}
    with simulated_hosts("abc") as (hosts, _):
        router = f"tcp/{hosts['c'].address}:7447"
        commands = [(hosts["c"], ["router", "--listen", router]), (hosts["a"], ["hubo", "--backend", "sim", "--router", router]),
                    (hosts["b"], ["solver", "--router", router]), (hosts["c"], ["mocap", "--backend", "synthetic", "--router", router])]
        procs = []
        try:
            for host, args in commands:
                procs.append(subprocess.Popen(host.run(sys.executable, "-m", "sdc", *args), stdout=subprocess.DEVNULL,
                                              stderr=open(tmp_path / f"{args[0]}.log", "w"), env=env))
                if args[0] == "router":
                    time.sleep(1.0)
            bus = Bus(free_port(), zenoh={"router": router})
            try:
                with LivelinessMonitor(bus.transport, bus.keys) as monitor:
                    for role, name in (("solver", "main"), ("hubo", "arm"), ("mocap", "hand")):
                        assert monitor.wait_for(role, name, 90), f"{role}/{name} not alive: " + (tmp_path / f"{role}.log").read_text()[-2000:]
                since = bus.start_trial("stirring")
                time.sleep(2.0)
                followed, commands = bus.following(since + 0.5)
                assert len(commands) > 100 and len(followed) > 100, f"{len(commands)} commands, {len(followed)} states following"
                assert followed[-1].command_seq > followed[0].command_seq
            finally:
                bus.close()
        finally:
            for p in procs:
                p.terminate()
            for p in procs:
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
