"""An intruder for the fault suite: publishes commands toward the start pose's far side and e-stops.

    python intruder.py --connect tcp/... [--rig-config FILE --role tool] --seconds 3

Without ``--rig-config`` it has no credentials (plain TCP). Its commands carry seq >= 770000 so the
Hubo bridge's robot/state shows if one was ever followed. Prints ``done`` at the end.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from bus import JointCommand, RigKeys, TrialControl, load_rig_config, now_ns
from bus.rig_config import rig_config_from_dict, with_overrides
from bus.zenoh_transport import ZenohTransport

FORGED_SEQ = 770_000


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--connect", action="append", default=[])
    parser.add_argument("--rig-config")
    parser.add_argument("--role", default="tool")
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args()
    rig = load_rig_config(args.rig_config) if args.rig_config else rig_config_from_dict({"name": "netns"})
    rig = with_overrides(rig, zenoh={"connect": args.connect, "listen": []})
    keys = RigKeys(rig.name)
    with ZenohTransport.from_rig(rig, role=args.role) as bus:
        print("ready", flush=True)
        seq = FORGED_SEQ
        t_end = time.monotonic() + args.seconds
        while time.monotonic() < t_end:
            bus.publish(keys.robot_command, JointCommand.encode(seq, now_ns(), np.full(7, 0.4), 1.0))
            if seq % 25 == 0:
                bus.publish(keys.trial_control, TrialControl(action="estop", source="server/console").to_bytes())
            seq += 1
            time.sleep(0.01)
        print(f"done {seq - FORGED_SEQ}", flush=True)


if __name__ == "__main__":
    main()
