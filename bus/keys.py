"""Key expressions of one rig: every stream lives under ``sdc/<rig>/``.

=====================  ===========================  =====================================
key (under sdc/<rig>/)  payload                     delivery (see :data:`DELIVERY`)
=====================  ===========================  =====================================
mocap/hand             :class:`bus.wire.HandSample`  lossless stream (BLOCK, express)
mocap/gizmo            :class:`bus.wire.HandSample`  reliable (the console's dragged pose)
robot/command          :class:`bus.wire.JointCommand` lossless stream (BLOCK, express)
robot/state            :class:`bus.wire.JointState`  latest-wins (DROP)
solver/state           :class:`bus.wire.SolverState` latest-wins (DROP)
trial/control          :class:`bus.wire.TrialControl` (JSON) reliable (BLOCK)
events                 :class:`bus.wire.Event` (JSON)  reliable (BLOCK)
alive/<role>/<name>    liveliness token (no payload)
=====================  ===========================  =====================================

    keys = RigKeys("default")
    keys.mocap_hand            # 'sdc/default/mocap/hand'
    keys.alive("hubo", "arm")  # 'sdc/default/alive/hubo/arm'
    keys.parse_alive("sdc/default/alive/hubo/arm")  # ('hubo', 'arm')
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from bus.errors import KeyExprError

NAME_PATTERN = re.compile(r"[A-Za-z0-9_-]+")
"""Allowed rig, role and node names: ASCII letters, digits, ``_`` and ``-`` (no ``/``, ``*``, ``$``)."""

ROOT = "sdc"
"""First chunk of every key of the lab."""

ROLES = ("mocap", "hubo", "solver", "server", "console", "router", "tool")
"""Roles of the processes that declare liveliness tokens (``alive/<role>/<name>``)."""


@dataclass(frozen=True)
class Delivery:
    """How a stream is published.

    ``reliable=True`` maps to Zenoh's ``CongestionControl.BLOCK`` (a full queue makes the publisher
    wait: nothing is lost; measured lossless at 1000 Hz on loopback), ``False`` to ``DROP`` (a full
    queue drops the sample: right for telemetry where the next sample supersedes it). ``express``
    sends without batching (lowest latency for small high-rate samples).
    """

    reliable: bool
    express: bool = False


DELIVERY: dict[str, Delivery] = {
    "mocap/hand": Delivery(reliable=True, express=True),
    "mocap/gizmo": Delivery(reliable=True),
    "robot/command": Delivery(reliable=True, express=True),
    "robot/state": Delivery(reliable=False, express=True),
    "solver/state": Delivery(reliable=False),
    "trial/control": Delivery(reliable=True),
    "events": Delivery(reliable=True),
}
"""Delivery per stream (key suffix under ``sdc/<rig>/``).

The hand -> command pipeline is lossless (BLOCK): the issue measured Zenoh's DROP losing samples under
load and BLOCK losing none, and a consumer still uses only the newest sample by sequence number, so it
stays "latest wins" at the consumer. Robot and solver state are telemetry at 30-100 Hz: DROP, so a slow
viewer can never stall the bridge's safety loop or the solver. Control and events are reliable.
"""


def check_name(what: str, value: str) -> str:
    """``value`` if it is a valid rig/role/node name, else a KeyExprError naming ``what``."""
    if not isinstance(value, str) or NAME_PATTERN.fullmatch(value) is None:
        raise KeyExprError(f"{what} {value!r} is not allowed; use letters, digits, '_' and '-' only (e.g. 'lab-1')")
    return value


class RigKeys:
    """All key expressions of the rig ``rig`` (validated: ``[A-Za-z0-9_-]+``)."""

    def __init__(self, rig: str) -> None:
        self.rig: str = check_name("rig name", rig)
        self.prefix: str = f"{ROOT}/{rig}"
        """``sdc/<rig>``: every key of this rig starts with it."""
        self.mocap_hand: str = self.key("mocap/hand")
        """Hand samples from the mocap bridge (HandSample, 100 Hz by default)."""
        self.mocap_gizmo: str = self.key("mocap/gizmo")
        """Pose set by the console for the gizmo backend (HandSample)."""
        self.robot_command: str = self.key("robot/command")
        """Joint commands from the solver to the Hubo bridge (JointCommand)."""
        self.robot_state: str = self.key("robot/state")
        """Measured joint state from the Hubo bridge (JointState, state rate)."""
        self.solver_state: str = self.key("solver/state")
        """Solver display state (SolverState, decimated to 30-60 Hz)."""
        self.trial_control: str = self.key("trial/control")
        """Trial control from the server/console (TrialControl JSON)."""
        self.events: str = self.key("events")
        """Events from every process (Event JSON): holds, rejections, lost peers, trial events."""
        self.alive_prefix: str = self.key("alive")
        """Prefix of the liveliness tokens; watch ``alive_all`` to see every process."""
        self.alive_all: str = self.key("alive/**")
        """Key expression matching every liveliness token of the rig."""
        self.all: str = self.key("**")
        """Key expression matching every key of the rig (for a recorder)."""

    def key(self, suffix: str) -> str:
        """``sdc/<rig>/<suffix>`` for a relative key like ``'robot/state'``."""
        if not suffix or suffix.startswith("/") or suffix.endswith("/") or "//" in suffix:
            raise KeyExprError(f"key suffix {suffix!r} must be non-empty chunks joined by '/', e.g. 'robot/state'")
        return f"{self.prefix}/{suffix}"

    def alive(self, role: str, name: str) -> str:
        """Liveliness key ``sdc/<rig>/alive/<role>/<name>`` (role one of :data:`ROLES`)."""
        if role not in ROLES:
            raise KeyExprError(f"unknown role {role!r}; known: {', '.join(ROLES)}")
        return f"{self.alive_prefix}/{role}/{check_name('node name', name)}"

    def parse_alive(self, key: str) -> tuple[str, str]:
        """``(role, name)`` of a liveliness key of this rig, or a KeyExprError."""
        head = self.alive_prefix + "/"
        parts = key[len(head):].split("/") if key.startswith(head) else []
        if len(parts) != 2 or not all(NAME_PATTERN.fullmatch(p) for p in parts):
            raise KeyExprError(f"{key!r} is not a liveliness key of rig {self.rig!r}; expected {head}<role>/<name>")
        return parts[0], parts[1]

    def relative(self, key: str) -> str:
        """The suffix of ``key`` under ``sdc/<rig>/`` (e.g. ``'robot/state'``), or a KeyExprError."""
        head = self.prefix + "/"
        if not key.startswith(head):
            raise KeyExprError(f"{key!r} is not under {head}")
        return key[len(head):]

    def delivery(self, key: str) -> Delivery:
        """The :class:`Delivery` of a stream of this rig (full key or suffix); reliable if unlisted."""
        suffix = self.relative(key) if key.startswith(self.prefix + "/") else key
        return DELIVERY.get(suffix, Delivery(reliable=True))

    def __repr__(self) -> str:
        return f"RigKeys({self.rig!r})"
