"""Issue 11, item 3: after a link outage, payloads arrived on the wrong key. Three processes in three
network namespaces (veth pairs on a bridge), each listening on its address and ``--connect``ing to
the other two (the README's mutual connect); process ``a``'s link goes down for about one lease (1 s:
the outage that expires one side's lease and not the other's), again and again.

Without the defences in :class:`bus.zenoh_transport.ZenohTransport` this showed, within a few
outages, ``robot/command`` payloads in the ``trial/control`` subscription and ``mocap/hand`` ones in
``events`` (Zenoh logging "Resource N remapped. Remapping unsupported!"), and streams that never came
back. Asserted: no sample is ever delivered under a key it was not published on, and after every
outage every stream flows again.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from netns_hosts import simulated_hosts, unavailable

pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.netns]

CHILD = Path(__file__).with_name("routing_fault_child.py")
OUTAGES_S = (0.75, 0.8, 0.85, 0.9, 0.95, 1.0, 0.8, 0.9)
RECOVERY_WAIT_S = 5.0


@pytest.fixture
def three_hosts():
    why = unavailable()
    if why:
        pytest.skip(f"network namespaces unavailable: {why}")
    with simulated_hosts("abc") as (hosts, _):
        yield hosts


@pytest.mark.timeout(300)
def test_no_payload_arrives_on_the_wrong_key_and_every_stream_recovers_after_link_outages(three_hosts, tmp_path):
    duration = 8.0 + len(OUTAGES_S) * (max(OUTAGES_S) + RECOVERY_WAIT_S) + 3.0
    procs = {}
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(Path(__file__).parents[2]), os.environ.get("PYTHONPATH")]))}
    for name, host in three_hosts.items():
        others = [f"tcp/{h.address}:7447" for n, h in three_hosts.items() if n != name]
        procs[name] = subprocess.Popen(host.run(sys.executable, str(CHILD), name, f"tcp/{host.address}:7447",
                                                str(duration), str(tmp_path / f"{name}.json"), *others),
                                       stdout=subprocess.DEVNULL, stderr=open(tmp_path / f"{name}.log", "w"), env=env)
    try:
        time.sleep(8.0)  # the three meet and stream
        returns = []
        for outage in OUTAGES_S:
            three_hosts["a"].link_down()
            time.sleep(outage)
            three_hosts["a"].link_up()
            returns.append(time.monotonic())
            time.sleep(RECOVERY_WAIT_S)
        for p in procs.values():
            p.wait(timeout=duration + 30)
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
    results = {name: json.loads((tmp_path / f"{name}.json").read_text()) for name in procs}
    logs = {name: (tmp_path / f"{name}.log").read_text() for name in procs}
    for name, r in results.items():
        assert r["wrong_count"] == 0, f"{name} got samples under the wrong key: {r['wrong']}"
    worst = {}
    for name, r in results.items():
        for key, times in r["arrivals"].items():
            for t_back in returns:
                after = [t for t in times if t >= t_back]
                assert after and after[0] - t_back < RECOVERY_WAIT_S, f"{name}: {key} did not flow again after the outage ending at {t_back:.1f}"
                worst[(name, key)] = max(worst.get((name, key), 0.0), after[0] - t_back)
    remapped = sum(log.count("Remapping unsupported") for log in logs.values())
    summary = {"rebuilds": {n: r["rebuilds"] for n, r in results.items()},
               "misrouted_dropped": {n: r["misrouted_dropped"] for n, r in results.items()},
               "zenoh_remapped_errors": remapped, "worst_recovery_s": round(max(worst.values()), 3)}
    print(json.dumps(summary))
