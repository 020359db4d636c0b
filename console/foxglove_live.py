"""The running rig in Foxglove, live: a Foxglove WebSocket server (``foxglove-sdk``) beside the console.

    live = FoxgloveLive("127.0.0.1", 8765)     # Foxglove: Open connection > Foxglove WebSocket > ws://127.0.0.1:8765
    live.show_task(study, "toy_on_peg")
    live.robot(joint_state); live.solver(solver_state)
    live.close()

It serves the same channels, schemas and messages as a trial log's Foxglove channels
(:class:`server.foxglove_log.FoxgloveScene`: ``/tf``, ``/foxglove/robot``, ``/foxglove/task``,
``/foxglove/solver``), so a 3D panel set up for a log shows the live rig too. The arm's and the task's
scene are resent every :data:`RESEND_S` seconds for a client that connects later. Binds loopback by
default (the protocol has no authentication).
"""

from __future__ import annotations

import time

from server.foxglove_log import FOXGLOVE_CHANNELS, FoxgloveScene

RESEND_S = 2.0
"""The arm's and the task's scene (sent once in a log) are resent this often (s) for late clients."""


class FoxgloveLive:
    """See the module docstring. ``port`` 0 picks a free port (:attr:`port` says which)."""

    def __init__(self, host: str = "127.0.0.1", port: int = 8765) -> None:
        import foxglove
        from foxglove import Channel, Schema

        self.context = foxglove.Context()
        self.server = foxglove.start_server(name="sdc rig", host=host, port=port, context=self.context)
        self.channels = {spec.topic: Channel(spec.topic, schema=Schema(name=spec.schema_name, encoding="jsonschema",
                                                                       data=spec.schema_bytes()),
                                             message_encoding="json", context=self.context)
                         for spec in FOXGLOVE_CHANNELS}
        self.scene = FoxgloveScene()
        self.task: str | None = None
        self._next_resend = 0.0

    @property
    def port(self) -> int:
        return self.server.port

    def show_task(self, study, task: str | None) -> None:
        """The task whose objects and goals are drawn (a no-op for the one shown)."""
        if task == self.task:
            return
        self.task = task
        known = task in study.task_names
        self.scene = FoxgloveScene(task=study.task(task) if known else None, segments=study.segments(task) if known else ())
        self._next_resend = 0.0

    def _log(self, pairs, t_ns: int) -> None:
        for spec, message in pairs:
            self.channels[spec.topic].log(message, log_time=t_ns)

    def tick(self, now: float | None = None) -> None:
        """Resend the arm's and the task's scene when due."""
        now = time.monotonic() if now is None else now
        if now >= self._next_resend:
            self._next_resend = now + RESEND_S
            self._log(self.scene.initial(time.time_ns()), time.time_ns())

    def robot(self, state) -> None:
        """A :class:`bus.JointState`: the link frames on ``/tf``."""
        t = time.time_ns()
        self._log(self.scene.on_message("robot/state", {"q": list(map(float, state.q)), "gripper": float(state.gripper)}, t), t)

    def solver(self, state) -> None:
        """A :class:`bus.SolverState`: curves, particles, hand, command and goal on ``/foxglove/solver``."""
        t = time.time_ns()
        message = {"ideal": state.ideal.tolist(), "curve": state.curve.tolist(), "particles": state.particles.tolist(),
                   "hand": None if state.hand is None else state.hand.tolist(),
                   "projection": None if state.projection is None else state.projection.tolist(), "segment": state.segment}
        self._log(self.scene.on_message("solver/state", message, t), t)

    def close(self) -> None:
        self.server.stop()
