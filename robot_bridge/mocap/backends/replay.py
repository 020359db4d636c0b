"""Replay of a recorded hand trajectory from a CSV file, at its recorded timing.

The file has this header line and one row per pose (comma-separated, ``#`` lines are comments)::

    t_s,x,y,z,qx,qy,qz,qw

``t_s`` is the time of the row (s, any origin, non-decreasing), ``x, y, z`` the position (m) and
``qx, qy, qz, qw`` the orientation (unit quaternion) in the mocap frame. A row whose pose fields are
empty or ``nan`` is an occluded frame (published as invalid). With ``loop`` the replay starts over
after the last row (the gap between the last and first row is one median row interval); otherwise
``read()`` returns None after the last row and the bridge publishes invalid samples.
"""

from __future__ import annotations

import csv
import math
import time
from pathlib import Path

import numpy as np

from bus.clock import now_ns
from bus.errors import WireError
from bus.wire import HandSample
from robot_bridge.mocap.backends.backend import MocapBackend, Report
from robot_bridge.mocap.errors import MocapError

HEADER = ("t_s", "x", "y", "z", "qx", "qy", "qz", "qw")
"""The required CSV header."""


def load_replay_csv(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """``(t_s (n,), pose (n, 7))`` of a replay file; pose rows of NaN are occluded frames."""
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise MocapError(f"replay file {path}: cannot read ({exc.strerror})") from None
    rows = [r for r in csv.reader(line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#"))]
    if not rows or tuple(c.strip() for c in rows[0]) != HEADER:
        raise MocapError(f"replay file {path}: first line must be the header {','.join(HEADER)}; got {','.join(rows[0]) if rows else 'nothing'}")
    times, poses = [], []
    for lineno, row in enumerate(rows[1:], start=2):
        if len(row) != len(HEADER):
            raise MocapError(f"replay file {path}: row {lineno} has {len(row)} fields; expected {len(HEADER)} ({','.join(HEADER)})")
        try:
            t = float(row[0])
            pose = [float(c) if c.strip() else math.nan for c in row[1:]]
        except ValueError:
            raise MocapError(f"replay file {path}: row {lineno} is not numeric: {','.join(row)}") from None
        if not math.isfinite(t) or (times and t < times[-1]):
            raise MocapError(f"replay file {path}: row {lineno}: t_s must be finite and non-decreasing; got {row[0]}")
        if any(math.isfinite(v) for v in pose) and not all(math.isfinite(v) for v in pose):
            raise MocapError(f"replay file {path}: row {lineno}: give all pose fields or none (an occluded frame)")
        times.append(t)
        poses.append(pose)
    if not times:
        raise MocapError(f"replay file {path}: no rows after the header")
    return np.array(times), np.array(poses).reshape(-1, 7)


class ReplayBackend(MocapBackend):
    """Replays ``path`` (see the module docstring) at its recorded timing, ``loop``-ed or once."""

    name = "replay"

    def __init__(self, path: Path, *, loop: bool = True, report: Report | None = None, clock=time.monotonic) -> None:
        super().__init__(report)
        self.path = Path(path)
        self.times, self.poses = load_replay_csv(self.path)
        self.loop = loop
        self._clock = clock
        self._start: float | None = None
        self._index = -1
        self._lap = 0
        intervals = np.diff(self.times)
        self._period = float(self.times[-1] - self.times[0] + (np.median(intervals) if len(intervals) else 0.01))
        for i, pose in enumerate(self.poses):
            if np.all(np.isfinite(pose)):
                try:
                    HandSample(seq=0, t_ns=0, valid=True, position=pose[:3], quaternion=pose[3:])
                except WireError as exc:
                    raise MocapError(f"replay file {path}: data row {i + 1}: {exc}") from None

    def connect(self) -> None:
        self._start = self._clock()
        self._index = -1
        self._lap = 0
        self.report("mocap.connected", f"replaying {self.path.name} ({len(self.times)} rows, {'looped' if self.loop else 'once'})")

    def close(self) -> None:
        self._start = None

    def read(self) -> HandSample | None:
        if self._start is None:
            return None
        elapsed = self._clock() - self._start
        lap = int(elapsed // self._period) if self.loop else 0
        local = elapsed - lap * self._period
        index = int(np.searchsorted(self.times - self.times[0], local, side="right")) - 1
        if (lap, index) == (self._lap, self._index) or index < 0:
            return None
        self._lap, self._index = lap, index
        pose = self.poses[index]
        if not np.all(np.isfinite(pose)):
            return HandSample.missing(seq=0, t_ns=now_ns())
        return HandSample(seq=0, t_ns=now_ns(), valid=True, position=pose[:3], quaternion=pose[3:])
