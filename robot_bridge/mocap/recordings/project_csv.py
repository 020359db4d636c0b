"""The project's hand-recording CSV: what the replay backend plays, ``sdc import`` writes and ``sdc record`` records.

    # sdc hand recording
    # source: qualisys-tsv hand.tsv, body 'hand'
    # units: position m (source mm x 0.001), time s from the first frame
    t_s,x,y,z,qx,qy,qz,qw
    0.000,0.41,-0.22,0.05,0,0,0,1
    0.010,,,,,,,

``#`` lines are comments (the header says where the data came from and which conventions were
applied). ``t_s`` is the time of the row (s, any origin, non-decreasing), ``x, y, z`` the position (m)
and ``qx, qy, qz, qw`` the orientation (unit quaternion, body -> mocap frame). A row whose pose fields
are all empty (or ``nan``) is an occluded frame: an invalid sample, never a zero pose.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Iterable

import numpy as np

from robot_bridge.mocap.recordings.recording import QUATERNION_TOLERANCE, Recording, RecordingError

HEADER = ("t_s", "x", "y", "z", "qx", "qy", "qz", "qw")
"""The required column header."""
MAGIC_COMMENT = "# sdc hand recording"
"""The first line the project writes (readers do not require it)."""


def read_project_csv(path: Path) -> Recording:
    """The recording in ``path`` (see the module docstring); RecordingError names the line and what is allowed."""
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{path}: cannot read ({getattr(exc, 'strerror', None) or exc})") from None
    notes: list[str] = []
    header_line = None
    times: list[float] = []
    poses: list[list[float]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            note = stripped.lstrip("#").strip()
            if note and stripped != MAGIC_COMMENT and header_line is None:
                notes.append(note)
            continue
        row = next(csv.reader([line]))
        if header_line is None:
            if tuple(c.strip() for c in row) != HEADER:
                raise RecordingError(f"{path} line {lineno}: the first line that is not a # comment must be the header "
                                     f"{','.join(HEADER)}; got {stripped[:80]}")
            header_line = lineno
            continue
        times_pose = _row(path, lineno, row, times[-1] if times else None)
        times.append(times_pose[0])
        poses.append(times_pose[1])
    if header_line is None:
        raise RecordingError(f"{path}: no header line {','.join(HEADER)} (and no rows)")
    if not times:
        raise RecordingError(f"{path}: no rows after the header (line {header_line})")
    return Recording(np.array(times), np.array(poses), source="sdc-csv", body=path.stem, notes=tuple(notes))


def _row(path: Path, lineno: int, row: list[str], previous_t: float | None) -> tuple[float, list[float]]:
    if len(row) != len(HEADER):
        raise RecordingError(f"{path} line {lineno}: {len(row)} fields; expected {len(HEADER)} ({','.join(HEADER)})")
    try:
        t = float(row[0])
    except ValueError:
        raise RecordingError(f"{path} line {lineno} column 1 (t_s): not numeric: {row[0]!r}") from None
    if not math.isfinite(t) or (previous_t is not None and t < previous_t):
        raise RecordingError(f"{path} line {lineno} column 1 (t_s): t_s must be finite and non-decreasing; got {row[0]}")
    pose = []
    for col, cell in enumerate(row[1:], start=2):
        try:
            pose.append(float(cell) if cell.strip() else math.nan)
        except ValueError:
            raise RecordingError(f"{path} line {lineno} column {col} ({HEADER[col - 1]}): not numeric: {cell!r}; "
                                 "allowed: a number, or all pose fields empty/nan for an occluded frame") from None
    finite = [math.isfinite(v) for v in pose]
    if any(finite) and not all(finite):
        raise RecordingError(f"{path} line {lineno}: give all pose fields or none (an occluded frame)")
    if all(finite):
        norm = math.sqrt(sum(v * v for v in pose[3:]))
        if abs(norm - 1.0) > QUATERNION_TOLERANCE:
            raise RecordingError(f"{path} line {lineno} columns 5-8 (qx,qy,qz,qw): not a unit quaternion (norm {norm:.6g}); "
                                 f"allowed: norm 1 within {QUATERNION_TOLERANCE}")
    return t, pose


def header_lines(notes: Iterable[str]) -> list[str]:
    """The comment header of a project CSV: the magic line and one ``# note`` per note."""
    return [MAGIC_COMMENT, *(f"# {n}" for n in notes)]


def format_row(t_s: float, pose) -> str:
    """One data row; a pose of NaN (or None) is written as an occluded frame (empty fields)."""
    if pose is None or not np.all(np.isfinite(pose)):
        return f"{t_s:.6f},,,,,,,"
    x, y, z, qx, qy, qz, qw = (float(v) for v in pose)
    return f"{t_s:.6f},{x:.7f},{y:.7f},{z:.7f},{qx:.8f},{qy:.8f},{qz:.8f},{qw:.8f}"


def project_csv_text(recording: Recording, origin: str | None = None) -> str:
    """``recording`` as the project's CSV (header comments from its notes, then the header and the rows);
    ``origin``: the file it was read from, named in the header."""
    valid = recording.valid
    notes = [
        f"source: {recording.source}{' ' + origin if origin else ''}, body {recording.body!r}",
        *recording.notes,
        f"frames: {len(recording)} ({int((~valid).sum())} occluded, written as empty pose fields)"
        + (f", rate {recording.rate_hz:g} Hz" if recording.rate_hz else ""),
    ]
    lines = header_lines(notes) + [",".join(HEADER)]
    lines += [format_row(float(t), p) for t, p in zip(recording.t_s, recording.pose)]
    return "\n".join(lines) + "\n"
