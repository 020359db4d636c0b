"""Mocap backends: libmotioncapture trackers, replay of a CSV, a gizmo pose from the bus."""

from robot_bridge.mocap.backends.backend import MocapBackend
from robot_bridge.mocap.backends.gizmo import GizmoBackend
from robot_bridge.mocap.backends.motioncapture_tracker import TRACKER_KINDS, MotionCaptureTracker
from robot_bridge.mocap.backends.replay import ReplayBackend, load_replay_csv

__all__ = ["TRACKER_KINDS", "GizmoBackend", "MocapBackend", "MotionCaptureTracker", "ReplayBackend", "load_replay_csv"]
