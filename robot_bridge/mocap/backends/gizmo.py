"""A hand pose set from the outside, e.g. a gizmo dragged in the console.

Another process publishes a :class:`bus.wire.HandSample` (binary) on ``sdc/<rig>/mocap/gizmo``; the
backend reports that pose, stamped afresh, until a new one arrives. ``valid=False`` on the gizmo key
makes the hand invalid (as if occluded). Before the first pose it reports nothing (the bridge then
publishes invalid samples). A payload that fails to decode is rejected with a logged reason.
"""

from __future__ import annotations

import threading

from bus.clock import now_ns
from bus.keys import RigKeys
from bus.reporter import EventReporter
from bus.transport import Transport
from bus.errors import WireError
from bus.wire import HandSample
from robot_bridge.mocap.backends.backend import MocapBackend, Report


class GizmoBackend(MocapBackend):
    """Hand poses from ``keys.mocap_gizmo`` on ``transport``."""

    name = "gizmo"

    def __init__(self, transport: Transport, keys: RigKeys, *, reporter: EventReporter | None = None, report: Report | None = None) -> None:
        super().__init__(report or (reporter.event if reporter else None))
        self.transport = transport
        self.keys = keys
        self.reporter = reporter
        self._lock = threading.Lock()
        self._pose: HandSample | None = None
        self._sub = None

    def connect(self) -> None:
        if self._sub is None:
            self._sub = self.transport.subscribe(self.keys.mocap_gizmo, self._on_pose)

    def close(self) -> None:
        if self._sub is not None:
            self._sub.close()
            self._sub = None

    def _on_pose(self, key: str, payload: bytes) -> None:
        try:
            pose = HandSample.from_bytes(payload)
        except WireError as exc:
            if self.reporter is not None:
                self.reporter.rejected(key, str(exc))
            return
        with self._lock:
            self._pose = pose

    def set_pose(self, sample: HandSample) -> None:
        """Set the pose directly (same process)."""
        with self._lock:
            self._pose = sample

    def read(self) -> HandSample | None:
        with self._lock:
            pose = self._pose
        if pose is None:
            return None
        if not pose.valid:
            return HandSample.missing(seq=0, t_ns=now_ns())
        return HandSample(seq=0, t_ns=now_ns(), valid=True, position=pose.position, quaternion=pose.quaternion)
