"""What every lab process does the same way: rig/bus command-line options, signals, the ready line.

    parser.add_argument(...)                       # the command's own options
    add_bus_arguments(parser)                      # --rig-config, --zenoh-port, --connect, --listen, -v
    rig = rig_from_args(args)                      # rigs/default.yaml (or FILE) with the overrides
    stop = stop_on_signals()                       # set on SIGINT / SIGTERM
    announce_ready("sdc hubo", rig=rig.name, ...)  # one line on stderr: "sdc hubo: ready (...)"
    stop.wait()
"""

from __future__ import annotations

import logging
import os
import signal
import sys
import threading

from bus.rig_config import RigConfig, load_rig_config, with_overrides


def add_bus_arguments(parser) -> None:
    """The options every process shares."""
    group = parser.add_argument_group("rig and bus")
    group.add_argument("--rig-config", metavar="FILE", help="rig YAML (default: $SDC_RIG_CONFIG or rigs/default.yaml)")
    group.add_argument("--rig", metavar="NAME", help="rig name: keys live under sdc/NAME/ (default from the rig file)")
    group.add_argument("--zenoh-port", type=int, metavar="PORT", help="loopback rendezvous port (default 7447)")
    group.add_argument("--connect", action="append", metavar="ENDPOINT", help="Zenoh endpoint to connect to, e.g. tcp/192.168.1.10:7447 (repeatable)")
    group.add_argument("--listen", action="append", metavar="ENDPOINT", help="Zenoh endpoint to listen on, e.g. tcp/192.168.1.20:7447 (repeatable)")
    group.add_argument("--router", metavar="ENDPOINT",
                       help="join the Zenoh router at ENDPOINT (sdc router) as its client, e.g. tcp/192.168.1.10:7447")
    group.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    if "--robot" not in parser._option_string_actions:  # the arm (sdc.robot_argument applies it)
        group.add_argument("--robot", metavar="NAME|FILE", help="arm: hubo, panda, ur5 or a robot description .yaml (default: the rig file's robot:)")


def rig_from_args(args, **sections: dict) -> RigConfig:
    """The rig file with the shared options and ``sections`` overrides applied (validated)."""
    setup_logging(getattr(args, "verbose", False))
    rig = load_rig_config(args.rig_config)
    zenoh = {"port": args.zenoh_port, "connect": args.connect, "listen": args.listen, "router": getattr(args, "router", None)}
    top = {"name": args.rig} if args.rig else {}
    rig = with_overrides(rig, zenoh=zenoh, **sections)
    if top:
        from bus.rig_config import rig_config_from_dict

        rig = rig_config_from_dict({**rig.model_dump(), **top}, source=rig.source)
    return rig


def setup_logging(verbose: bool = False) -> None:
    """Log to stderr, ``INFO`` (or ``DEBUG``), one line per message."""
    logging.basicConfig(
        level=logging.DEBUG if verbose else logging.INFO,
        format="%(asctime)s %(name)s %(levelname)s: %(message)s",
        stream=sys.stderr,
    )


def stop_on_signals() -> threading.Event:
    """An event set by SIGINT or SIGTERM (installed in the main thread), for a clean shutdown.

    The handler takes no lock: it writes one byte to a pipe, and a watcher thread sets the event.
    (``Event.set`` in the handler deadlocks when the signal lands while the main thread is inside
    ``Event.wait`` holding the same lock - seen as an ``sdc mocap`` that outlived its parent; starting
    a thread from the handler can deadlock the same way on the threading module's own lock.)
    """
    stop = threading.Event()
    read_fd, write_fd = os.pipe()

    def watch() -> None:
        os.read(read_fd, 1)
        stop.set()

    threading.Thread(target=watch, name="stop-on-signal", daemon=True).start()

    def handler(signum, frame) -> None:
        try:
            os.write(write_fd, b"x")
        except OSError:
            pass

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    return stop


def announce_ready(program: str, **info) -> None:
    """Print ``<program>: ready (k=v, ...)`` on stderr: the one line that says the process is up."""
    details = ", ".join(f"{k}={v}" for k, v in info.items())
    print(f"{program}: ready ({details})", file=sys.stderr, flush=True)
