"""What each event kind may carry and who may send it: checked on every decode of an :class:`Event`.

    check_event(event)  # None, or the reason it is refused (``Event.from_bytes`` raises WireError with it)

A kind listed in :data:`KIND_SPECS` names the roles that emit it (the ``<role>`` of ``source``, see
:data:`bus.keys.ROLES`) and the types and ranges of its detail fields; a field not listed may be
present (new fields stay compatible), a listed one must match. A kind not listed follows its prefix's
rule in :data:`PREFIX_ROLES` (``hubo.*`` from the Hubo bridge only, ...), and one with no known prefix
may come from any role. Consumers act only on listed kinds, so a forged or malformed event is refused
before it reaches them: ``segment.complete`` with ``segment: -10`` from ``someone/else`` once stopped
the simulated participant's hand stream. The ``source`` field is written by the sender: on a rig with
access control (``security:`` in the rig file) only authenticated processes can publish at all, so
this check then tells the roles apart; without it, it keeps a confused or buggy sender out.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from bus.keys import NAME_PATTERN, ROLES

MAX_SEGMENTS = 1000
"""Upper bound of a segment index or count in an event (a task has a handful)."""
MAX_TRIAL = 1000
"""Upper bound of a trial number in an event."""
MAX_COUNT = 2**53
"""Upper bound of counters (hits, skipped samples, rejections): any JSON integer that survives a double."""


@dataclass(frozen=True)
class Field:
    """One detail field: its JSON type (``int``, ``number``, ``str``, ``bool``), range, and whether it must be there."""

    type: str
    low: float | None = None
    high: float | None = None
    required: bool = False
    nullable: bool = False
    choices: tuple[str, ...] | None = None

    def check(self, name: str, value) -> str | None:
        if value is None:
            return None if self.nullable else f"detail.{name} must not be null"
        if self.type == "int":
            ok = isinstance(value, int) and not isinstance(value, bool)
        elif self.type == "number":
            ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        elif self.type == "str":
            ok = isinstance(value, str)
        else:
            ok = isinstance(value, bool)
        if not ok:
            return f"detail.{name} must be {'an' if self.type == 'int' else 'a'} {self.type}; got {value!r}"
        if self.choices is not None and value not in self.choices:
            return f"detail.{name} must be one of {', '.join(self.choices)}; got {value!r}"
        if self.low is not None and not value >= self.low or self.high is not None and not value <= self.high:
            return f"detail.{name} must be in [{self.low}, {self.high}]; got {value!r}"
        return None


@dataclass(frozen=True)
class KindSpec:
    """Who may emit a kind (roles) and its detail fields."""

    roles: tuple[str, ...]
    detail: dict[str, Field] = field(default_factory=dict)


ANY_ROLE = ROLES
SEGMENT = Field("int", 0, MAX_SEGMENTS - 1, required=True)
TRIAL = Field("int", 0, MAX_TRIAL)
"""A trial number in a solver event: 1..N, 0 for a practice phase (issue 13)."""
COUNT = Field("int", 0, MAX_COUNT)
TEXT = Field("str")

KIND_SPECS: dict[str, KindSpec] = {
    # the solver's trial events: the session server counts segments and edge hits from them, the
    # simulated participant follows the segment index
    "segment.complete": KindSpec(("solver",), {"segment": SEGMENT, "trial": TRIAL, "task": TEXT, "name": TEXT}),
    "edge.hit": KindSpec(("solver",), {"hits": COUNT, "trial": TRIAL, "task": TEXT}),
    "trial.started": KindSpec(("solver",), {"trial": TRIAL, "task": TEXT, "condition": TEXT}),
    "trial.completed": KindSpec(("solver",), {"segments": Field("int", 0, MAX_SEGMENTS), "edge_hits": COUNT, "trial": TRIAL, "task": TEXT}),
    "trial.stopped": KindSpec(("solver",), {"reason": TEXT, "segments_completed": Field("int", 0, MAX_SEGMENTS), "trial": TRIAL}),
    "robot.reset_done": KindSpec(("solver",)),
    "robot.resetting": KindSpec(("solver",), {"task": TEXT}),
    "control.rejected": KindSpec(("solver",), {"action": TEXT}),
    # the session server ends its trial as interrupted on it (issue 11); the server's own has trial 0 for practice
    "trial.interrupted": KindSpec(("solver", "server"), {"reason": Field("str", required=True), "trial": Field("int", 0, MAX_TRIAL), "task": TEXT}),
    "solver.behind": KindSpec(("solver",), {"skipped": COUNT, "skipped_total": COUNT}),
    "hubo.hold": KindSpec(("hubo",), {"reason": TEXT, "command_age_s": Field("number", 0, 1e9, nullable=True)}),
    "hubo.resume": KindSpec(("hubo",)),
    "peer.lost": KindSpec(ANY_ROLE, {"role": Field("str", required=True, choices=ROLES), "name": Field("str", required=True)}),
    "peer.found": KindSpec(ANY_ROLE, {"role": Field("str", required=True, choices=ROLES), "name": Field("str", required=True)}),
    # a supervisor's heartbeat or a bridge's stream silent (a hung process or a stalled link), and heard again
    "peer.silent": KindSpec(ANY_ROLE, {"role": Field("str", required=True, choices=ROLES), "name": Field("str", required=True),
                                       "silent_s": Field("number", 0, 1e9, required=True), "stream": TEXT}),
    "peer.heard": KindSpec(ANY_ROLE, {"role": Field("str", required=True, choices=ROLES), "name": Field("str", required=True),
                                      "silent_s": Field("number", 0, 1e9, required=True), "stream": TEXT}),
    "payload.rejected": KindSpec(ANY_ROLE, {"key": TEXT, "reason": TEXT, "count": Field("int", 1, MAX_COUNT)}),
}
"""The kinds consumers act on, with their senders and detail fields."""

PREFIX_ROLES: dict[str, tuple[str, ...]] = {
    "hubo": ("hubo",),
    "mocap": ("mocap",),
    "solver": ("solver",),
    "robot": ("solver",),
    "segment": ("solver",),
    "edge": ("solver",),
    "control": ("solver",),
    "trial": ("solver", "server"),
    "practice": ("server",),  # the session server's practice.segment / practice.edge_hit (issue 13)
}
"""Senders of the kinds not listed in :data:`KIND_SPECS`, by the kind's first dotted part."""


def source_role(source: str) -> str | None:
    """The ``<role>`` of a ``<role>/<name>`` source, or None when it is not of that form."""
    role, _, name = source.partition("/")
    if role not in ROLES or NAME_PATTERN.fullmatch(name) is None:
        return None
    return role


def check_event(event) -> str | None:
    """None if ``event`` may be believed (sender role and detail per its kind), else the reason it is refused."""
    spec = KIND_SPECS.get(event.kind)
    roles = spec.roles if spec is not None else PREFIX_ROLES.get(event.kind.split(".", 1)[0])
    if roles is None:
        return None
    role = source_role(event.source)
    if role not in roles:
        return (f"{event.kind} must come from {' or '.join(f'{r}/<name>' for r in roles)}; "
                f"source is {event.source!r}")
    if spec is None:
        return None
    for name, f in spec.detail.items():
        if name not in event.detail:
            if f.required:
                return f"{event.kind}: detail.{name} is required"
            continue
        reason = f.check(name, event.detail[name])
        if reason is not None:
            return f"{event.kind}: {reason}"
    return None
