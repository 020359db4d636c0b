"""`sdc pilot` (N = 4, one task) through the real session and rig, then `sdc analyze` on its session directory."""

from __future__ import annotations

import csv
import json

import pytest

from sdc.cli import main
from server import read_trial_log


@pytest.mark.slow
def test_pilot_then_analyze_end_to_end(tmp_path, capsys):
    session = tmp_path / "pilot"
    code = main(["pilot", "--participants", "4", "--seed", "5", "--tasks", "toy_on_peg", "--practice", "none",
                 "--countdown", "1", "--time-limit", "30", "--abort-rate", "0.15", "--out", str(session)])
    assert code == 0
    pilot = json.loads((session / "pilot.json").read_text())
    assert pilot["speed"]["simulated_s_per_wall_s"] > 1.0  # lockstep: faster than real time even on a busy machine
    assert "guidance" in pilot["learning_model"]["assumptions"] and "8 - x" in pilot["response_model"]["assumptions"]

    # the real session machinery ran: 6 done slots per participant, the rig's segment events counted
    with open(session / "summaries" / "trials.csv") as f:
        trials = list(csv.DictReader(f))
    done = [t for t in trials if t["state"] in ("completed", "timed_out")]
    assert len(done) == 4 * 6
    assert {t["participant"] for t in trials} == {"P01", "P02", "P03", "P04"}
    assert sum(int(t["segments_completed"]) for t in done) > 0
    aborted = [t for t in trials if t["state"] == "aborted"]
    # every trial log holds the rig's streams: hand samples, joint commands and states, the solver's events
    log = read_trial_log(session / done[0]["log_path"])
    topics = log.topics()
    assert {"/mocap/hand", "/robot/command", "/robot/state", "/server/events", "/trial/summary"} <= topics
    assert len(log.on("/mocap/hand")) >= 100  # >= 1 s at 100 Hz

    code = main(["analyze", str(session)])
    assert code == 0
    out = session / "analysis"
    for name in ("report.html", "learning.csv", "questionnaire_scores.csv", "reliability.csv", "groups.csv", "tests.csv",
                 "missing.csv", "objective.png", "subjective.png"):
        assert (out / name).is_file(), name
    with open(out / "learning.csv") as f:
        learning = list(csv.DictReader(f))
    assert len(learning) == 4 and all(r["L"] for r in learning)
    with open(out / "groups.csv") as f:
        groups = [r for r in csv.DictReader(f) if r["measure"] == "L toy_on_peg"]
    assert sorted(r["condition"] for r in groups) == ["direct", "overhelp", "sdc", "svf"]
    assert sum(int(r["n"]) for r in groups) == 4  # balanced blocks of four: n = 1 per group
    with open(out / "tests.csv") as f:
        tests = list(csv.DictReader(f))
    assert tests and all(t["ran"] == "False" and "n < 2" in t["note"] for t in tests)  # n = 1: skipped and said so
    html = (out / "report.html").read_text()
    assert "Simulated data" in html and "none of it is a finding" in html
    assert "<td>Shared Dynamic Curves</td><td>1</td>" in html  # n per group
    if aborted:
        assert "aborted" in html
    err = capsys.readouterr().err
    assert "pilot: P04 trial 6 of toy_on_peg" in err and "analyze: done" in err
