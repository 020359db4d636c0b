"""Helpers shared by the server tests (imported by name: tests/ has no conftest)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import yaml

from bus import Event, HandSample, JointCommand, JointState, SolverState, TrialControl
from studies.study import STUDIES_DIR

PAPER = STUDIES_DIR / "paper_hri2018.yaml"


def study_file(tmp_path: Path, **overrides) -> Path:
    """The paper's study with top-level fields overridden (e.g. countdown_s=0), as a file in tmp_path."""
    data = yaml.safe_load(PAPER.read_text())
    data.update(overrides)
    path = tmp_path / f"study-{len(list(tmp_path.glob('study-*.yaml')))}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def one_of_each(keys, seq: int = 1) -> dict[str, bytes]:
    """One valid payload of every wire type, by full key."""
    now = time.time_ns()
    return {
        keys.mocap_hand: HandSample(seq, now, True, [0.1, 0.2, 0.3], [0, 0, 0, 1]).to_bytes(),
        keys.mocap_gizmo: HandSample.missing(seq, now).to_bytes(),
        keys.robot_command: JointCommand(seq, now, np.linspace(0, 0.6, 7), gripper=0.5).to_bytes(),
        keys.robot_state: JointState(seq, now, np.zeros(7), np.full(7, 0.1), held=True, hold_reason=2).to_bytes(),
        keys.solver_state: SolverState(seq, now, particles=np.ones((30, 6)), curve=np.zeros((5, 6)),
                                       ideal=np.zeros((2, 6)), projection=np.zeros(6), segment=1).to_bytes(),
        keys.trial_control: TrialControl(action="gripper", gripper=1.0, source="console/main").to_bytes(),
        keys.events: Event(kind="hubo.hold", source="hubo/arm", level="warning", detail={"age_s": 0.12}).to_bytes(),
    }


def run_trial_to_end(session, clock, participant: str, *, segments: int | None = None, after_s: float = 10.0):
    """Start the participant's next slot, pass the countdown, mark ``segments`` (all by default), stop."""
    info = session.start(participant)
    clock.advance(info.countdown_s)
    session.tick()
    n = info.segments_total if segments is None else segments
    for _ in range(n):
        clock.advance(after_s / max(n, 1))
        info = session.mark_segment()
    if session.active_trial is not None:
        clock.advance(1.0)
        info = session.stop()
    return info
