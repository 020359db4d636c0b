"""TrialControl: commands from the server/console to the rig (key ``trial/control``, JSON)."""

from __future__ import annotations

import math
from typing import Annotated, Literal

import pydantic

from bus.clock import now_ns
from bus.wire.json_codec import decode_json, encode_json

ACTIONS = ("start", "stop", "abort", "estop", "reset", "set_controller", "gripper")
"""Allowed ``action`` values."""

Name = Annotated[str, pydantic.StringConstraints(pattern=r"^[A-Za-z0-9_.\-]{1,64}$")]


class TrialControl(pydantic.BaseModel):
    """One control message; fields beyond ``action`` are required by some actions:

    - ``start``: ``task`` and ``trial`` (``condition``, ``controller``, ``parameters`` optional); a
      practice phase is ``trial`` 0 with ``practice`` (``free_space`` or ``task``)
    - ``set_controller``: ``controller`` (and its ``parameters``, e.g. ``{"w1": 0.4}``)
    - ``gripper``: ``gripper`` (0 open .. 1 closed)
    - ``stop``, ``abort``, ``estop``, ``reset``: nothing else. ``estop`` latches a hold in the Hubo
      bridge until ``reset``.
    """

    model_config = pydantic.ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    v: Literal[1] = 1
    """Message version."""
    action: Literal["start", "stop", "abort", "estop", "reset", "set_controller", "gripper"]
    """What to do (see the class docstring)."""
    t_ns: int = pydantic.Field(default_factory=now_ns, ge=0, lt=2**64)
    """When it was sent, ns since the Unix epoch."""
    source: str = pydantic.Field(default="", max_length=128)
    """Who sent it (e.g. ``server/main``)."""
    task: Name | None = None
    """Task name (e.g. ``stirring``)."""
    trial: int | None = pydantic.Field(default=None, ge=0, le=1000)
    """Trial number within the task, 1..N as in the study; 0 for a practice phase (with ``practice``)."""
    condition: Name | None = None
    """Condition name (e.g. ``sdc``)."""
    participant: Name | None = None
    """Pseudonymous participant ID."""
    controller: Name | None = None
    """Controller kind (e.g. ``sdc``, ``virtual_fixture``, ``direct``)."""
    parameters: dict[Name, float] = pydantic.Field(default_factory=dict, max_length=64)
    """Controller parameters, dimensionless unless their name carries a unit (e.g. ``w1``, ``k_u``)."""
    gripper: float | None = pydantic.Field(default=None, ge=0.0, le=1.0)
    """Gripper closure in [0, 1] (0 open, 1 closed)."""
    practice: Literal["free_space", "task"] | None = None
    """A practice phase (``start`` with trial 0): ``free_space``, direct mimicry with no task segments
    (section 5.3); ``task``, the task's segments, restarted whenever all are done. None: a trial."""

    @pydantic.model_validator(mode="after")
    def _required_per_action(self) -> "TrialControl":
        need = {"start": ("task", "trial"), "set_controller": ("controller",), "gripper": ("gripper",)}
        missing = [f for f in need.get(self.action, ()) if getattr(self, f) is None]
        if missing:
            raise ValueError(f"action {self.action!r} needs {', '.join(missing)}")
        if self.action == "start" and (self.trial == 0) != (self.practice is not None):
            raise ValueError("a practice phase is trial 0 with 'practice' (free_space or task); trials are 1..N without it")
        if any(not math.isfinite(v) for v in self.parameters.values()):
            raise ValueError("parameters must be finite numbers")
        return self

    def to_bytes(self) -> bytes:
        """UTF-8 JSON (<= 64 KiB)."""
        return encode_json("TrialControl", self)

    @classmethod
    def from_bytes(cls, data) -> "TrialControl":
        """Decode and validate; raises :class:`bus.errors.WireError` naming the field and what is allowed."""
        return decode_json(cls, data)
