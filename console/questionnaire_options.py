"""The questionnaire's answer options: not answered, then 1 (strongly disagree) .. points (strongly agree)."""

from __future__ import annotations

UNANSWERED = "— not answered —"


def answer_options(points: int) -> list[str]:
    """Dropdown options: not answered, then ``1 = strongly disagree`` .. ``points = strongly agree``."""
    labels = []
    for k in range(1, points + 1):
        suffix = " strongly disagree" if k == 1 else (" strongly agree" if k == points else "")
        labels.append(f"{k}{suffix}")
    return [UNANSWERED, *labels]


def parse_answer(option: str) -> int | None:
    """The rating of a dropdown option (None when not answered)."""
    if option == UNANSWERED:
        return None
    return int(option.split(" ", 1)[0])
