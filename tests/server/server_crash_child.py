"""Child process of test_server_crash.py: runs a session mid-trial with a rig streaming, until killed.

    python server_crash_child.py SESSION_DIR STUDY_FILE
prints ``RUNNING <trial id> <task> <number>`` once trial 2 runs and the rig streams at 100 Hz.
"""

from __future__ import annotations

import sys
import threading
import time

import numpy as np

from bus import HandSample, JointState, MemoryHub, MemoryTransport, RigKeys
from server import Session


def main() -> None:
    session_dir, study = sys.argv[1], sys.argv[2]
    hub = MemoryHub()
    keys = RigKeys("default")
    rig = MemoryTransport(hub)
    session = Session.create(session_dir, study, seed=77, transport=MemoryTransport(hub), practice="none")
    session.register_participant("P01")
    session.start_ticker(0.01)
    # Trial 1: completed before the crash.
    info = session.start("P01")
    while session.active_trial is not None and session.active_trial.state.value == "countdown":
        time.sleep(0.01)
    for _ in range(info.segments_total):
        session.mark_segment()
    # Trial 2: running when the process dies.
    info = session.start("P01")
    while session.active_trial.state.value == "countdown":
        time.sleep(0.01)

    def stream():
        seq = 0
        while True:
            seq += 1
            now = time.time_ns()
            rig.publish(keys.mocap_hand, HandSample(seq, now, True, [0.0, 0.0, seq * 1e-4], [0, 0, 0, 1]).to_bytes())
            rig.publish(keys.robot_state, JointState(seq, now, np.zeros(7), np.zeros(7)).to_bytes())
            time.sleep(0.01)

    threading.Thread(target=stream, daemon=True).start()
    time.sleep(0.3)
    session.add_note("the participant is doing well")
    print(f"RUNNING {info.id} {info.task} {info.number}", flush=True)
    while True:
        time.sleep(1)


if __name__ == "__main__":
    main()
