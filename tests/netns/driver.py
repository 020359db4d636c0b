"""The fault suite's session server: runs trials the way ``sdc demo --headless`` does, in its own process.

    python driver.py --connect tcp/... [--rig-config FILE]     # then on stdin, one a line:
    trial TASK CONDITION N SEED                                 # reset, start, wait: prints a JSON result line

It declares its liveliness like the console's session server (``sdc.demo_driver.DemoDriver``), so the
solver moves the arm only while it is alive. Prints ``ready`` once the rig is seen.
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time

from bus import RigKeys, load_rig_config
from bus.liveliness import LivelinessMonitor
from bus.rig_config import with_overrides
from bus.zenoh_transport import ZenohTransport
from sdc.demo_driver import DemoDriver
from studies import load_study


ENDS = {"trial.completed", "trial.stopped", "trial.interrupted"}


REQUIRED = (("solver", "main"), ("hubo", "arm"), ("mocap", "hand"))


def reset(driver: DemoDriver, task: str, stop, limit_s: float = 30.0) -> dict:
    """Move the arm to the task's start (the solver moves it on hand samples: the whole rig takes part)."""
    deadline = time.monotonic() + limit_s
    while True:
        driver._send(action="reset", task=task)
        got = driver._wait({"robot.reset_done", "control.rejected"}, 5.0, stop)
        if got is not None and got.kind == "robot.reset_done":
            return {"end": got.kind}
        if time.monotonic() > deadline:
            return {"end": "no reset", "reason": got.message if got else "timeout"}
        time.sleep(0.3)


def run_trial(driver: DemoDriver, monitor, task: str, condition: str, trial: int, seed: int, stop, limit_s: float = 40.0) -> dict:
    """Reset (retried until done, 30 s), start, wait for the trial's end (``sdc demo --headless``'s steps; it
    also ends on ``trial.interrupted``, which DemoDriver.run_trial does not wait for)."""
    done = reset(driver, task, stop)
    if done["end"] != "robot.reset_done":
        return done
    t0 = time.monotonic()
    driver._send(action="start", task=task, trial=trial, condition=condition, parameters={"seed": float(seed)})
    done, lost = None, []
    while time.monotonic() < t0 + limit_s and done is None:
        done = driver._wait(ENDS | {"control.rejected"}, 0.1, stop)
        lost = [f"{r}/{n}" for r, n in REQUIRED if (r, n) not in monitor.alive]
        if lost:  # the console's server ends the trial as soon as a rig process it needs is lost
            break
    if done is None or done.kind != "trial.completed":
        driver._send(action="stop")
    end = done.kind if done else (f"lost {', '.join(lost)}" if lost else "timeout")
    return {"end": end, "t_start": t0, "t_end": time.monotonic(), "message": done.message if done else ""}


def rig_from_argv(parser: argparse.ArgumentParser):
    """``(args, rig)``: the bus options every fault-suite server process takes, added to ``parser`` and parsed."""
    parser.add_argument("--connect", action="append")  # None, not []: an empty list would replace --router's endpoint
    parser.add_argument("--listen", action="append")
    parser.add_argument("--router")
    parser.add_argument("--rig-config")
    args = parser.parse_args()
    return args, with_overrides(load_rig_config(args.rig_config),
                                zenoh={"connect": args.connect, "listen": args.listen, "router": args.router})


def main() -> None:
    args, rig = rig_from_argv(argparse.ArgumentParser())
    keys = RigKeys(rig.name)
    stop = threading.Event()
    with ZenohTransport.from_rig(rig, role="server") as bus:
        driver = DemoDriver(bus, keys, load_study(), print_fn=lambda *a: None)
        driver.wait_for_rig(30)
        monitor = LivelinessMonitor(bus, keys)
        print("ready", flush=True)
        for line in sys.stdin:
            words = line.split()
            if words[:1] == ["reset"]:
                t0 = time.monotonic()
                print(json.dumps({**reset(driver, words[1], stop), "t_start": t0, "t_end": time.monotonic()}), flush=True)
            if words[:1] == ["trial"]:
                task, condition, trial, seed = words[1], words[2], int(words[3]), int(words[4])
                print(json.dumps(run_trial(driver, monitor, task, condition, trial, seed, stop)), flush=True)
        driver.close()


if __name__ == "__main__":
    main()
