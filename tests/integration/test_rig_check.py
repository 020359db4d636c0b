"""``sdc rig check --json`` against real processes: every process with its host, pid, liveliness, link
latency and clock offset, whether access control is in effect, and what is missing (issue 11)."""

from __future__ import annotations

import json
import socket
import subprocess
import sys

import pytest

from bus import RigKeys, load_rig_config
from bus.heartbeat import Heartbeat
from bus.rig_config import with_overrides
from bus.zenoh_transport import ZenohTransport
from helpers import free_port
from sdc.supervisor import Supervisor

pytestmark = [pytest.mark.integration, pytest.mark.slow]

KEYS = {"rig", "host", "zenoh_mode", "zid", "access_control", "processes", "missing", "ok"}
PROCESS_KEYS = {"role", "name", "alive", "host", "pid", "latency_s", "rtt_s", "clock_offset_s", "clock_uncertainty_s",
                "heartbeat_age_s"}


@pytest.mark.timeout(180)
def test_rig_check_lists_each_process_with_host_latency_and_clock_offset_and_says_what_is_missing():
    port = free_port()
    with Supervisor(echo=False) as sup:
        hubo = sup.start("hubo", "hubo", "--backend", "sim", "--zenoh-port", str(port))
        solver = sup.start("solver", "solver", "--zenoh-port", str(port))
        sup.wait_ready(90)
        # a session server's part: liveliness and a heartbeat (the only processes that beat)
        with ZenohTransport.from_rig(with_overrides(load_rig_config(), zenoh={"port": port}), role="server") as bus:
            token = bus.declare_liveliness(RigKeys("default").alive("server", "check"))
            beat = Heartbeat(bus, RigKeys("default"), "server", "check")
            done = subprocess.run([sys.executable, "-m", "sdc", "rig", "check", "--json", "--zenoh-port", str(port)],
                                  capture_output=True, text=True, timeout=60)
            beat.close()
            token.close()
    assert done.returncode == 1, done.stderr  # no mocap bridge: not a complete rig
    report = json.loads(done.stdout)
    assert set(report) == KEYS and report["missing"] == ["mocap/hand"] and report["ok"] is False
    assert report["access_control"]["enabled"] is False
    seen = {(p["role"], p["name"]): p for p in report["processes"]}
    for (role, name), child in ((("hubo", "arm"), hubo), (("solver", "main"), solver)):
        p = seen[(role, name)]
        assert set(p) == PROCESS_KEYS and p["alive"] is True
        assert p["host"] == socket.gethostname() and p["pid"] == child.process.pid
        assert 0 < p["latency_s"] < 1.0 and abs(p["clock_offset_s"]) <= p["clock_uncertainty_s"] + 1e-3  # one host: one clock
        assert p["heartbeat_age_s"] is None  # the bridges and the solver are judged by their streams
    assert 0 <= seen[("server", "check")]["heartbeat_age_s"] < 0.5, seen[("server", "check")]
