"""The ``--robot NAME|FILE`` option of every command that loads an arm model, and how it is applied.

The arm comes from ``--robot`` if given, else from the rig file's ``robot:`` (``rigs/default.yaml``:
``hubo``). ``sdc.cli.main`` applies it before the command runs, so the whole process (the IK, the
simulated arm's limits, the console's drawing) uses one arm. Names: the files in ``solver/robot/arms/``.
"""

from __future__ import annotations

from pathlib import Path

ROBOT_HELP = "arm: hubo (default), panda, ur5, or a robot description .yaml (default: the rig file's robot:)"


def add_robot_argument(parser) -> None:
    """``--robot NAME|FILE`` (once per parser; several option groups may ask for it)."""
    if "--robot" not in parser._option_string_actions:
        parser.add_argument("--robot", metavar="NAME|FILE", default=None, help=ROBOT_HELP)


def robot_spec(args) -> str:
    """The arm ``args`` asks for: ``--robot``, else the rig file's ``robot:`` (a path resolved against the rig file)."""
    if getattr(args, "robot", None):
        return args.robot
    from bus.rig_config import load_rig_config

    rig = load_rig_config(getattr(args, "rig_config", None))
    spec = rig.robot
    if Path(spec).suffix in (".yaml", ".yml"):
        return str(rig.resolve(Path(spec)))
    return spec


def apply_robot(args) -> None:
    """Select the arm of ``args`` for this process (a wrong name or file fails here, naming it)."""
    from solver.robot.description import select_robot

    select_robot(robot_spec(args))
