"""Helpers of the bridge tests: free ports, polling, recorders and lab processes that always get cleaned up."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

from helpers import Recorder, free_port, wait_until  # noqa: F401 - re-exported to the bridge tests

READY_TIMEOUT_S = 30.0
"""How long a process may take to print its ready line (s); the CLI imports the solver (~1-4 s here)."""


class LabProcess:
    """``python -m sdc <args>`` with its stderr collected; :meth:`stop` kills it and waits."""

    def __init__(self, *args: str) -> None:
        self.args = args
        self.lines: list[str] = []
        self.ready_line: str | None = None
        self._ready = threading.Event()
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        env.pop("SDC_RIG_CONFIG", None)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "sdc", *args], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE, text=True, env=env,
        )
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.proc.stderr:
            self.lines.append(line.rstrip("\n"))
            if ": ready (" in line and self.ready_line is None:
                self.ready_line = line
                self._ready.set()

    def wait_ready(self, timeout_s: float = READY_TIMEOUT_S) -> "LabProcess":
        if not self._ready.wait(timeout_s):
            self.stop()
            raise AssertionError(f"sdc {' '.join(self.args)} not ready after {timeout_s} s; stderr:\n" + "\n".join(self.lines[-30:]))
        return self

    @property
    def alive(self) -> bool:
        return self.proc.poll() is None

    def log_contains(self, text: str) -> bool:
        return any(text in line for line in list(self.lines))

    def kill9(self) -> None:
        self.proc.send_signal(signal.SIGKILL)

    def stop(self, sig=signal.SIGTERM, timeout_s: float = 5.0) -> int:
        """Ask it to stop (``sig``), kill it if it does not within ``timeout_s``; returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
        code = self.proc.wait(5.0)
        self._reader.join(2.0)
        return code


class ProcessPool:
    """Starts lab processes and stops every one of them at teardown (use as a fixture)."""

    def __init__(self) -> None:
        self.processes: list[LabProcess] = []

    def start(self, *args: str) -> LabProcess:
        proc = LabProcess(*args)
        self.processes.append(proc)
        return proc

    def close(self) -> None:
        for proc in self.processes:
            try:
                proc.stop()
            except Exception:  # noqa: BLE001 - keep cleaning up the others
                proc.proc.kill()
                proc.proc.wait(5.0)
