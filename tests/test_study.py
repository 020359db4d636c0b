"""Paper section 5.3 as data: the study file loads, validates and errors name the field."""

import textwrap

import pytest

from studies import StudyError, load_study


def test_the_paper_study_has_its_tasks_conditions_and_schedules():
    study = load_study()
    m = study.model
    assert study.task_names == ["toy_on_peg", "pouring", "stirring"]
    assert set(study.condition_names) == {"sdc", "svf", "direct", "overhelp"}
    assert m.trials_per_task == 6 and m.trial_time_limit_s == 120 and m.countdown_s == 5
    assert [s.w1 for s in m.conditions["sdc"].schedule[1:5]] == [0.1, 0.4, 0.7, 1.0]
    assert [s.k_u for s in m.conditions["svf"].schedule[1:5]] == [0.1, 0.4, 0.7, 1.0]
    assert [s.w1 for s in m.conditions["overhelp"].schedule[1:5]] == [0.1] * 4
    for cond in m.conditions.values():
        assert cond.schedule[0].controller == "direct" and cond.schedule[-1].controller == "direct"
    assert [len(study.segments(t)) for t in study.task_names] == [3, 4, 1]
    assert study.segments("stirring")[0].laps == 5
    assert m.svf.k_b == 0.2
    assert len(m.questionnaire.items) == 10
    assert sum(i.inverted for i in m.questionnaire.items) == 1


def test_pouring_has_a_rotation_curve_to_the_pour_orientation():
    pour = load_study().segments("pouring")[2]
    assert pour.name == "pour"
    assert pour.curve.goal[3] == pytest.approx(1.75)
    assert pour.curve.start[3] == pytest.approx(0.0)


def _write(tmp_path, text):
    path = tmp_path / "study.yaml"
    base = (load_study().path).read_text()
    path.write_text(base.replace("trials_per_task: 6 ", text) if text else base)
    return path


def test_errors_name_the_field_and_the_allowed_values(tmp_path):
    base = load_study().path.read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(base.replace("{controller: sdc, w1: 0.4}", "{controller: sdc, w1: 1.4}", 1))
    with pytest.raises(StudyError, match=r"conditions\.sdc\.schedule\.2\.w1.*less than or equal to 1"):
        load_study(bad)
    bad.write_text(base.replace("{controller: svf, k_u: 0.1}", "{controller: pid, k_u: 0.1}", 1))
    with pytest.raises(StudyError, match=r"controller.*'direct', 'sdc' or 'svf'"):
        load_study(bad)
    bad.write_text(base.replace("trials_per_task: 6", "trials_per_task: 7"))
    with pytest.raises(StudyError, match="schedule has 6 trials; trials_per_task is 7"):
        load_study(bad)
    bad.write_text(base + "\nsurprise: 1\n")
    with pytest.raises(StudyError, match="surprise"):
        load_study(bad)
    bad.write_text(textwrap.dedent("name: [unclosed"))
    with pytest.raises(StudyError, match="not valid YAML"):
        load_study(bad)


def test_unknown_names_list_the_known_ones():
    study = load_study()
    with pytest.raises(StudyError, match="unknown task 'pour'; known: toy_on_peg, pouring, stirring"):
        study.task("pour")
    with pytest.raises(StudyError, match="unknown condition"):
        study.trial_setting("sdcx", 1)
    with pytest.raises(StudyError, match=r"trial must be an integer in 1\.\.6"):
        study.trial_setting("sdc", 7)
    with pytest.raises(StudyError, match="unknown study 'nope'; known: paper_hri2018"):
        load_study("nope")


def test_the_cli_default_study_is_the_library_default():
    import argparse

    from sdc.study_argument import DEFAULT_STUDY, add_study_argument
    from studies import DEFAULT_STUDY as LIBRARY_DEFAULT

    assert DEFAULT_STUDY == LIBRARY_DEFAULT
    parser = argparse.ArgumentParser()
    add_study_argument(parser)
    assert parser.parse_args([]).study == LIBRARY_DEFAULT
    assert parser.parse_args(["--study", "x.yaml"]).study == "x.yaml"
