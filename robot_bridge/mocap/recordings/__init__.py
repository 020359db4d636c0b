"""Hand recordings in the formats labs export, read into one :class:`Recording`.

    recording = load_recording("trial_6D.tsv", body="hand")      # format from the file
    Path("trial.csv").write_text(project_csv_text(recording))   # the project's CSV (what replay plays)

Formats (:data:`FORMATS`): ``qualisys-tsv`` (QTM 6DOF TSV), ``vicon-nexus-csv`` (Nexus CSV, Segments
or Trajectories), ``c3d`` (ROTATION group or markers, via ezc3d), ``optitrack-motive-csv`` (Motive
CSV, quaternion or Euler) and ``sdc-csv`` (the project's ``t_s,x,y,z,qx,qy,qz,qw``). Each module's
docstring says the layout it reads and the conventions it applies; the converted file's header
repeats them.
"""

from __future__ import annotations

from pathlib import Path

from robot_bridge.mocap.recordings.recording import Recording, RecordingError
from robot_bridge.mocap.recordings.project_csv import HEADER, project_csv_text, read_project_csv
from robot_bridge.mocap.recordings.loader import FORMATS, detect_format, load_recording

__all__ = ["FORMATS", "HEADER", "Recording", "RecordingError", "detect_format", "load_recording", "project_csv_text",
           "read_project_csv"]
