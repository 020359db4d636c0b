"""Real-time scheduling of the control-path processes (SCHED_FIFO), and its refusal."""

from __future__ import annotations

import os
import subprocess
import sys
import threading

import pytest

from bus.realtime import current_priority, realtime, set_process_priority
from bus.rig_config import RigConfigError, rig_config_from_dict


def _policies() -> set[tuple[int, int]]:
    out = set()
    for tid in os.listdir("/proc/self/task"):
        try:
            out.add((os.sched_getscheduler(int(tid)), os.sched_getparam(int(tid)).sched_priority))
        except ProcessLookupError:
            pass
    return out


def test_every_thread_takes_the_priority_and_threads_started_later_inherit_it_or_the_refusal_is_named():
    started = threading.Event()
    stop = threading.Event()
    before = threading.Thread(target=stop.wait, daemon=True)
    before.start()
    with realtime("test", 30) as got:
        later_policy = []

        def later() -> None:
            later_policy.append((os.sched_getscheduler(0), os.sched_getparam(0).sched_priority))
            started.set()

        threading.Thread(target=later, daemon=True).start()
        started.wait(5.0)
        if got:
            assert got == 30 and current_priority() == 30
            assert _policies() == {(os.SCHED_FIFO, 30)}, "a thread of the process was left under the normal scheduler"
            assert later_policy == [(os.SCHED_FIFO, 30)]
        else:  # no permission here: the process runs on, unchanged, and the reason names the fix
            assert set_process_priority(30).startswith("not permitted")
            assert current_priority() == 0
    assert current_priority() == 0 and _policies() == {(os.SCHED_OTHER, 0)}, "the block's end restores the normal scheduler"
    stop.set()


CHILD = """
import os, resource, logging
from bus.realtime import enter_realtime, current_priority  # imported first: nobody may not read the files
resource.setrlimit(resource.RLIMIT_RTPRIO, (0, 0))
if os.geteuid() == 0:
    try:
        os.setuid(65534)
    except PermissionError:
        pass
with open("/proc/self/status") as f:
    caps = int(next(line for line in f if line.startswith("CapEff:")).split()[1], 16)
print(int(bool(caps & (1 << 23))), enter_realtime("t", 30), current_priority())  # CAP_SYS_NICE, got, in effect
"""


def test_a_process_without_the_permission_is_told_why_and_keeps_running():
    """No rtprio limit and no privilege (root drops to nobody): refused with the reason, the process goes on."""
    done = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, timeout=60,
                          cwd=os.path.dirname(os.path.dirname(os.path.dirname(__file__))))
    assert done.returncode == 0, done.stderr
    cap, got, now = done.stdout.split()
    if cap == "1":  # a runner that keeps CAP_SYS_NICE keeps the permission
        assert (got, now) == ("30", "30")
        return
    assert (got, now) == ("0", "0")
    assert "not permitted" in done.stderr and "CAP_SYS_NICE" in done.stderr


def test_priorities_outside_0_to_99_are_refused():
    with pytest.raises(ValueError, match="1-99"):
        set_process_priority(100)
    with pytest.raises(RigConfigError, match="priority"):
        rig_config_from_dict({"realtime": {"priority": 120}})
    assert rig_config_from_dict({"realtime": {"priority": 0}}).realtime.priority == 0


def test_entering_the_control_loop_freezes_the_start_up_objects_out_of_the_collector():
    import gc

    from bus.realtime import enter_realtime

    startup = [[k] for k in range(50_000)]  # stands for the imports, models and kernels
    try:
        assert enter_realtime("test", 0) == 0
        assert gc.get_freeze_count() >= len(startup)
        before = gc.get_freeze_count()
        later = [[k] for k in range(1000)]
        gc.collect()
        assert gc.get_freeze_count() == before, "objects created later stay collectable"
        del later
    finally:
        gc.unfreeze()
