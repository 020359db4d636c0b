"""Network namespaces for the fault suite: one per host, each behind a relay namespace, joined by a bridge.

    lab = NetLab(); lab.up()                 # root and CAP_NET_ADMIN; lab.down() removes everything
    lab.relay("hubo", down=True)             # the robot's link (relay.py's commands)
    p = lab.spawn("hubo", "hubo", [python, "-m", "sdc", "hubo", ...])

Layout (``k`` = the host's number in :data:`HOSTS`; 10.213.x.0/24 exists only inside these namespaces)::

    host ns  <tag>h<k>: eth0 10.213.(10+k).2  --veth--  link ns <tag>l<k>: 10.213.(10+k).1, relay.py
    link ns  <tag>l<k>: 10.213.0.(10+k)       --veth--  bridge ns <tag>br: bridge br0

The link namespaces do not forward IP, so a host reaches the others only through its relay: every
Zenoh link between hosts i and j crosses relay i and relay j, and a fault on host i's relay is a fault
on every link of host i (``{"down": true}`` pulls its cable). Host k's Zenoh listens on
``tcp/10.213.(10+k).2:PORT``; it reaches host j at ``via(k, j)`` = ``tcp/10.213.(10+k).1:(7500+j)``,
which its relay forwards to relay j's front ``10.213.0.(10+j):PORT``, forwarded to host j.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

HOSTS = {"solver": 1, "hubo": 2, "mocap": 3, "server": 4, "router": 5}
PORT = 17447
"""Zenoh's port inside the namespaces (not the default 7447, in no namespace shared with anyone)."""
HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent


def why_not() -> str | None:
    """None if this process can build the lab; else why not (root, CAP_NET_ADMIN, ip, netns)."""
    if sys.platform != "linux":
        return "network namespaces need Linux"
    if os.geteuid() != 0:
        return "the fault suite needs root (ip netns, veth pairs and a bridge); run it as root, as CI does"
    if shutil.which("ip") is None:
        return "the fault suite needs the ip command (Debian package iproute2)"
    probe = f"s11probe{os.getpid() % 100000}"
    done = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True)
    if done.returncode != 0:
        return f"ip netns add failed (CAP_NET_ADMIN missing?): {done.stderr.strip()}"
    subprocess.run(["ip", "netns", "del", probe], capture_output=True)
    return None


def _ip(*args: str, ns: str | None = None) -> None:
    cmd = (["ip", "-n", ns] if ns else ["ip"]) + list(args)
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {done.stderr.strip()}")


class Proc:
    """A process in a namespace; its merged stdout/stderr lines are kept; ``ready`` once a line contains ``marker``."""

    def __init__(self, name: str, popen: subprocess.Popen, marker: str, log: Path) -> None:
        self.name = name
        self.popen = popen
        self.marker = marker
        self.lines: list[str] = []
        self.ready = threading.Event()
        self.log = log
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        with open(self.log, "a") as log:
            for line in self.popen.stdout:
                self.lines.append(line.rstrip("\n"))
                log.write(line)
                if self.marker in line:
                    self.ready.set()

    def wait_ready(self, timeout_s: float = 90.0) -> "Proc":
        deadline = time.monotonic() + timeout_s
        while not self.ready.wait(0.1):
            if self.popen.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"{self.name} not ready (exit {self.popen.poll()}):\n" + "\n".join(self.lines[-20:]))
        return self

    def send(self, line: str) -> None:
        self.popen.stdin.write(line + "\n")
        self.popen.stdin.flush()

    def wait_line(self, predicate, timeout_s: float, after: int = 0) -> str | None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for line in self.lines[after:]:
                if predicate(line):
                    return line
            if self.popen.poll() is not None:
                return None
            time.sleep(0.02)
        return None

    def signal(self, sig: int) -> float:
        """Send ``sig``; returns the monotonic time (s) it was sent."""
        t = time.monotonic()
        os.kill(self.popen.pid, sig)
        return t

    def stop(self) -> None:
        if self.popen.poll() is None:
            try:
                os.kill(self.popen.pid, signal.SIGCONT)
                self.popen.terminate()
                self.popen.wait(5)
            except (subprocess.TimeoutExpired, ProcessLookupError):
                self.popen.kill()
                self.popen.wait()


class NetLab:
    """The namespaces, links and relays of one fault-suite run (see the module docstring)."""

    def __init__(self, workdir: Path, tag: str | None = None) -> None:
        self.tag = tag or f"s11{os.getpid() % 10000}"
        self.workdir = workdir
        self.procs: list[Proc] = []
        self.relays: dict[str, Proc] = {}
        self.namespaces: list[str] = []

    def host_ns(self, host: str) -> str:
        return f"{self.tag}h{HOSTS[host]}"

    def addr(self, host: str) -> str:
        return f"10.213.{10 + HOSTS[host]}.2"

    def listen(self, host: str) -> str:
        return f"tcp/{self.addr(host)}:{PORT}"

    def via(self, host: str, peer: str) -> str:
        return f"tcp/10.213.{10 + HOSTS[host]}.1:{7500 + HOSTS[peer]}"

    def up(self) -> "NetLab":
        br = f"{self.tag}br"
        self._ns(br)
        _ip("link", "add", "br0", "type", "bridge", ns=br)
        _ip("link", "set", "br0", "up", ns=br)
        for host, k in HOSTS.items():
            h, link = self.host_ns(host), f"{self.tag}l{k}"
            self._ns(h)
            self._ns(link)
            # host <-> its link namespace
            _ip("link", "add", "eth0", "netns", h, "type", "veth", "peer", "name", "up0", "netns", link, ns=h)
            _ip("addr", "add", f"10.213.{10 + k}.2/24", "dev", "eth0", ns=h)
            _ip("link", "set", "eth0", "up", ns=h)
            _ip("addr", "add", f"10.213.{10 + k}.1/24", "dev", "up0", ns=link)
            _ip("link", "set", "up0", "up", ns=link)
            # link namespace <-> the bridge
            _ip("link", "add", "br0p", "netns", link, "type", "veth", "peer", "name", f"p{k}", "netns", br, ns=link)
            _ip("addr", "add", f"10.213.0.{10 + k}/24", "dev", "br0p", ns=link)
            _ip("link", "set", "br0p", "up", ns=link)
            _ip("link", "set", f"p{k}", "master", "br0", ns=br)
            _ip("link", "set", f"p{k}", "up", ns=br)
            forwards = [f"10.213.0.{10 + k}:{PORT}=10.213.{10 + k}.2:{PORT}"]
            forwards += [f"10.213.{10 + k}.1:{7500 + j}=10.213.0.{10 + j}:{PORT}" for other, j in HOSTS.items() if other != host]
            relay = self._spawn_in(link, f"relay-{host}", [sys.executable, str(HERE / "relay.py"), *forwards], "ready")
            self.relays[host] = relay.wait_ready(20)
        return self

    def _ns(self, name: str) -> None:
        _ip("netns", "add", name)
        self.namespaces.append(name)
        _ip("link", "set", "lo", "up", ns=name)

    def relay(self, host: str, **command) -> float:
        """Apply a relay command on ``host``'s link; returns the monotonic time (s) it took effect."""
        relay = self.relays[host]
        n = len(relay.lines)
        relay.send(json.dumps(command))
        line = relay.wait_line(lambda l: l.startswith("ok "), 5.0, after=n)
        if line is None:
            raise RuntimeError(f"relay {host} did not take {command}")
        return float(line.rsplit(" ", 1)[1])

    def _spawn_in(self, ns: str, name: str, argv: list[str], marker: str) -> Proc:
        env = {**os.environ, "PYTHONPATH": str(ROOT), "PYTHONUNBUFFERED": "1"}
        popen = subprocess.Popen(["ip", "netns", "exec", ns, *argv], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True, bufsize=1, env=env, cwd=str(ROOT))
        proc = Proc(name, popen, marker, self.workdir / f"{name}.log")
        self.procs.append(proc)
        return proc

    def spawn(self, host: str, name: str, argv: list[str], marker: str = "ready") -> Proc:
        """Start ``argv`` in ``host``'s namespace (``python -m sdc ...`` or a script)."""
        return self._spawn_in(self.host_ns(host), name, argv, marker)

    def down(self) -> None:
        for proc in reversed(self.procs):
            proc.stop()
        for ns in reversed(self.namespaces):
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)
        self.namespaces.clear()
