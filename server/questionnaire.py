"""Validating questionnaire answers against the study's items (7-point by default)."""

from __future__ import annotations

from studies.schema import QuestionnaireModel

from server.errors import QuestionnaireError


def check_answers(model: QuestionnaireModel | None, answers) -> list[int | None]:
    """``answers`` as a list with one entry per item: an int in 1..points, or None for a skipped item.

    Accepts a list/tuple in item order. Raises QuestionnaireError naming the item and what is allowed.
    """
    if model is None:
        raise QuestionnaireError("this study has no questionnaire")
    n, points = len(model.items), model.points
    if isinstance(answers, (str, bytes)) or not isinstance(answers, (list, tuple)):
        raise QuestionnaireError(f"answers must be a list of {n} ratings (1..{points}, None = skipped); got {type(answers).__name__}")
    if len(answers) != n:
        raise QuestionnaireError(f"the questionnaire has {n} items; got {len(answers)} answers")
    out: list[int | None] = []
    for i, (item, value) in enumerate(zip(model.items, answers), start=1):
        if value is None:
            out.append(None)
            continue
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= points:
            raise QuestionnaireError(
                f"item {i} ({item.scale}: {item.text!r}) must be an integer 1..{points} "
                f"(1 = strongly disagree, {points} = strongly agree) or None if skipped; got {value!r}"
            )
        out.append(int(value))
    return out
