"""A headless experimenter: runs a condition's trials on the rig over the bus and prints what happened.

``sdc demo --headless`` runs this (``sdc demo`` without it serves the console instead): per trial, reset
the arm to the task's start, start the trial, wait for ``trial.completed`` (or the study's time
limit, then stop it), print one line.
"""

from __future__ import annotations

import queue
import time

from bus import Event, RigKeys, TrialControl, WireError
from bus.heartbeat import Heartbeat
from bus.transport import Transport
from studies import Study


def wait_for_rig(transport: Transport, keys: RigKeys, timeout_s: float = 30.0) -> None:
    """Wait until the solver, the Hubo bridge and the mocap bridge are alive on the bus (RuntimeError if not)."""
    from bus.liveliness import LivelinessMonitor

    with LivelinessMonitor(transport, keys) as monitor:
        for role, name in (("solver", "main"), ("hubo", "arm"), ("mocap", "hand")):
            if not monitor.wait_for(role, name, timeout_s):
                raise RuntimeError(f"{role}/{name} is not alive on the bus after {timeout_s:.0f} s")


class DemoDriver:
    """Sends trial control and waits for the rig's events."""

    def __init__(self, transport: Transport, keys: RigKeys, study: Study, *, print_fn=print) -> None:
        self.transport = transport
        self.keys = keys
        self.study = study
        self.print = print_fn
        self.events: queue.Queue[Event] = queue.Queue()
        self._sub = transport.subscribe(keys.events, self._on_event)
        # The solver moves the arm only for a requester that is alive on the bus (issue 11).
        self._token = transport.declare_liveliness(keys.alive("server", "demo-driver"))
        self._heartbeat = Heartbeat(transport, keys, "server", "demo-driver")  # a hang is noticed in ~0.12 s, not the lease

    def _on_event(self, key: str, payload: bytes) -> None:
        try:
            self.events.put(Event.from_bytes(payload))
        except WireError:
            pass

    def _send(self, **fields) -> None:
        self.transport.publish(self.keys.trial_control, TrialControl(source="server/demo-driver", **fields).to_bytes())

    def _wait(self, kinds: set[str], timeout_s: float, stop) -> Event | None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not stop.is_set():
            try:
                event = self.events.get(timeout=0.1)
            except queue.Empty:
                continue
            if event.kind in ("segment.complete", "edge.hit", "solver.hold", "solver.resume", "peer.lost", "peer.silent", "peer.heard", "hubo.hold"):
                self.print(f"  {event.source:12s} {event.kind:18s} {event.message}")
            if event.kind in kinds:
                return event
        return None

    def wait_for_rig(self, timeout_s: float = 30.0) -> None:
        """Wait until the solver, the Hubo bridge and the mocap bridge are alive on the bus."""
        wait_for_rig(self.transport, self.keys, timeout_s)

    def run_trial(self, task: str, condition: str, trial: int, seed: int, stop) -> dict | None:
        """Reset, start, wait; returns what happened (completed, time s, edge hits), None if stopped."""
        deadline = time.monotonic() + 30.0
        while True:  # the solver refuses a reset until it has seen the arm's state
            self._send(action="reset", task=task)
            got = self._wait({"robot.reset_done", "control.rejected"}, 10.0, stop)
            if got is not None and got.kind == "robot.reset_done":
                break
            if stop.is_set():
                return None
            if time.monotonic() > deadline:
                raise RuntimeError("the solver did not reset the arm within 30 s" + (f": {got.message}" if got else ""))
            time.sleep(0.3)
        setting = self.study.trial_setting(condition, trial)
        self.print(f"{task} trial {trial} ({condition}: {setting.controller} {setting.params() or ''})")
        t0 = time.monotonic()
        self._send(action="start", task=task, trial=trial, condition=condition, parameters={"seed": float(seed)})
        limit = self.study.model.trial_time_limit_s
        # trial.interrupted: a process the trial needs was lost; the solver commands nothing any more, so
        # waiting on would only sit out the time limit
        done = self._wait({"trial.completed", "trial.stopped", "trial.interrupted"}, limit, stop)
        elapsed = time.monotonic() - t0
        if done is None or done.kind != "trial.completed":
            self._send(action="stop")
        if stop.is_set():
            return None
        result = {
            "task": task, "trial": trial, "condition": condition,
            "completed": done is not None and done.kind == "trial.completed",
            "time_s": round(min(elapsed, limit), 2),
            "edge_hits": (done.detail.get("edge_hits", 0) if done is not None else 0),
            "interrupted": (str(done.detail.get("reason", done.message)) if done is not None and done.kind == "trial.interrupted" else None),
        }
        outcome = "completed" if result["completed"] else (f"interrupted ({result['interrupted']})" if result["interrupted"] else "not completed")
        self.print(f"  -> {outcome} in {result['time_s']} s"
                   + (f", {result['edge_hits']} edge hits" if self.study.task(task).edge_band else ""))
        return result

    def close(self) -> None:
        self._sub.close()
        self._heartbeat.close()
        self._token.close()
