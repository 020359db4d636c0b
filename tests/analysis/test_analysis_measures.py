"""The measures and statistics against worked examples computed independently here (by hand, textbook formulas)."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from analysis_session_helpers import Builder
from scipy import stats as st

from analysis import compare_conditions, compute, cronbach_alpha, learning_ratio, load_session, significance_marker


# -- L, hand-computed ---------------------------------------------------------------------------------

def _play_known(b: Builder, pid: str) -> dict[str, float]:
    """Every slot of ``pid`` with a known outcome; returns the hand-computed L per task."""
    expected = {}
    for slot in b.session.plan(pid):
        task, n = slot.task, slot.number
        segs = b.segments(task)
        if task == "toy_on_peg":      # 3 segments
            if n == 1:
                b.trial(pid, "complete", times=(10, 20, 30))           # p = (90/120) * 3/3 = 0.75
            elif n == 6:
                b.trial(pid, "complete", times=(8, 16, 24))            # p = (96/120) = 0.8
            else:
                b.trial(pid, "timeout", times=(5,))
        elif task == "pouring":       # 4 segments
            if n == 1:
                b.trial(pid, "timeout", times=(10, 20))                # timed out: t = t_max, p = 0
            elif n == 6:
                b.trial(pid, "fail", times=(10, 20, 30), at=60)        # failed: unfinished, t = t_max: p = 0
            else:
                b.trial(pid, "complete", times=(5, 6, 7, 8))
        else:                         # stirring: 1 segment, edge hits, e_max 20
            assert task == "stirring" and segs == 1
            if n == 1:
                b.trial(pid, "complete", times=(60,), hits=2)          # p = (60/120) * (18/20) = 0.45
            elif n == 6:
                b.trial(pid, "complete", times=(30,))                  # p = 0.75
            else:
                b.trial(pid, "timeout", hits=25)                       # e clipped to 20: p = 0
    expected["toy_on_peg"] = (1 + 0.8) / (1 + 0.75)
    expected["pouring"] = (1 + 0.0) / (1 + 0.0)
    expected["stirring"] = (1 + 0.75) / (1 + 0.45)
    return expected


def test_L_per_participant_and_task_matches_the_hand_computed_values(tmp_path):
    b = Builder(tmp_path / "s")
    condition = b.register("P01")
    expected = _play_known(b, "P01")
    b.close()
    result = compute(load_session(tmp_path / "s"))
    got = {r.task: r for r in result.learning}
    assert set(got) == {"toy_on_peg", "pouring", "stirring"}
    for task, L in expected.items():
        assert got[task].L == pytest.approx(L, rel=1e-15), task
        assert got[task].condition == condition
    assert got["toy_on_peg"].p_before == pytest.approx(0.75) and got["toy_on_peg"].p_after == pytest.approx(0.8)
    assert got["pouring"].p_before == 0.0 and got["pouring"].p_after == 0.0
    assert got["stirring"].p_before == pytest.approx(0.45)


def test_learning_ratio_checks_its_range():
    assert learning_ratio(0.0, 1.0) == 2.0 and learning_ratio(1.0, 0.0) == 0.5
    with pytest.raises(ValueError, match="p_after"):
        learning_ratio(0.2, 1.5)


# -- Cronbach's alpha --------------------------------------------------------------------------------

def test_cronbach_alpha_equals_the_covariance_matrix_formula():
    rng = np.random.default_rng(4)
    latent = rng.normal(4, 1, 30)
    x = np.clip(np.round(latent[:, None] + rng.normal(0, 0.8, (30, 3))), 1, 7)
    C = np.cov(x, rowvar=False)  # textbook: alpha = k/(k-1) * (1 - tr(C) / sum(C))
    k = x.shape[1]
    assert cronbach_alpha(x) == pytest.approx(k / (k - 1) * (1 - np.trace(C) / C.sum()), rel=1e-12)
    # a small worked example by hand: items (1,2,3),(2,3,4),(3,3,5): item vars 1, 1/3, 1; totals 6, 9, 11 -> var 19/3
    assert cronbach_alpha([[1, 2, 3], [2, 3, 4], [3, 3, 5]]) == pytest.approx(1.5 * (1 - (7 / 3) / (19 / 3)))
    assert cronbach_alpha([[1, 1], [1, 1]]) is None  # no variance
    assert cronbach_alpha([[1, 2]]) is None          # one case


# -- ANOVA and t-tests ------------------------------------------------------------------------------

def _anova_by_hand(groups):
    allv = np.concatenate(groups)
    grand = allv.mean()
    ss_between = sum(len(g) * (np.mean(g) - grand) ** 2 for g in groups)
    ss_within = sum(((np.asarray(g) - np.mean(g)) ** 2).sum() for g in groups)
    df_b, df_w = len(groups) - 1, len(allv) - len(groups)
    F = (ss_between / df_b) / (ss_within / df_w)
    return F, df_b, df_w, st.f.sf(F, df_b, df_w)


def _t_by_hand(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    na, nb = len(a), len(b)
    sp2 = ((na - 1) * a.var(ddof=1) + (nb - 1) * b.var(ddof=1)) / (na + nb - 2)
    t = (a.mean() - b.mean()) / math.sqrt(sp2 * (1 / na + 1 / nb))
    df = na + nb - 2
    return t, df, 2 * st.t.sf(abs(t), df)


def test_anova_and_t_tests_match_sums_of_squares_and_pooled_variance():
    groups = {"sdc": [1.30, 1.42, 1.25, 1.51], "svf": [1.05, 1.12, 0.98], "direct": [1.10, 1.00, 1.21, 0.95, 1.02],
              "overhelp": [1.15, 1.02, 1.08]}
    results = compare_conditions("L stirring", groups)
    anova = results[0]
    F, df_b, df_w, p = _anova_by_hand(list(groups.values()))
    assert anova.test == "anova" and anova.ran
    assert anova.statistic == pytest.approx(F) and anova.p == pytest.approx(p) and anova.df == f"{df_b}, {df_w}"
    assert anova.n == {"sdc": 4, "svf": 3, "direct": 5, "overhelp": 3}
    for other, r in zip(("svf", "direct", "overhelp"), results[1:]):
        t, df, p = _t_by_hand(groups["sdc"], groups[other])
        assert r.comparison == f"sdc vs {other}" and r.ran
        assert r.statistic == pytest.approx(t) and r.df == str(df) and r.p == pytest.approx(p)
        assert r.p_corrected == pytest.approx(min(1.0, 3 * p))


def test_bonferroni_is_capped_at_1_and_markers_follow_figure_5():
    results = compare_conditions("x", {"sdc": [1.0, 2.0, 3.0], "b": [1.1, 2.1, 2.9], "c": [5, 6, 7.0], "d": [1, 2, 3.2]})
    by = {r.comparison: r for r in results}
    assert by["sdc vs b"].p > 1 / 3 and by["sdc vs b"].p_corrected == 1.0
    assert by["sdc vs c"].p_corrected == pytest.approx(3 * by["sdc vs c"].p)
    assert [significance_marker(p) for p in (0.009, 0.049, 0.099, 0.10, None)] == ["**", "*", "\u2020", "", ""]


def test_a_group_with_n_below_2_is_left_out_and_its_test_skipped_and_said_so():
    results = compare_conditions("L pouring", {"sdc": [1.2, 1.3, 1.1], "svf": [1.0], "direct": [0.9, 1.0], "overhelp": []})
    anova = results[0]
    assert anova.ran and anova.comparison == "sdc, direct" and anova.df == "1, 3"
    assert "svf (n = 1)" in anova.note and "overhelp (n = 0)" in anova.note
    by = {r.comparison: r for r in results[1:]}
    assert not by["sdc vs svf"].ran and "n < 2" in by["sdc vs svf"].note
    assert not by["sdc vs overhelp"].ran
    assert by["sdc vs direct"].ran and by["sdc vs direct"].note == "Bonferroni x3"  # still x3: the planned family
    nothing = compare_conditions("L x", {"sdc": [1.0], "svf": [1.0]})
    assert not nothing[0].ran and "needs 2" in nothing[0].note


# -- a whole small study, end to end through the session database ----------------------------------

def test_the_written_tables_hold_the_same_tests_as_computed_by_hand(tmp_path):
    b = Builder(tmp_path / "s", seed=3)
    rng = np.random.default_rng(0)
    pids = [f"P{i:02d}" for i in range(1, 9)]  # balanced blocks of 4: two per condition
    answers_of = {}
    L_toy = {}
    for pid in pids:
        cond = b.register(pid)
        t_after = float(rng.uniform(20, 100))
        for slot in b.session.plan(pid):
            if slot.task == "toy_on_peg" and slot.number in (1, 6):
                t_end = 60.0 if slot.number == 1 else t_after
                b.trial(pid, "complete", times=(t_end / 3, 2 * t_end / 3, t_end))
            else:
                b.trial(pid, "timeout")
        # p at full precision, as server.summary.trial_rows gives it to the analysis (issue 13: no rounding)
        L_toy[pid] = (cond, (1 + (120 - t_after) / 120) / (1 + 0.5))
        answers = [int(x) for x in rng.integers(1, 8, 10)]
        answers_of[pid] = (cond, answers)
        b.session.submit_questionnaire(pid, answers)
    b.close()
    from analysis import analyze

    result = analyze(tmp_path / "s", tmp_path / "out", progress=None)
    groups = {c: [L for cc, L in L_toy.values() if cc == c] for c in ("sdc", "svf", "direct", "overhelp")}
    assert all(len(v) == 2 for v in groups.values())
    F, df_b, df_w, p = _anova_by_hand(list(groups.values()))
    with open(tmp_path / "out" / "tests.csv") as f:
        rows = {(r["measure"], r["comparison"]): r for r in csv.DictReader(f)}
    anova = rows[("L toy_on_peg", "sdc, svf, direct, overhelp")]
    # computed to float precision and written at full precision (tables._cell: repr round-trips)
    computed = next(t for t in result.tests if t.measure == "L toy_on_peg" and t.test == "anova")
    assert computed.statistic == pytest.approx(F, rel=1e-9) and computed.p == pytest.approx(p, rel=1e-9)
    assert float(anova["statistic"]) == computed.statistic and anova["df"] == "3, 4"
    assert float(anova["p"]) == computed.p
    # goal understanding: q8, q9 inverted (8 - x), q10; the score is their mean
    scores = {r["participant"]: r for r in result.scores}
    for pid, (cond, a) in answers_of.items():
        assert scores[pid]["goal_understanding"] == pytest.approx((a[7] + (8 - a[8]) + a[9]) / 3)
        assert scores[pid]["fluency"] == pytest.approx((a[0] + a[1]) / 2)
    gu = np.array([[a[7], 8 - a[8], a[9]] for _, a in answers_of.values()], float)
    C = np.cov(gu, rowvar=False)
    alpha = next(r for r in result.reliability if r.scale == "goal_understanding").alpha
    assert alpha == pytest.approx(1.5 * (1 - np.trace(C) / C.sum()))
    # pouring and stirring all timed out: L = 1 everywhere, no variance -> reported, not crashed on
    stir = rows[("L stirring", "sdc, svf, direct, overhelp")]
    assert stir["statistic"] == "" and "not finite" in stir["note"]
    html = (tmp_path / "out" / "report.html").read_text()
    assert "F = " in html and "Cronbach" in html
    assert "<td>Shared Dynamic Curves</td><td>2</td>" in html  # n per group, in every measure's table
