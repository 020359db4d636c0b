"""The rig of the fault suite in the namespaces of :mod:`netlab`, and what its recordings measure.

    rig = FaultRig(lab, workdir, topology="mutual").start()
    rig.trial()                        # the driver's result (reset, start, wait for the end)
    m = rig.measure_outage(t_down, t_up)

Processes: ``sdc hubo --backend sim`` (host hubo), ``sdc solver`` (solver), ``sdc mocap --backend
synthetic`` (mocap), the session driver (server, :mod:`driver`), ``sdc router`` (router; router and client
topologies). Two recording peers (:mod:`observer`): one in the hubo's namespace, linked to the Hubo bridge
directly (its robot/state is the truth; it also receives the commands over the hubo's own link), one in
the server's (the console's view: events, and every command as the solver sent it over unfaulted links).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from netlab import PORT, NetLab, Proc

RIG_HOSTS = ("hubo", "solver", "mocap", "server")
PY = sys.executable


def records(path: Path) -> list[dict]:
    out = []
    for line in path.read_text().splitlines():
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            pass  # the line being written
    return out


class FaultRig:
    def __init__(self, lab: NetLab, workdir: Path, topology: str = "mutual", security: dict | None = None) -> None:
        self.lab = lab
        self.workdir = workdir
        self.topology = topology
        # mocap.backend in the file every host reads: the access-control list lets the simulated participant
        # press the gripper button (trial/control) only on a rig whose file says synthetic
        data = {"name": "netns", "zenoh": {"port": PORT, "mode": "client" if topology == "client" else "peer"},
                "mocap": {"backend": "synthetic"}}
        if security:
            data["security"] = security
        self.rig_file = workdir / f"rig-{topology}.yaml"
        self.rig_file.write_text(yaml.safe_dump(data))
        self.procs: dict[str, Proc] = {}
        self.obs_files = {"hubo": workdir / f"obs-hubo-{topology}.jsonl", "server": workdir / f"obs-server-{topology}.jsonl"}

    # -- wiring per topology -------------------------------------------------------------------------
    def bus_args(self, host: str) -> list[str]:
        args = ["--rig-config", str(self.rig_file)]
        if self.topology == "mutual":
            args += ["--listen", self.lab.listen(host)]
            args += [a for peer in RIG_HOSTS if peer != host for a in ("--connect", self.lab.via(host, peer))]
        elif self.topology == "router":  # the README's recipe: every process joins the router with --router
            args += ["--router", self.lab.via(host, "router")]
        else:  # client: zenoh.mode client in the rig file and --connect to the router
            args += ["--connect", self.lab.via(host, "router")]
        return args

    COMMANDS = {
        "hubo": ["-m", "sdc", "hubo", "--backend", "sim"],
        "solver": ["-m", "sdc", "solver"],
        "mocap": ["-m", "sdc", "mocap", "--backend", "synthetic"],
    }

    def spawn(self, host: str) -> Proc:
        if host == "server":
            argv = [PY, str(Path(__file__).parent / "driver.py"), *self.bus_args(host)]
            proc = self.lab.spawn(host, f"driver-{self.topology}", argv, marker="ready")
        else:
            proc = self.lab.spawn(host, f"{host}-{self.topology}", [PY, *self.COMMANDS[host], *self.bus_args(host)], marker=": ready (")
        self.procs[host] = proc
        return proc

    TOKENS = {"hubo": "hubo/arm", "solver": "solver/main", "mocap": "mocap/hand", "server": "server/demo-driver"}

    def respawn(self, host: str, token: str | None = None, timeout_s: float = 120.0) -> Proc:
        """Start ``host``'s process again and wait until both recording peers see its token: a peer publishes only
        to the subscribers it is linked to, so an event sent before an observer relinked would never be recorded
        (a restarted solver's trial.started, 0.25 s after it was ready, once was: the test waited for it in vain)."""
        since = time.monotonic()
        proc = self.spawn(host).wait_ready(timeout_s)
        self.wait_seen(token or self.TOKENS[host], since, timeout_s)
        return proc

    def wait_seen(self, token: str, since: float, timeout_s: float = 60.0) -> None:
        """Until both recording peers have seen ``alive/<token>`` (``role/name``) come up after ``since``."""
        deadline = time.monotonic() + timeout_s
        for where in self.obs_files:
            while not any(r["k"] == "alive" and r["alive"] and r["key"].endswith("/alive/" + token) and r["t"] >= since
                          for r in self.recorded(where)):
                assert time.monotonic() < deadline, f"the {where} observer never saw {token} come back"
                time.sleep(0.05)

    def wait_alive(self, token: str, timeout_s: float = 60.0) -> None:
        """Until both recording peers' latest view of ``alive/<token>`` is alive (after a SIGSTOP outlived the lease)."""
        deadline = time.monotonic() + timeout_s
        for where in self.obs_files:
            while True:
                views = [r["alive"] for r in self.recorded(where) if r["k"] == "alive" and r["key"].endswith("/alive/" + token)]
                if views and views[-1]:
                    break
                assert time.monotonic() < deadline, f"the {where} observer does not see {token} alive"
                time.sleep(0.05)

    def start(self) -> "FaultRig":
        if self.topology != "mutual":
            self.procs["router"] = self.lab.spawn("router", f"router-{self.topology}", [
                PY, "-m", "sdc", "router", "--rig-config", str(self.rig_file), "--listen", self.lab.listen("router")],
                marker=": ready (").wait_ready(30)
        for host in ("hubo", "solver", "mocap"):
            self.spawn(host)
        for host, path in self.obs_files.items():
            if self.topology in ("client", "router"):  # a client of the router, like every process there
                connect = ["--connect", self.lab.via(host, "router"), "--mode", "client"]
            else:
                connect = [a for peer in RIG_HOSTS if peer != host for a in ("--connect", self.lab.via(host, peer))]
            if self.topology == "mutual":
                connect += ["--connect", self.lab.listen(host)]  # the process of its own host, directly
            self.procs[f"obs-{host}"] = self.lab.spawn(host, f"obs-{host}-{self.topology}", [
                PY, str(Path(__file__).parent / "observer.py"), "--out", str(path), "--rig-config", str(self.rig_file), *connect])
        for proc in self.procs.values():
            proc.wait_ready(120)
        self.spawn("server").wait_ready(90)
        return self

    def stop(self) -> None:
        for proc in self.procs.values():
            proc.stop()

    # -- driving ---------------------------------------------------------------------------------------
    def begin_trial(self, task: str = "toy_on_peg", trial: int = 3, seed: int = 5) -> int:
        """Ask the driver for a trial; returns the line index to wait from."""
        driver = self.procs["server"]
        n = len(driver.lines)
        driver.send(f"trial {task} sdc {trial} {seed}")
        return n

    def trial_result(self, after: int, timeout_s: float = 90.0) -> dict:
        line = self.procs["server"].wait_line(lambda l: l.startswith("{"), timeout_s, after=after)
        assert line is not None, "the driver reported no trial end:\n" + "\n".join(self.procs["server"].lines[-10:])
        return json.loads(line)

    def reset(self, task: str = "toy_on_peg") -> dict:
        """Reset the arm through the whole rig (hand samples -> solver -> Hubo bridge); the driver's result."""
        driver = self.procs["server"]
        n = len(driver.lines)
        driver.send(f"reset {task}")
        return self.trial_result(n, 60)

    def trial(self, **kw) -> dict:
        return self.trial_result(self.begin_trial(**kw))

    def wait_event(self, kind: str, since: float, timeout_s: float, where: str = "server") -> dict | None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            hit = [r for r in records(self.obs_files[where]) if r["k"] == "event" and r["kind"] == kind and r["t"] >= since]
            if hit:
                return hit[0]
            time.sleep(0.05)
        return None

    def recorded(self, where: str) -> list[dict]:
        return records(self.obs_files[where])


# -- what the recordings measure ---------------------------------------------------------------------------
def velocity_limit() -> np.ndarray:
    from solver.robot import load_arm_model

    return load_arm_model().velocity_limit


def max_step_ratio(states: list[dict]) -> float:
    """The largest joint step between consecutive robot/state samples over (velocity limit x their interval)."""
    limit = velocity_limit()
    q = np.array([s["q"] for s in states])
    t = np.array([s["t_ns"] for s in states]) * 1e-9
    dt = np.maximum(np.diff(t), 1e-3)
    return float(np.max(np.abs(np.diff(q, axis=0)) / (limit * dt[:, None]))) if len(states) > 1 else 0.0


def outage_numbers(hubo_view: list[dict], server_view: list[dict], t_down: float, t_up: float) -> dict:
    """Hold latency, recovery, oldest command followed and max joint step around one outage (s, s, s, ratio)."""
    states = [r for r in hubo_view if r["k"] == "state"]
    cmd_t_ns: dict[int, int] = {}
    for r in server_view + hubo_view:
        if r["k"] == "cmd":
            cmd_t_ns.setdefault(r["seq"], r["t_ns"])
    before = [s for s in states if s["t"] < t_down]
    # the last command the arm took before the outage: the last state whose command_seq changed
    last_new = None
    for a, b in zip(before, before[1:]):
        if b["cseq"] != a["cseq"]:
            last_new = b
    held = next((s for s in states if s["t"] >= t_down and s["held"]), None)
    back = next((s for s in states if s["t"] >= t_up and not s["held"]), None)
    after = [s for s in states if s["t"] >= t_up and not s["held"] and s["cseq"] in cmd_t_ns]
    ages = [(s["t_ns"] - cmd_t_ns[s["cseq"]]) * 1e-9 for s in after]
    window = [s for s in states if t_down - 1.0 <= s["t"] <= t_up + 3.0]
    return {
        "hold_after_last_command_s": None if held is None or last_new is None else held["t"] - last_new["t"],
        "held_at_all": held is not None,
        "following_again_after_s": None if back is None else back["t"] - t_up,
        "oldest_command_followed_s": max(ages) if ages else None,
        "max_step_over_limit": max_step_ratio(window),
    }
