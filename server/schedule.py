"""A participant's trial sequence: per task a practice phase, then the condition's schedule.

Per task (in the participant's task order): ``practice`` (number 0, direct mimicry, up to
``practice_max_s``), then trials 1..``trials_per_task`` whose controllers are the condition's schedule
(the paper's: first and last direct, the training trials between), each up to ``trial_time_limit_s``.
With ``practice="once"`` (the paper's section 5.3 reading: one practice phase before the first task)
only the first task has a practice phase; ``"none"`` drops it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from studies import Study

PracticeMode = Literal["per_task", "once", "none"]
PRACTICE_MODES = ("per_task", "once", "none")


@dataclass(frozen=True)
class TrialSlot:
    """One place in a participant's sequence (attempts of it are :class:`server.session.TrialInfo`)."""

    task: str
    """Task name."""
    task_index: int
    """Position of the task in the participant's order (0-based)."""
    number: int
    """0 for the practice phase, 1..trials_per_task for the trials."""
    kind: Literal["practice", "trial"]
    controller: str
    """``direct``, ``sdc`` or ``svf``."""
    parameters: dict[str, float] = field(default_factory=dict)
    """Controller parameters (``w1`` or ``k_u``)."""
    time_limit_s: float = 120.0
    """Automatic stop after this long in control (s)."""
    countdown_s: float = 5.0
    """Countdown before control starts (s)."""

    @property
    def label(self) -> str:
        """``'practice of stirring'`` or ``'trial 3 of stirring'``."""
        return f"practice of {self.task}" if self.kind == "practice" else f"trial {self.number} of {self.task}"


def build_plan(study: Study, condition: str, task_order: tuple[str, ...] | list[str],
               practice: PracticeMode = "per_task") -> list[TrialSlot]:
    """Every slot of a participant in order (see the module docstring)."""
    if practice not in PRACTICE_MODES:
        raise ValueError(f"practice mode {practice!r} is unknown; known: {', '.join(PRACTICE_MODES)}")
    m = study.model
    slots: list[TrialSlot] = []
    for i, task in enumerate(task_order):
        study.task(task)  # validates the name
        if practice == "per_task" or (practice == "once" and i == 0):
            slots.append(TrialSlot(task, i, 0, "practice", "direct", {}, float(m.practice_max_s), float(m.countdown_s)))
        for number in range(1, m.trials_per_task + 1):
            setting = study.trial_setting(condition, number)
            slots.append(TrialSlot(task, i, number, "trial", setting.controller, dict(setting.params()),
                                   float(m.trial_time_limit_s), float(m.countdown_s)))
    return slots
