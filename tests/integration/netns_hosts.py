"""Simulated hosts for tests: network namespaces joined by veth pairs on a bridge (needs root).

    with simulated_hosts("abc") as (hosts, bridge_address):   # {"a": Host(ns, veth, address), ...}
        subprocess.Popen(hosts["a"].run(sys.executable, "child.py"))
        hosts["a"].link_down(); hosts["a"].link_up()

The bridge itself has an address (``bridge_address``), so this process reaches every host.
Names are made from this process's id, so two test runs at once do not collide.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
from dataclasses import dataclass


def ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(["ip", *args], capture_output=True, text=True, check=check)


def unavailable() -> str | None:
    """Why simulated hosts cannot be made here (None: they can)."""
    if os.geteuid() != 0:
        return "needs root (ip netns, veth, bridge)"
    if shutil.which("ip") is None:
        return "needs iproute2's ip"
    probe = f"sdcp{os.getpid()}"
    if ip("netns", "add", probe, check=False).returncode != 0:
        return "ip netns add failed (no CAP_SYS_ADMIN/CAP_NET_ADMIN?)"
    ip("netns", "del", probe, check=False)
    return None


@dataclass(frozen=True)
class Host:
    ns: str
    veth: str
    """The host's end of its cable, in this namespace: down = the link is out."""
    address: str

    def run(self, *argv: str) -> list[str]:
        """``argv`` run inside this host's namespace."""
        return ["ip", "netns", "exec", self.ns, *argv]

    def link_down(self) -> None:
        ip("link", "set", self.veth, "down")

    def link_up(self) -> None:
        ip("link", "set", self.veth, "up")


@contextlib.contextmanager
def simulated_hosts(names: str):
    tag = f"{os.getpid() % 100000}"
    subnet = f"10.{213 + os.getpid() % 20}.{os.getpid() % 250}"
    bridge = f"sdcbr{tag}"
    hosts: dict[str, Host] = {}
    try:
        ip("link", "add", bridge, "type", "bridge")
        ip("addr", "add", f"{subnet}.254/24", "dev", bridge)
        ip("link", "set", bridge, "up")
        for i, name in enumerate(names, start=1):
            host = Host(f"sdc{tag}{name}", f"sdv{tag}{name}", f"{subnet}.{i}")
            ip("netns", "add", host.ns)
            hosts[name] = host
            ip("link", "add", host.veth, "type", "veth", "peer", "name", "eth0", "netns", host.ns)
            ip("link", "set", host.veth, "master", bridge, "up")
            ip("-n", host.ns, "addr", "add", f"{host.address}/24", "dev", "eth0")
            ip("-n", host.ns, "link", "set", "eth0", "up")
            ip("-n", host.ns, "link", "set", "lo", "up")
        yield hosts, f"{subnet}.254"
    finally:
        for host in hosts.values():
            ip("link", "del", host.veth, check=False)
            ip("netns", "del", host.ns, check=False)
        ip("link", "del", bridge, check=False)

