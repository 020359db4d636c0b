"""The ``--study`` option every command that loads a study shares."""

from __future__ import annotations

DEFAULT_STUDY = "paper_hri2018"
"""Equal to ``studies.DEFAULT_STUDY`` (a test keeps them equal); not imported from there because
importing ``studies`` loads the solver (~0.4 s), and ``sdc --help`` builds every command's parser."""


def add_study_argument(parser, what: str = "study name in studies/ or a path to a study file") -> None:
    """``--study NAME_OR_FILE`` (default :data:`DEFAULT_STUDY`)."""
    parser.add_argument("--study", default=DEFAULT_STUDY, help=f"{what} (default {DEFAULT_STUDY})")
    from sdc.robot_argument import add_robot_argument

    add_robot_argument(parser)  # a study is placed on the arm
