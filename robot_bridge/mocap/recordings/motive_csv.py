"""OptiTrack Motive's CSV export (format version 1.2x):

    Format Version,1.23,Take Name,...,Export Frame Rate,120,...,Rotation Type,Quaternion,Length Units,Millimeters,Coordinate Space,Global
    (blank)
    ,Type,Rigid Body,Rigid Body,...        <- older versions put Type/Name/ID in the first column
    ,Name,hand,hand,...
    ,ID,1,1,...
    ,,Rotation,Rotation,Rotation,Rotation,Position,Position,Position,Mean Marker Error
    Frame,Time (Seconds),X,Y,Z,W,X,Y,Z,
    0,0.000000,0.0,0.0,0.0,1.0,410.2,50.3,220.1,0.0002

``Rotation Type`` is ``Quaternion`` (X, Y, Z, W) or an Euler order such as ``XYZ`` (three angles in
degrees, read as rotations about the moving axes in that order, as NatNet's samples convert them);
``Length Units`` Meters, Centimeters or Millimeters. Motive's global frame is Y up; the importer turns
it to Z up ((x, y, z) -> (x, -z, y), +90 deg about X) unless ``keep_frame``. Occluded frames have
empty cells.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from robot_bridge.mocap.recordings.cells import cell, pick_body
from robot_bridge.mocap.recordings.recording import Recording, RecordingError
from robot_bridge.mocap.recordings.units import metres_per, y_up_to_z_up

FORMAT = "optitrack-motive-csv"
EULER_ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")


def looks_like_motive(first_line: str) -> bool:
    return first_line.startswith("Format Version,")


def read_motive_csv(path: Path, body: str | None = None, *, keep_frame: bool = False) -> Recording:
    """The rigid body ``body`` (the only one when None) of a Motive CSV export, in a Z-up frame unless ``keep_frame``."""
    path = Path(path)
    try:
        rows = list(csv.reader(path.read_text().splitlines()))
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{path}: cannot read ({getattr(exc, 'strerror', None) or exc})") from None
    if not rows or not rows[0] or rows[0][0] != "Format Version":
        raise RecordingError(f"{path} line 1: a Motive CSV starts with 'Format Version,...' (export with the header on)")
    meta = {rows[0][i].strip(): rows[0][i + 1].strip() for i in range(0, len(rows[0]) - 1, 2)}
    axis_at = next((i for i, r in enumerate(rows) if len(r) > 1 and r[0].strip() == "Frame" and r[1].strip().startswith("Time")), None)
    if axis_at is None or axis_at < 2:
        raise RecordingError(f"{path}: no column line 'Frame,Time (Seconds),X,Y,Z,...'")
    labels = {}
    for r in rows[1:axis_at]:
        for k in (0, 1):
            if len(r) > k and r[k].strip() in ("Type", "Name", "ID"):
                labels[r[k].strip()] = [c.strip() for c in r]
    if "Type" not in labels or "Name" not in labels:
        raise RecordingError(f"{path}: no Type and Name rows above line {axis_at + 1}")
    component = [c.strip() for c in rows[axis_at - 1]]
    axis = [c.strip() for c in rows[axis_at]]
    types, names = labels["Type"], labels["Name"]
    bodies = list(dict.fromkeys(n for t, n in zip(types, names) if t == "Rigid Body" and n))
    name = pick_body(path, body, bodies, "rigid body")
    cols = {(component[c], axis[c]): c for c in range(2, len(axis))
            if c < len(types) and types[c] == "Rigid Body" and names[c] == name and c < len(component)}
    rotation_type = meta.get("Rotation Type", "Quaternion")
    if rotation_type == "Quaternion":
        rot_axes = ("X", "Y", "Z", "W")
    elif rotation_type.upper() in EULER_ORDERS:
        rot_axes = ("X", "Y", "Z")
    else:
        raise RecordingError(f"{path} line 1: Rotation Type {rotation_type!r}; allowed: Quaternion or an Euler order "
                             f"({', '.join(EULER_ORDERS)})")
    needed = [("Rotation", a) for a in rot_axes] + [("Position", a) for a in "XYZ"]
    missing = [f"{c} {a}" for c, a in needed if (c, a) not in cols]
    if missing:
        raise RecordingError(f"{path} line {axis_at + 1}: rigid body {name!r} has no {', '.join(missing)} columns")
    unit = meta.get("Length Units", "Meters")
    scale = metres_per(unit)
    if scale is None:
        raise RecordingError(f"{path} line 1: Length Units {unit!r}; allowed: Meters, Centimeters, Millimeters")
    space = meta.get("Coordinate Space", "Global")
    if space != "Global":
        raise RecordingError(f"{path} line 1: Coordinate Space {space!r}; allowed: Global (export rigid bodies in global coordinates)")
    times, poses = [], []
    for lineno, row in enumerate(rows[axis_at + 1:], start=axis_at + 2):
        if not any(c.strip() for c in row):
            continue
        t = cell(path, lineno, row, 1, "Time (Seconds)")
        if not math.isfinite(t):
            raise RecordingError(f"{path} line {lineno} column 2 (Time (Seconds)): a frame needs its time")
        values = np.array([cell(path, lineno, row, cols[k], " ".join(k)) for k in needed])
        times.append(t)
        if not np.all(np.isfinite(values)):
            poses.append([math.nan] * 7)
            continue
        n = len(rot_axes)
        if n == 4:
            quat = values[:4]
            norm = float(np.linalg.norm(quat))
            if not 0.5 < norm < 1.5:
                raise RecordingError(f"{path} line {lineno}: rotation X,Y,Z,W of norm {norm:.4g} is not a unit quaternion")
            quat = quat / norm
        else:
            quat = Rotation.from_euler(rotation_type.upper(), values[:3], degrees=True).as_quat()
        poses.append([*(values[n:] * scale), *quat])
    if not times:
        raise RecordingError(f"{path}: no frames after line {axis_at + 1}")
    pose = np.array(poses).reshape(-1, 7)
    frame_note = "frame: Motive global (Y up) as exported"
    if not keep_frame:
        pose = y_up_to_z_up(pose)
        frame_note = "frame: Motive global (Y up) turned to Z up: (x, y, z) = (x_m, -z_m, y_m), orientation likewise"
    rate = _rate(meta)
    notes = (
        f"units: position m (Motive {unit} x {scale:g}); time s from the first frame (Time (Seconds))",
        frame_note,
        f"orientation: Rotation Type {rotation_type}" + ("" if rotation_type == "Quaternion" else " (degrees, moving axes in that order)"),
        "occluded: empty cells",
    )
    return Recording(np.array(times), pose, source=FORMAT, body=name, notes=notes, rate_hz=rate)


def _rate(meta: dict[str, str]) -> float | None:
    for key in ("Export Frame Rate", "Capture Frame Rate"):
        try:
            return float(meta[key])
        except (KeyError, ValueError):
            continue
    return None
