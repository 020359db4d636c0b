"""A stand-in session server for tests: declares ``alive/server/<name>``, resets the arm to a task's
start and starts a trial as that server, prints ``started`` and waits to be killed.

    python tests/integration/supervisor_child.py PORT NAME TASK
"""

from __future__ import annotations

import sys
import time

from bus import Event, RigKeys, TrialControl, load_rig_config
from bus.rig_config import with_overrides
from bus.zenoh_transport import ZenohTransport


def main() -> None:
    port, name, task = int(sys.argv[1]), sys.argv[2], sys.argv[3]
    rig = with_overrides(load_rig_config(), zenoh={"port": port})
    keys = RigKeys(rig.name)
    seen: list[str] = []
    with ZenohTransport.from_rig(rig) as bus:
        bus.subscribe(keys.events, lambda k, p: seen.append(Event.from_bytes(p).kind))
        bus.declare_liveliness(keys.alive("server", name))
        source = f"server/{name}"
        deadline = time.monotonic() + 30
        while "robot.reset_done" not in seen:
            if time.monotonic() > deadline:
                raise SystemExit(f"no reset: {seen}")
            bus.publish(keys.trial_control, TrialControl(action="reset", task=task, source=source).to_bytes())
            time.sleep(1.0)
        bus.publish(keys.trial_control, TrialControl(action="start", task=task, trial=3, condition="sdc", source=source).to_bytes())
        while "trial.started" not in seen:
            time.sleep(0.01)
        print("started", flush=True)
        time.sleep(600)


if __name__ == "__main__":
    main()
