"""The mocap bridge and its sibling backends, chosen by config (``mocap.backend``).

    from robot_bridge.mocap import MocapBridge, make_mocap_backend, BackendContext
"""

from robot_bridge.mocap.backends import (
    TRACKER_KINDS,
    GizmoBackend,
    MocapBackend,
    MotionCaptureTracker,
    ReplayBackend,
    load_replay_csv,
)
from robot_bridge.mocap.bridge import MocapBridge
from robot_bridge.mocap.errors import MocapError
from robot_bridge.mocap.factory import BACKENDS, BackendContext, make_mocap_backend, register_backend

__all__ = [
    "BACKENDS",
    "TRACKER_KINDS",
    "BackendContext",
    "GizmoBackend",
    "MocapBackend",
    "MocapBridge",
    "MocapError",
    "MotionCaptureTracker",
    "ReplayBackend",
    "load_replay_csv",
    "make_mocap_backend",
    "register_backend",
]
