"""``sdc console`` as a process (no rig, no browser): it serves, warns off loopback, refuses a taken port,
and stops cleanly on SIGTERM."""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

from console_helpers import free_port
from helpers import LineReader

pytestmark = pytest.mark.integration  # a real `sdc console` process


def _console(tmp_path, *args):
    return subprocess.Popen([sys.executable, "-m", "sdc", "console", "--data", str(tmp_path / "s"), "--speech", "off",
                             "--zenoh-port", str(free_port()), *args],
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _wait_line(process, needle: str, timeout_s: float = 60.0) -> list[str]:
    reader = LineReader(process.stderr)
    if reader.wait_for(needle, timeout_s) is None:
        raise AssertionError(f"{needle!r} not printed within {timeout_s} s:\n{reader.text()}")
    return list(reader.lines)


def test_console_serves_warns_and_stops(tmp_path):
    port = free_port(pair=True)
    process = _console(tmp_path, "--port", str(port), "--host", "0.0.0.0")
    try:
        lines = _wait_line(process, "sdc console: ready")
        assert any("no authentication" in line for line in lines)
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=10) as response:
            assert response.status == 200
        with urllib.request.urlopen(f"http://127.0.0.1:{port + 1}/", timeout=10) as response:
            assert response.status == 200
    finally:
        process.send_signal(signal.SIGTERM)
        try:
            code = process.wait(30)
        finally:
            if process.poll() is None:
                process.kill()
                process.wait(10)
        assert code == 0
    assert (tmp_path / "s" / "session.sqlite3").is_file()


def test_console_refuses_a_port_in_use(tmp_path):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        process = _console(tmp_path, "--port", str(port), "--participant-port", "0")
        _, err = process.communicate(timeout=60)
    assert process.returncode == 2 and f"port {port} is in use" in err, err
