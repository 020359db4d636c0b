"""The console's one error family."""

from __future__ import annotations


class ConsoleError(ValueError):
    """A console problem the experimenter can act on (bad option, port taken, rig missing)."""
