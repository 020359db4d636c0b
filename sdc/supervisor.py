"""Starting the rig's processes as separate OS processes, and stopping every one of them.

Each child runs ``python -m sdc <command> ...``, in its own process group, with a parent-death signal
(Linux ``PR_SET_PDEATHSIG``) so that even a ``kill -9`` of the supervisor takes its children down.
``stop()`` sends SIGTERM, waits, then SIGKILLs what is left: nothing stays behind.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except OSError:
        pass
    os.setpgrp()  # Ctrl-C in the terminal reaches the supervisor only; it stops the children in order


@dataclass
class Child:
    """One started process, with the stderr lines it printed so far."""

    name: str
    process: subprocess.Popen
    lines: list[str] = field(default_factory=list)
    ready: threading.Event = field(default_factory=threading.Event)


class Supervisor:
    """Starts ``sdc`` subcommands and stops them all (context manager)."""

    def __init__(self, *, echo: bool = True, log_dir: Path | None = None) -> None:
        self.children: list[Child] = []
        self.echo = echo
        self.log_dir = log_dir

    def start(self, name: str, *args: str, module: str = "sdc") -> Child:
        """Start ``python -m <module> <args>``; its stderr is read line by line (``ready`` set on the ready line)."""
        process = subprocess.Popen(
            [sys.executable, "-m", module, *args],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, bufsize=1,
            preexec_fn=_die_with_parent,
        )
        child = Child(name, process)
        threading.Thread(target=self._read, args=(child,), daemon=True, name=f"stderr-{name}").start()
        self.children.append(child)
        return child

    def _read(self, child: Child) -> None:
        log = open(self.log_dir / f"{child.name}.log", "a") if self.log_dir else None
        for line in child.process.stderr:
            child.lines.append(line.rstrip("\n"))
            if log:
                log.write(line)
                log.flush()
            if self.echo and (": ready (" in line or " ERROR" in line or "Traceback" in line):
                print(f"[{child.name}] {line.rstrip()}", file=sys.stderr, flush=True)
            if ": ready (" in line:  # after the echo: whoever waits for it prints after this child's line
                child.ready.set()
        if log:
            log.close()

    def wait_ready(self, timeout_s: float | None = None, *, progress=None, progress_every_s: float = 10.0) -> None:
        """Wait until every child printed its ready line; raise naming one that exited first.

        No fixed limit by default (``timeout_s`` None): the first start on a slow machine compiles the
        solver's kernels (minutes under load), so a live child is waited for, with ``progress(text)``
        (default: a line on stderr) every ``progress_every_s`` seconds naming who is still starting.
        """
        start = time.monotonic()
        next_report = start + progress_every_s
        report = progress or (lambda text: print(text, file=sys.stderr, flush=True))
        for child in self.children:
            while not child.ready.wait(0.1):
                if child.process.poll() is not None:
                    tail = "\n".join(child.lines[-15:])
                    raise RuntimeError(f"{child.name} exited with code {child.process.returncode} before it was ready:\n{tail}")
                now = time.monotonic()
                if timeout_s is not None and now - start > timeout_s:
                    raise RuntimeError(f"{child.name} was not ready within {timeout_s:.0f} s")
                if now >= next_report:
                    next_report = now + progress_every_s
                    waiting = [c.name for c in self.children if not c.ready.is_set()]
                    report(f"starting: waiting for {', '.join(waiting)} ({now - start:.0f} s"
                           + ("; the solver's first start compiles its kernels, cached afterwards" if "solver" in waiting else "")
                           + ")")

    def failed(self) -> list[Child]:
        """Children that exited on their own."""
        return [c for c in self.children if c.process.poll() is not None]

    def stop(self, timeout_s: float = 5.0) -> None:
        """SIGTERM every child (newest first), wait up to ``timeout_s``, then SIGKILL the rest."""
        for child in reversed(self.children):
            if child.process.poll() is None:
                child.process.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + timeout_s
        for child in self.children:
            try:
                child.process.wait(max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                child.process.kill()
                child.process.wait()

    def __enter__(self) -> "Supervisor":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
