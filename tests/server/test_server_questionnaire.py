import pytest

from server import FakeClock, QuestionnaireError, Session, check_answers
from server.questionnaire import DECLINED, QuestionnaireDraft
from server_helpers import run_trial_to_end, study_file
from studies import load_study

Q = load_study().model.questionnaire


def test_answers_are_validated():
    assert check_answers(Q, [1, 2, 3, 4, 5, 6, 7, 1, 2, 3]) == [1, 2, 3, 4, 5, 6, 7, 1, 2, 3]
    assert check_answers(Q, [4, DECLINED, 4, 4, 4, 4, 4, 4, 4, 4])[1] == DECLINED  # explicit: prefer not to answer
    with pytest.raises(QuestionnaireError, match="10 items; got 9"):
        check_answers(Q, [4] * 9)
    with pytest.raises(QuestionnaireError, match=r"item 3 \(robot_intelligence.*1\.\.7"):
        check_answers(Q, [4, 4, 8, 4, 4, 4, 4, 4, 4, 4])
    for bad in (0, 3.5, True, "5"):
        with pytest.raises(QuestionnaireError):
            check_answers(Q, [bad] + [4] * 9)
    with pytest.raises(QuestionnaireError, match="list"):
        check_answers(Q, "4444444444")


def test_questionnaire_after_the_three_tasks_and_never_changed(tmp_path):
    clock = FakeClock()
    short = study_file(tmp_path, trials_per_task=1, conditions={
        c: {"title": c, "schedule": [{"controller": "direct"}]} for c in ("sdc", "svf", "direct", "overhelp")})
    with Session.create(tmp_path / "s", short, seed=3, clock=clock, practice="none") as s:
        s.register_participant("P01")
        with pytest.raises(QuestionnaireError, match="comes after the tasks: P01 still has trial 1"):
            s.submit_questionnaire("P01", [4] * 10)
        for _ in range(3):
            run_trial_to_end(s, clock, "P01")
        assert s.is_finished("P01")
        # Issue 13 (3): items 1-9 answered, 10 left blank: refused, naming item 10; nothing stored.
        with pytest.raises(QuestionnaireError, match=r"item 10 \(“The robot and I are working towards mutually "
                           r"agreed upon goals.”\) has no answer: give each a rating 1..7 .* or 'prefer not to answer'"):
            s.submit_questionnaire("P01", [5, 6, 4, 4, 5, 6, 6, 5, 2, None])
        assert s.questionnaire("P01") is None
        s.submit_questionnaire("P01", [5, 6, 4, 4, 5, 6, 6, 5, 2, DECLINED])
        with pytest.raises(QuestionnaireError, match="already submitted"):
            s.submit_questionnaire("P01", [1] * 10)
        assert s.questionnaire("P01") == [5, 6, 4, 4, 5, 6, 6, 5, 2, DECLINED]
        text = (tmp_path / "s" / "summaries" / "questionnaire.csv").read_text().splitlines()
    assert text[0].split(",")[3:] == ["q1_fluency", "q2_fluency", "q3_robot_intelligence", "q4_robot_intelligence",
                                      "q5_robot_intelligence", "q6_trust", "q7_trust", "q8_goal_understanding",
                                      "q9_goal_understanding_inverted", "q10_goal_understanding"]
    assert text[1].startswith("P01,") and text[1].endswith(",5,6,4,4,5,6,6,5,2,prefer_not_to_answer")


def test_the_draft_names_what_is_missing_and_is_final_only_after_the_confirm_step():
    draft = QuestionnaireDraft(Q, "P01")
    for i in range(1, 10):
        draft.set(i, 4)
    assert draft.progress() == (9, 10, False) and draft.unanswered() == [10]
    with pytest.raises(QuestionnaireError, match="review the answers first"):
        draft.confirmed()
    with pytest.raises(QuestionnaireError, match=r"^item 10 "):
        draft.review()
    draft.set(10, DECLINED)
    assert draft.review()[9] == DECLINED and draft.progress() == (10, 10, True)
    draft.set(3, 7)  # a change leaves the confirm step
    assert draft.progress()[2] is False
    with pytest.raises(QuestionnaireError, match="review"):
        draft.confirmed()
    draft.review()
    assert draft.confirmed() == [4, 4, 7, 4, 4, 4, 4, 4, 4, DECLINED]
    with pytest.raises(QuestionnaireError, match="1..7"):
        draft.set(1, 8)


def test_a_withdrawn_participant_may_answer_and_gets_no_more_trials(tmp_path):
    with Session.create(tmp_path / "s", seed=3, clock=FakeClock()) as s:
        s.register_participant("P01")
        s.withdraw("P01", "felt unwell")
        with pytest.raises(ValueError, match="withdrawn"):
            s.start("P01")
        s.submit_questionnaire("P01", [4, 5, 3, 4, 4, 6, 2, 4, 7, DECLINED])
        assert s.questionnaire("P01") == [4, 5, 3, 4, 4, 6, 2, 4, 7, DECLINED]  # stored, not just accepted
        with pytest.raises(QuestionnaireError, match="already submitted"):
            s.submit_questionnaire("P01", [1] * 10)
        rows = (tmp_path / "s" / "summaries" / "questionnaire.csv").read_text().splitlines()
        assert [r for r in rows if r.startswith("P01,")][0].endswith(",4,5,3,4,4,6,2,4,7,prefer_not_to_answer")
    with Session.open(tmp_path / "s", clock=FakeClock()) as again:  # in the database, not in memory
        assert again.questionnaire("P01") == [4, 5, 3, 4, 4, 6, 2, 4, 7, DECLINED]
