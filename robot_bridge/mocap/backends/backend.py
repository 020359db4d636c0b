"""The interface of a mocap backend: one class per source of hand poses, chosen by config."""

from __future__ import annotations

import abc
from typing import Callable

from bus.wire import HandSample

Report = Callable[..., object]
"""``report(kind, message, *, level="info", **detail)``: how a backend tells the bridge about its
connection (the bridge publishes it on ``events``); see :class:`bus.reporter.EventReporter.event`."""


def _silent(*args, **kwargs) -> None:
    return None


class MocapBackend(abc.ABC):
    """A source of hand poses with an explicit lifecycle.

    ``connect()`` starts it and must return quickly (a tracker that takes long to answer connects in
    the background and reports through ``report``); ``close()`` stops it (idempotent); a context
    manager does both. ``read()`` returns the newest sample since the previous call, or None when
    there is none; an occluded or missing body is a sample with ``valid=False``, never a zero pose.
    The bridge renumbers ``seq``; ``t_ns`` is when the backend got the pose (ns since the Unix epoch).
    """

    name: str = "backend"

    def __init__(self, report: Report | None = None) -> None:
        self.report: Report = report or _silent

    @abc.abstractmethod
    def connect(self) -> None:
        """Start delivering samples (non-blocking)."""

    @abc.abstractmethod
    def close(self) -> None:
        """Stop and release everything (idempotent)."""

    @abc.abstractmethod
    def read(self) -> HandSample | None:
        """The newest sample since the last call, or None."""

    def __enter__(self):
        self.connect()
        return self

    def __exit__(self, *exc) -> None:
        self.close()
