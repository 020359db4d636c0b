"""The session server's part of "nothing moves that nobody supervises" (issue 11).

    supervision = RigSupervision(session, transport, keys, required=[("hubo", "arm"), ("solver", "main"), ("mocap", "hand")])
    ...
    supervision.close()

It declares the server's liveliness token (``alive/server/<name>``: the solver refuses a start or a
reset from a server it cannot see, and interrupts the trial when that token goes away), refuses
:meth:`server.Session.start` while a required rig process is not alive (with the names), and ends
the trial in progress as ``interrupted`` as soon as one of them is lost (a kill -9 is seen within
milliseconds; a hung process within the liveliness lease). It also beats (:mod:`bus.heartbeat`): a
hung server is noticed by the solver within ``solver.peer_silent_s``, which holds the arm meanwhile.
"""

from __future__ import annotations

import logging

from bus.keys import RigKeys
from bus.clock_sync import ClockResponder
from bus.heartbeat import Heartbeat
from bus.liveliness import LivelinessMonitor
from bus.transport import Transport

log = logging.getLogger("server.supervision")


class RigSupervision:
    """Liveliness of the session server and of the rig processes its trials need (see the module docstring)."""

    def __init__(self, session, transport: Transport, keys: RigKeys, required, *, name: str = "console") -> None:
        self.session = session
        self.required: tuple[tuple[str, str], ...] = tuple(required)
        self.source = f"server/{name}"
        self.token = transport.declare_liveliness(keys.alive("server", name))
        self.heartbeat = Heartbeat(transport, keys, "server", name)
        self._clock = ClockResponder(transport, keys, self.source)
        self.monitor = LivelinessMonitor(transport, keys, self._changed)
        session.start_guard = self.refusal

    def missing(self) -> list[str]:
        """Required processes not alive now, as ``role/name``."""
        alive = self.monitor.alive
        return [f"{r}/{n}" for r, n in self.required if (r, n) not in alive]

    def refusal(self) -> str | None:
        """Why a trial may not start now (None: it may)."""
        missing = self.missing()
        if missing:
            return f"{', '.join(missing)} {'is' if len(missing) == 1 else 'are'} not alive on the bus (start the rig first)"
        return None

    def _changed(self, role: str, name: str, alive: bool) -> None:
        if alive or (role, name) not in self.required:
            return
        info = self.session.interrupt(f"{role}/{name} lost (its liveliness token went away)", peer=f"{role}/{name}")
        if info is not None:
            log.warning("%s of %s interrupted: %s/%s lost", info.label, info.participant, role, name)

    def close(self) -> None:
        self.session.start_guard = None
        self.monitor.close()
        self._clock.close()
        self.heartbeat.close()
        self.token.close()
