"""``sdc demo``: the whole rig as separate processes on loopback, with a simulated participant and Hubo."""

from __future__ import annotations

import argparse
import signal
import sys
import threading


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "demo",
        help="start the simulated rig (participant, solver, Hubo) and run trials",
        description=(
            "Example: sdc demo --headless --task stirring --condition sdc --trials 1,2\n\n"
            "Starts `sdc hubo --backend sim`, `sdc mocap --backend synthetic` and `sdc solver` as separate\n"
            "processes on loopback, then runs the condition's trials. Ctrl-C stops everything; no process stays."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--headless", action="store_true", help="no console: run the trials and print them")
    parser.add_argument("--task", default="toy_on_peg", help="task (default toy_on_peg)")
    parser.add_argument("--condition", default="sdc", help="condition (default sdc)")
    parser.add_argument("--trials", default="1,2,3,4,5,6", help="comma-separated trial numbers (default all six)")
    parser.add_argument("--seed", type=int, default=1, help="simulated participant's seed")
    parser.add_argument("--zenoh-port", type=int, default=7447, help="loopback rendezvous port (default 7447)")
    parser.add_argument("--study", default="paper_hri2018", help="study name or file")
    parser.set_defaults(func=_run)
    return parser


def _parse_trials(text: str, n: int) -> list[int]:
    try:
        trials = [int(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise ValueError(f"--trials must be comma-separated integers in 1..{n}; got {text!r}") from None
    bad = [t for t in trials if not 1 <= t <= n]
    if bad or not trials:
        raise ValueError(f"--trials must be comma-separated integers in 1..{n}; got {text!r}")
    return trials


def _run(args) -> int:
    from bus import RigKeys, load_rig_config
    from bus.rig_config import with_overrides
    from bus.zenoh_transport import ZenohTransport
    from sdc.demo_driver import DemoDriver
    from sdc.supervisor import Supervisor
    from studies import load_study

    study = load_study(args.study)
    study.task(args.task)
    study.trial_setting(args.condition, 1)
    trials = _parse_trials(args.trials, study.model.trials_per_task)
    port = ["--zenoh-port", str(args.zenoh_port)]
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *a: stop.set())
    signal.signal(signal.SIGTERM, lambda *a: stop.set())
    with Supervisor() as sup:
        sup.start("hubo", "hubo", "--backend", "sim", *port)
        sup.start("solver", "solver", "--study", args.study, *port)
        sup.start("mocap", "mocap", "--backend", "synthetic", *port)
        sup.wait_ready()
        rig = with_overrides(load_rig_config(), zenoh={"port": args.zenoh_port})
        keys = RigKeys(rig.name)
        with ZenohTransport.from_rig(rig) as transport:
            driver = DemoDriver(transport, keys, study)
            try:
                driver.wait_for_rig()
                for trial in trials:
                    if stop.is_set() or sup.failed():
                        break
                    driver.run_trial(args.task, args.condition, trial, args.seed, stop)
                if not args.headless and not stop.is_set():
                    print("the console arrives with the console issue; the rig keeps running until Ctrl-C", file=sys.stderr)
                    stop.wait()
            finally:
                driver.close()
        failed = sup.failed()
    if failed:
        for child in failed:
            print(f"{child.name} stopped unexpectedly (exit {child.process.returncode}):", file=sys.stderr)
            print("\n".join(child.lines[-10:]), file=sys.stderr)
        return 1
    return 0
