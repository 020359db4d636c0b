"""Measures the recording importers and the replay seam on the corpus (tests/data/recordings).

    PYTHONPATH=. .venv/bin/python scripts/measure_recordings.py

Per file: frames, occluded frames, and the largest position (m) and rotation (rad) difference from the
generator's trajectory. Then the looped replay's step at its seam, without re-anchoring (the old
replay: it jumped back to the file's first row) and with it, next to the largest step anywhere.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from recording_corpus import CORPUS, make_recordings  # noqa: E402

from robot_bridge.mocap import ReplayBackend  # noqa: E402
from robot_bridge.mocap.recordings import load_recording  # noqa: E402

FILES = ("hand_truth.csv", "hand_qualisys_6d.tsv", "hand_nexus.csv", "hand.c3d", "hand_motive.csv", "hand_motive_euler_m.csv")


class _Clock:
    t = 0.0

    def __call__(self) -> float:
        return self.t


def seam_steps(re_anchor: bool) -> tuple[float, float]:
    """(largest step at the two seams of two laps, largest step anywhere) of the looped replay (m)."""
    t, _, _ = make_recordings.truth()
    period = float(t[-1]) + 0.01
    clock = _Clock()
    replay = ReplayBackend(CORPUS / "hand_truth.csv", loop=True, clock=clock)
    if not re_anchor:
        replay._re_anchor = lambda: None  # noqa: SLF001 - what the replay did before issue 12
    replay.connect()
    previous, steps = None, []
    for k in range(int(2 * period / 0.01) + 300):
        clock.t = k * 0.01 + 1e-9
        s = replay.read()
        if s is None:
            continue
        if s.valid and previous is not None and previous.valid:
            steps.append((clock.t, float(np.linalg.norm(s.position - previous.position))))
        previous = s
    seam = [d for ts, d in steps if any(abs(ts - m * period) < 0.03 for m in (1, 2))]
    return max(seam), max(d for _, d in steps)


def main() -> int:
    t, pose, valid = make_recordings.truth()
    for name in FILES:
        r = load_recording(CORPUS / name, body="hand")
        ok = r.valid
        if not np.array_equal(ok, valid):
            print(f"{name}: occluded frames differ from the truth's")
            return 1
        dp = np.abs(r.pose[ok, :3] - pose[valid, :3]).max()
        da = (Rotation.from_quat(r.pose[ok, 3:]) * Rotation.from_quat(pose[valid, 3:]).inv()).magnitude().max()
        print(f"{name:26s} {r.source:28s} frames {len(r)}, occluded {int((~ok).sum())}, max |dp| {dp:.1e} m, max angle {da:.1e} rad")
    for re_anchor in (False, True):
        seam, anywhere = seam_steps(re_anchor)
        print(f"{'re-anchored seam' if re_anchor else 'old seam        '}: step {seam:.4f} m (largest step anywhere {anywhere:.4f} m)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
