"""Questionnaire answers: validation against the study's items (7-point by default) and the draft being filled.

Every item needs an answer: a rating 1..points, or the explicit :data:`DECLINED` ("prefer not to
answer"), stored as such. An incomplete set is refused with the items named. Sessions of older
versions may hold ``None`` (skipped) items; they are read as before.
"""

from __future__ import annotations

import threading

from studies.schema import QuestionnaireModel

from server.errors import QuestionnaireError

DECLINED = "prefer_not_to_answer"
"""The stored answer of an item the participant chose not to answer."""

Answer = int | str
"""A rating 1..points, or :data:`DECLINED`."""


def _allowed(points: int) -> str:
    return f"a rating 1..{points} (1 = strongly disagree, {points} = strongly agree) or 'prefer not to answer'"


def check_answers(model: QuestionnaireModel | None, answers) -> list[Answer]:
    """``answers`` as a list with one entry per item: an int in 1..points, or :data:`DECLINED`.

    Accepts a list/tuple in item order. Raises QuestionnaireError naming the items and what is allowed.
    """
    if model is None:
        raise QuestionnaireError("this study has no questionnaire")
    n, points = len(model.items), model.points
    if isinstance(answers, (str, bytes)) or not isinstance(answers, (list, tuple)):
        raise QuestionnaireError(f"answers must be a list of {n} answers ({_allowed(points)}); got {type(answers).__name__}")
    if len(answers) != n:
        raise QuestionnaireError(f"the questionnaire has {n} items; got {len(answers)} answers")
    unanswered = [i for i, v in enumerate(answers, start=1) if v is None]
    if unanswered:
        raise QuestionnaireError(f"{_items(model, unanswered)} {'has' if len(unanswered) == 1 else 'have'} no answer: "
                                 f"give each {_allowed(points)}")
    out: list[Answer] = []
    for i, (item, value) in enumerate(zip(model.items, answers), start=1):
        if value == DECLINED:
            out.append(DECLINED)
            continue
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= points:
            raise QuestionnaireError(f"item {i} ({item.scale}: {item.text!r}) must be {_allowed(points)}; got {value!r}")
        out.append(int(value))
    return out


def _items(model: QuestionnaireModel, numbers: list[int]) -> str:
    named = [f"{k} (\u201c{model.items[k - 1].text}\u201d)" for k in numbers]
    return ("item " if len(named) == 1 else "items ") + ", ".join(named)


class QuestionnaireDraft:
    """The answers being given on the participant's screen (in memory until confirmed; thread-safe).

    ``set`` records one item; ``review`` checks the whole set (naming what is missing) and moves to the
    confirm step; ``confirmed`` returns the final answers to store. The experimenter's console reads
    :meth:`progress` only: how many items are answered, never which answers.
    """

    def __init__(self, model: QuestionnaireModel, participant: str) -> None:
        self.model = model
        self.participant = participant
        self._answers: list[Answer | None] = [None] * len(model.items)
        self._reviewing = False
        self._lock = threading.Lock()

    def set(self, item: int, value: Answer) -> None:
        """Answer ``item`` (1-based) with a rating or :data:`DECLINED`; leaves the confirm step."""
        n = len(self.model.items)
        if not isinstance(item, int) or not 1 <= item <= n:
            raise QuestionnaireError(f"item must be 1..{n}; got {item!r}")
        if value != DECLINED and (isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= self.model.points):
            raise QuestionnaireError(f"item {item} must be {_allowed(self.model.points)}; got {value!r}")
        with self._lock:
            self._answers[item - 1] = value
            self._reviewing = False

    def answer(self, item: int) -> Answer | None:
        with self._lock:
            return self._answers[item - 1]

    def unanswered(self) -> list[int]:
        with self._lock:
            return [i for i, v in enumerate(self._answers, start=1) if v is None]

    def progress(self) -> tuple[int, int, bool]:
        """``(answered, items, at the confirm step)``: what the experimenter may see."""
        with self._lock:
            return sum(v is not None for v in self._answers), len(self._answers), self._reviewing

    def review(self) -> list[Answer]:
        """Check the answers and go to the confirm step; raises QuestionnaireError naming the unanswered items."""
        with self._lock:
            values = check_answers(self.model, list(self._answers))
            self._reviewing = True
            return values

    def back(self) -> None:
        """Leave the confirm step to change answers."""
        with self._lock:
            self._reviewing = False

    def confirmed(self) -> list[Answer]:
        """The final answers (only from the confirm step)."""
        with self._lock:
            if not self._reviewing:
                raise QuestionnaireError("review the answers first: they become final only after the confirm step")
            return check_answers(self.model, list(self._answers))
