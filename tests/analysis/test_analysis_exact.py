"""Issue 13 (4, 5, 7): ``sdc analyze`` on a worked study equals pingouin/scipy to 1e-9, states each test's
direction, adds Cohen's d with its 95 % CI and eta squared; the report lists its files; the figures
draw each point once; every export carries a codebook.

The worked study is built here through the real session server (fake clock): 12 participants, three
per condition, toy-on-peg trials 1 and 6 completed at chosen times, every other slot timed out, so
L = (1 + (120 - t_after) / 120) / (1 + (120 - t_before) / 120) is known in closed form. The
reference numbers come from pingouin 0.7 (ANOVA with eta squared, t-tests, Cohen's d and its CI,
Cronbach's alpha), independently of analysis/statistics.py (which uses scipy and hand formulas).
"""

from __future__ import annotations

import csv

import numpy as np
import pandas as pd
import pingouin as pg
import pytest
from analysis_session_helpers import Builder

from sdc.cli import main as sdc_main

pytestmark = [pytest.mark.slow, pytest.mark.filterwarnings("ignore::DeprecationWarning"),
              pytest.mark.filterwarnings("ignore:The inplace keyword")]

TOL = 1e-9
CONDITIONS = ("sdc", "svf", "direct", "overhelp")


def _read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def worked(tmp_path_factory):
    root = tmp_path_factory.mktemp("exact")
    b = Builder(root / "s", seed=11)
    rng = np.random.default_rng(2018)
    expected_L, answers = {}, {}
    for i in range(12):
        pid = f"P{i + 1:02d}"
        cond = b.register(pid)
        # times with many significant digits: 6-digit rounding anywhere would show
        t_before = float(rng.uniform(40, 110))
        t_after = float(rng.uniform(15, 100)) - 7.0 * CONDITIONS.index(cond)
        for slot in b.session.plan(pid):
            if slot.task == "toy_on_peg" and slot.number in (1, 6):
                t = t_before if slot.number == 1 else t_after
                b.trial(pid, "complete", times=(t / 3, 2 * t / 3, t))
            else:
                b.trial(pid, "timeout")
        p_b, p_a = (120 - t_before) / 120, (120 - t_after) / 120
        expected_L[pid] = (cond, (1 + p_a) / (1 + p_b), p_b, p_a)
        answers[pid] = (cond, [int(x) for x in rng.integers(1, 8, 10)])
        b.session.submit_questionnaire(pid, answers[pid][1])
    b.close()
    out = root / "out"
    assert sdc_main(["analyze", str(root / "s"), "--out", str(out)]) == 0
    return root, out, expected_L, answers


def test_learning_is_exact(worked):
    _, out, expected, _ = worked
    rows = {r["participant"]: r for r in _read(out / "learning.csv") if r["task"] == "toy_on_peg"}
    assert len(rows) == 12
    trials = {(r["participant"], int(r["number"])): r for r in _read(worked[0] / "s" / "summaries" / "trials.csv")
              if r["task"] == "toy_on_peg" and r["kind"] == "trial"}
    for pid, (cond, L, p_b, p_a) in expected.items():
        r = rows[pid]
        assert r["condition"] == cond
        # The session clock counts whole ns, so t is the chosen time to within 1 ns (p to ~1e-11) ...
        assert abs(float(r["p_before"]) - p_b) < TOL and abs(float(r["p_after"]) - p_a) < TOL
        assert abs(float(r["L"]) - L) < TOL
        # ... and exactly what the session stored: nothing is rounded between trials.csv and learning.csv.
        assert float(r["p_before"]) == float(trials[(pid, 1)]["p"]) == (120 - float(trials[(pid, 1)]["time_s"])) / 120
        assert float(r["L"]) == (1 + float(trials[(pid, 6)]["p"])) / (1 + float(trials[(pid, 1)]["p"]))


def test_anova_and_t_tests_equal_pingouin_with_direction_and_effect_sizes(worked):
    _, out, expected, _ = worked
    tests = {(r["measure"], r["comparison"]): r for r in _read(out / "tests.csv")}
    df = pd.DataFrame([{"condition": c, "L": L} for c, L, _, _ in expected.values()])
    aov = pg.anova(data=df, dv="L", between="condition", detailed=True)
    row = tests[("L toy_on_peg", "sdc, svf, direct, overhelp")]
    assert abs(float(row["statistic"]) - aov["F"][0]) < TOL and abs(float(row["p"]) - aov["p_unc"][0]) < TOL
    assert row["effect"] == "eta_squared" and abs(float(row["effect_size"]) - aov["np2"][0]) < TOL
    assert row["df"] == f"{int(aov['DF'][0])}, {int(aov['DF'][1])}"
    groups = {c: np.array([L for cc, L, _, _ in expected.values() if cc == c]) for c in CONDITIONS}
    for other in CONDITIONS[1:]:
        r = tests[("L toy_on_peg", f"sdc vs {other}")]
        ref = pg.ttest(groups["sdc"], groups[other], correction=False)
        assert abs(float(r["statistic"]) - ref["T"].iloc[0]) < TOL
        assert abs(float(r["p"]) - ref["p_val"].iloc[0]) < TOL
        assert abs(float(r["p_corrected"]) - min(1.0, 3 * ref["p_val"].iloc[0])) < TOL
        d = pg.compute_effsize(groups["sdc"], groups[other], eftype="cohen")
        lo, hi = pg.compute_esci(stat=d, nx=3, ny=3, eftype="cohen", decimals=15)
        assert r["effect"] == "cohen_d" and abs(float(r["effect_size"]) - d) < TOL
        assert abs(float(r["ci95_low"]) - lo) < TOL and abs(float(r["ci95_high"]) - hi) < TOL
        assert r["direction"] == f"t > 0: sdc mean > {other} mean"
        assert (float(r["statistic"]) > 0) == (groups["sdc"].mean() > groups[other].mean())  # the sign convention holds


def test_cronbach_alpha_and_scale_tests_equal_pingouin(worked):
    _, out, _, answers = worked
    rel = {r["scale"]: r for r in _read(out / "reliability.csv")}
    gu = pd.DataFrame([[a[7], 8 - a[8], a[9]] for _, a in answers.values()])
    assert abs(float(rel["goal_understanding"]["alpha"]) - pg.cronbach_alpha(data=gu)[0]) < TOL
    scores = _read(out / "questionnaire_scores.csv")
    df = pd.DataFrame([{"condition": r["condition"], "trust": float(r["trust"])} for r in scores])
    aov = pg.anova(data=df, dv="trust", between="condition")
    row = next(r for r in _read(out / "tests.csv") if r["measure"] == "scale trust" and r["test"] == "anova")
    assert abs(float(row["statistic"]) - aov["F"][0]) < TOL and abs(float(row["effect_size"]) - aov["np2"][0]) < TOL


def test_report_states_rule_direction_effects_and_lists_every_file(worked):
    _, out, _, _ = worked
    html = (out / "report.html").read_text()
    assert "<b>t_max</b>" in html and "measures.unfinished_time" in html
    assert "t &gt; 0 (and Cohen's d &gt; 0) when sdc's mean is higher" in html
    assert "d = " in html and "&eta;&sup2; = " in html
    files = html.split("<h2>Files</h2>", 1)[1]
    for name in ("learning.csv", "tests.csv", "groups.csv", "missing.csv", "reliability.csv", "questionnaire_scores.csv",
                 "objective.png", "subjective.png", "codebook.csv", "codebook.md", "report.html"):
        assert f'href="{name}"' in files, name
        assert (out / name).is_file(), name


def test_the_analysis_codebook_describes_every_column_it_wrote(worked):
    root, out, _, _ = worked
    book = _read(out / "codebook.csv")
    described = {(r["file"], r["column"]) for r in book}
    for name in ("learning.csv", "tests.csv", "groups.csv", "missing.csv", "reliability.csv", "questionnaire_scores.csv"):
        with open(out / name) as f:
            header = next(csv.reader(f))
        missing = [c for c in header if (name, c) not in described]
        assert not missing, (name, missing)
    prov = {r["column"]: r["definition"] for r in book if r["file"] == "(provenance)"}
    assert len(prov["study_sha256"]) == 64 and prov["written_by"] and prov["unfinished_rule"] == "t_max"


def test_the_session_codebook_describes_every_summary_column(worked):
    root, _, _, _ = worked
    summaries = root / "s" / "summaries"
    book = _read(summaries / "codebook.csv")
    described = {(r["file"], r["column"]) for r in book}
    for name in ("trials.csv", "participants.csv", "questionnaire.csv"):
        with open(summaries / name) as f:
            header = next(csv.reader(f))
        missing = [c for c in header if (f"summaries/{name}", c) not in described]
        assert not missing, (name, missing)
    bases = {r["column"]: r["unit"] for r in book if r["file"] == "summaries/trials.csv"}
    assert bases["task_index"] == "0-based" and bases["number"] == "1-based"
    parts = _read(summaries / "participants.csv")
    assert min(int(r["block"]) for r in parts) == 1 and min(int(r["block_position"]) for r in parts) == 1  # 1-based
    md = (summaries / "codebook.md").read_text()
    assert "## summaries/trials.csv" in md and "| `trial_id` |" in md and "study_sha256" in md
    trials = _read(summaries / "trials.csv")
    assert all(r["trial_id"] for r in trials) and len({r["trial_id"] for r in trials}) == len(trials)


def test_each_point_is_drawn_once_and_outliers_are_marked_not_duplicated():
    from analysis.figures import boxplot_figure

    values = [1.0, 1.1, 1.2, 1.15, 1.05, 1.12, 1.08, 3.0]  # n = 8, one outlier
    fig = boxplot_figure([("L", {"sdc": values, "svf": [1.0, 1.2]}, [])], ylabel="L")
    ax = fig.axes[0]
    dots = sum(len(c.get_offsets()) for c in ax.collections)
    fliers = sum(len(line.get_xdata()) for line in ax.lines if line.get_marker() not in ("None", None, ""))
    assert dots + fliers == len(values) + 2  # 10 values, 10 marks (the old figure drew 11: the outlier twice)
    from analysis.figures import outliers

    assert outliers(np.array(values)).tolist() == [False] * 7 + [True]
    rings = [c for c in ax.collections if c.get_gid() == "outliers"]
    assert sum(len(c.get_offsets()) for c in rings) == 1
