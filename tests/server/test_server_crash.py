"""kill -9 in the middle of a trial: the session resumes at the same trial, the partial MCAP is readable."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mcap.reader import NonSeekingReader

from server import FakeClock, Session, TrialState, read_trial_log
from server_helpers import study_file

from helpers import LineReader

pytestmark = pytest.mark.integration  # a real child process, killed with SIGKILL

CHILD = Path(__file__).with_name("server_crash_child.py")


def _run_child_and_kill(session_dir: Path, study: Path, run_for_s: float) -> tuple[str, int]:
    proc = subprocess.Popen([sys.executable, str(CHILD), str(session_dir), str(study)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out, err = LineReader(proc.stdout), LineReader(proc.stderr)
    try:
        line = out.wait_for("", 60.0)
        if line is None or not line.startswith("RUNNING"):
            pytest.fail(f"child did not start within 60 s: {line!r} {err.text()}")
        time.sleep(run_for_s)
        killed_at = time.monotonic_ns()
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL
    return line, killed_at


def test_kill_9_mid_trial_resumes_at_the_same_trial_with_a_readable_partial_log(tmp_path):
    study = study_file(tmp_path, countdown_s=1)
    session_dir = tmp_path / "session"
    line, killed_at = _run_child_and_kill(session_dir, study, run_for_s=1.7)
    _, trial_id, task, number = line.split()
    trial_id, number = int(trial_id), int(number)

    with Session.open(session_dir, clock=FakeClock()) as session:
        # The running trial came back interrupted; the completed one is untouched.
        assert [t.id for t in session.recovered] == [trial_id]
        trials = session.trials("P01")
        assert [(t.number, t.state) for t in trials] == [(1, TrialState.COMPLETED), (2, TrialState.INTERRUPTED)]
        assert trials[0].segments_completed == trials[0].segments_total
        interrupted = trials[1]
        assert "stopped while the trial was running" in interrupted.end_reason
        # The same trial is offered again.
        slot = session.next_slot("P01")
        assert (slot.task, slot.number) == (task, number)

        # The partial log: readable, with the countdown, the start, the note and the streams up to <= 1 s before the kill.
        path = session_dir / interrupted.log_path
        log = read_trial_log(path)
        assert not log.complete
        kinds = [m.data["kind"] for m in log.on("/server/events")]
        assert kinds[:2] == ["trial.countdown", "trial.start"] and "trial.note" in kinds
        assert {"/mocap/hand", "/robot/state", "/trial/control", "/server/events"} <= log.topics()
        clock = log.metadata["sdc.clock"]
        offset = int(clock["anchor_unix_ns"]) - int(clock["anchor_monotonic_ns"])
        last_hand = max(m.log_time for m in log.on("/mocap/hand")) - offset
        print(f"lost at most {(killed_at - last_hand) / 1e9:.3f} s")
        assert 0 <= killed_at - last_hand <= 1_000_000_000, (killed_at - last_hand) / 1e9
        assert len(log.on("/mocap/hand")) >= 50  # ~1.7 s of 100 Hz, minus at most one flush period

        # mcap's own non-seeking reader reads the same messages up to the cut.
        seen = 0
        with open(path, "rb") as f:
            try:
                for _schema, channel, _message in NonSeekingReader(f).iter_messages(log_time_order=False):
                    seen += channel.topic == "/mocap/hand"
            except Exception:  # noqa: BLE001 - the truncated tail
                pass
        assert seen == len(log.on("/mocap/hand"))

        # Running the trial again makes attempt 2; the partial log of attempt 1 stays.
        again = session.start("P01")
        assert (again.task, again.number, again.attempt) == (task, number, 2)
        session.abort("test over")
        assert path.is_file() and read_trial_log(path).messages
