"""Every documented topology carries a trial between real processes (issue 11): mutual connect, a
router (everyone ``--router``: its clients), client mode. On loopback with distinct ports; the
network-namespace suite runs them across hosts (and tests/integration/test_topology_netns.py the
router recipe that carried no data across hosts).
"""

from __future__ import annotations

import time

import pytest

from bus.liveliness import LivelinessMonitor
from helpers import free_port
from sdc.supervisor import Supervisor
from test_rig import Bus

pytestmark = [pytest.mark.integration, pytest.mark.slow]

ROLES = ("hubo", "solver", "mocap")
COMMANDS = {"hubo": ("hubo", "--backend", "sim"), "solver": ("solver",), "mocap": ("mocap", "--backend", "synthetic")}


def _lo(port: int) -> str:
    return f"tcp/127.0.0.1:{port}"


def _mutual():
    ports = {role: free_port() for role in ROLES}
    args = {role: ["--listen", _lo(ports[role])] + [a for other in ROLES if other != role for a in ("--connect", _lo(ports[other]))]
            for role in ROLES}
    return [], args, {"listen": [], "connect": [_lo(p) for p in ports.values()]}


def _router():
    port = free_port()
    return [("router", ("router", "--listen", _lo(port)))], {role: ["--router", _lo(port)] for role in ROLES}, {"router": _lo(port)}


def _client(tmp_path):
    # the solver is a peer that listens; the bridges and this test are its Zenoh clients
    port = free_port()
    rig = tmp_path / "client.yaml"
    rig.write_text("zenoh:\n  mode: client\n")
    args = {"solver": ["--zenoh-port", str(port)],  # the default peer scheme on a private rendezvous port
            "hubo": ["--rig-config", str(rig), "--connect", _lo(port)],
            "mocap": ["--rig-config", str(rig), "--connect", _lo(port)]}
    return [], args, {"mode": "client", "listen": [], "connect": [_lo(port)]}


@pytest.mark.timeout(240)
@pytest.mark.parametrize("topology", ["mutual_connect", "router", "client"])
def test_a_trial_runs_in_every_documented_topology(topology, tmp_path):
    extra, args, bus_zenoh = {"mutual_connect": _mutual, "router": _router, "client": lambda: _client(tmp_path)}[topology]()
    with Supervisor(echo=False) as sup:
        for name, command in extra:
            sup.start(name, *command)
        for role in ROLES:
            sup.start(role, *COMMANDS[role], *args[role])
        sup.wait_ready(90)
        bus = Bus(free_port(), zenoh=bus_zenoh)
        try:
            with LivelinessMonitor(bus.transport, bus.keys) as monitor:
                for role, name in (("solver", "main"), ("hubo", "arm"), ("mocap", "hand")):
                    assert monitor.wait_for(role, name, 30), f"{role}/{name} not alive in topology {topology}"
            since = bus.start_trial("stirring")
            time.sleep(2.0)
            followed, commands = bus.following(since + 0.5)
            assert len(commands) > 100, f"{len(commands)} commands in 2 s ({topology})"
            assert len(followed) > 100 and followed[-1].command_seq > followed[0].command_seq, f"the arm did not follow ({topology})"
            bus.control(action="stop")
            assert bus.transport.rebuilds == 0 and bus.transport.misrouted == 0, "a healthy bus rebuilt its session"
        finally:
            bus.close()
