import pytest

from server import FakeClock, Session, build_plan
from studies import load_study

STUDY = load_study()


@pytest.mark.parametrize("condition", STUDY.condition_names)
def test_per_task_practice_then_the_conditions_six_trials(condition):
    order = ("stirring", "toy_on_peg", "pouring")
    plan = build_plan(STUDY, condition, order, practice="per_task")
    assert len(plan) == 3 * 7
    schedule = STUDY.model.conditions[condition].schedule
    for i, task in enumerate(order):
        slots = plan[i * 7:(i + 1) * 7]
        assert [s.task for s in slots] == [task] * 7 and all(s.task_index == i for s in slots)
        practice, trials = slots[0], slots[1:]
        assert (practice.kind, practice.number, practice.controller, practice.practice) == ("practice", 0, "direct", "task")
        assert practice.time_limit_s == 240.0 and practice.countdown_s == 5.0
        assert [t.number for t in trials] == [1, 2, 3, 4, 5, 6]
        assert trials[0].controller == "direct" and trials[-1].controller == "direct"
        assert [(t.controller, t.parameters) for t in trials] == [(s.controller, s.params()) for s in schedule]
        assert all(t.time_limit_s == 120.0 and t.countdown_s == 5.0 for t in trials)


def test_sdc_schedule_is_the_papers_scaffolding():
    trials = [s for s in build_plan(STUDY, "sdc", STUDY.task_names) if s.task == "stirring" and s.kind == "trial"]
    assert [t.parameters.get("w1") for t in trials] == [None, 0.1, 0.4, 0.7, 1.0, None]


def test_practice_once_in_free_space_is_the_study_default_and_none():
    # Issue 13 (2), section 5.3: one free-space practice after the countdown, before the first task.
    assert STUDY.model.practice == "once"
    once = build_plan(STUDY, "svf", ("pouring", "stirring", "toy_on_peg"))
    assert once == build_plan(STUDY, "svf", ("pouring", "stirring", "toy_on_peg"), practice="once")
    assert [(s.task, s.practice, s.time_limit_s, s.label) for s in once if s.kind == "practice"] == [
        ("pouring", "free_space", 240.0, "practice (free space)")]
    assert once[0].kind == "practice" and len(once) == 1 + 3 * 6
    assert not [s for s in build_plan(STUDY, "svf", STUDY.task_names, practice="none") if s.kind == "practice"]
    with pytest.raises(ValueError, match="per_task, once, none"):
        build_plan(STUDY, "svf", STUDY.task_names, practice="twice")


def test_session_plan_uses_the_participants_condition_and_order(tmp_path):
    with Session.create(tmp_path / "s", seed=3, clock=FakeClock()) as session:
        p = session.register_participant("P01")
        plan = session.plan("P01")
        assert tuple(dict.fromkeys(s.task for s in plan)) == p.task_order
        assert plan == build_plan(session.study, p.condition, p.task_order)
        assert session.next_slot("P01") == plan[0]
