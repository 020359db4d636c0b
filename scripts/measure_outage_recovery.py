"""Measure how soon every stream flows again after link outages across simulated hosts (needs root).

    sudo PYTHONPATH=. .venv/bin/python scripts/measure_outage_recovery.py 2 5 2 5

Three processes in three network namespaces (tests/integration/netns_hosts.py), each listening on
its address and ``--connect``ing to the other two, streaming as the solver, the Hubo bridge and the
mocap bridge do (tests/integration/routing_fault_child.py); host ``a``'s link goes down for each
given number of seconds, 6 s apart. Printed per outage: the time from the link's return until every
stream of every process has delivered a sample again (s); then per process the samples delivered
under a wrong key, the misrouted samples dropped and the session rebuilds.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT / "tests" / "integration"), str(ROOT / "tests")]

from netns_hosts import simulated_hosts, unavailable  # noqa: E402

CHILD = ROOT / "tests" / "integration" / "routing_fault_child.py"


def main() -> int:
    outages = [float(x) for x in sys.argv[1:]] or [2.0, 5.0]
    why = unavailable()
    if why:
        print(f"cannot simulate hosts: {why}", file=sys.stderr)
        return 2
    duration = 8 + sum(o + 6 for o in outages) + 2
    out = Path(tempfile.mkdtemp(prefix="sdc-outage-"))
    with simulated_hosts("abc") as (hosts, _):
        procs = {}
        for name, host in hosts.items():
            others = [f"tcp/{h.address}:7447" for n, h in hosts.items() if n != name]
            procs[name] = subprocess.Popen(host.run(sys.executable, str(CHILD), name, f"tcp/{host.address}:7447", str(duration),
                                                    str(out / f"{name}.json"), *others), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(8)
        returns = []
        for outage in outages:
            hosts["a"].link_down()
            time.sleep(outage)
            hosts["a"].link_up()
            returns.append((outage, time.monotonic()))
            time.sleep(6)
        for p in procs.values():
            p.wait(duration + 30)
    results = {n: json.loads((out / f"{n}.json").read_text()) for n in procs}
    for outage, t_back in returns:
        worst = 0.0
        for r in results.values():
            for times in r["arrivals"].values():
                after = [t for t in times if t >= t_back]
                worst = max(worst, after[0] - t_back if after else float("inf"))
        print(f"outage {outage:g} s: every stream of every process flowing again {worst:.3f} s after the link's return")
    for name, r in results.items():
        print(f"{name}: {r['wrong_count']} under a wrong key, {r['misrouted_dropped']} misrouted dropped, {r['rebuilds']} rebuilds")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
