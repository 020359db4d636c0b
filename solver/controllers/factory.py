"""Controllers by name, for the study's schedules: "direct", "sdc", "svf"."""

from __future__ import annotations

from typing import Mapping

from solver.controllers.controller import Controller
from solver.controllers.direct import DirectMimicry
from solver.controllers.virtual_fixture import ScaffoldedVirtualFixture
from solver.curves import IdealizedCurve
from solver.errors import SolverError
from solver.sdc import SharedDynamicCurve

CONTROLLER_KINDS = ("direct", "sdc", "svf")
_PARAMS = {
    "direct": set(),
    "sdc": {"w1", "n_particles", "a", "v_max", "weight_ratios", "projection_window", "max_projection_step", "stop_at_goal"},
    "svf": {"k_u", "k_b", "error_saturation"},
}


def make_controller(kind: str, curve: IdealizedCurve, params: Mapping[str, object] | None = None) -> Controller:
    """A fresh controller of ``kind`` on ``curve`` with keyword ``params`` (checked against the kind)."""
    params = dict(params or {})
    if kind not in CONTROLLER_KINDS:
        raise SolverError(f"unknown controller {kind!r}; known: {', '.join(CONTROLLER_KINDS)}")
    unknown = set(params) - _PARAMS[kind]
    if unknown:
        allowed = ", ".join(sorted(_PARAMS[kind])) or "none"
        raise SolverError(f"controller {kind!r} takes no parameter {', '.join(sorted(unknown))}; allowed: {allowed}")
    if kind == "direct":
        return DirectMimicry()
    if kind == "sdc":
        return SharedDynamicCurve(curve, **params)
    return ScaffoldedVirtualFixture(curve, **params)
