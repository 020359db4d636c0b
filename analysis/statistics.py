"""The tests of section 5.4 (DESIGN decision 9), from scipy.stats.

Per measure (a task's L, a questionnaire scale): a one-way ANOVA over the conditions
(``scipy.stats.f_oneway``) and the reference condition (SDC) against each other condition by
Student's t-test (``scipy.stats.ttest_ind``, ``equal_var=True``), its p multiplied by the number of
planned comparisons (3 with four conditions: Bonferroni) and capped at 1. The correction factor is
the number of *planned* comparisons even when one of them is skipped, so a missing group never
makes the others look stronger.

Direction: t is computed as reference minus other (``ttest_ind(reference, other)``), so t > 0 when the
reference group's mean is higher; every t-test row says so in ``direction``.

Effect sizes: per t-test Cohen's d = (mean_ref - mean_other) / s_pooled (s_pooled from both groups'
sample variances, ddof 1; the same sign as t) with its 95 % confidence interval
d +- t_{0.975, n1+n2-2} * sqrt((n1 + n2) / (n1 n2) + d^2 / (2 (n1 + n2))) (the normal-theory interval
of R's effsize::cohen.d with noncentral = FALSE, and pingouin's compute_esci); per ANOVA eta squared =
SS_between / SS_total (for one factor equal to partial eta squared).

Missing data: only observed values enter (no imputation). A group with fewer than 2 values is left
out of every test of that measure (reported); the ANOVA needs at least 2 remaining groups, a t-test
both of its groups. A test whose statistic is not finite (no variance at all) is reported as such.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

MIN_GROUP_N = 2
"""Fewest values a group needs to enter a test."""


@dataclass(frozen=True)
class GroupSummary:
    measure: str
    condition: str
    n: int
    mean: float | None
    sd: float | None
    median: float | None


@dataclass(frozen=True)
class TestResult:
    """One test that ran, or was planned and skipped (``ran`` False, ``note`` says why)."""

    measure: str
    test: str
    """``anova`` or ``t-test``."""
    comparison: str
    """``sdc, svf, direct, overhelp`` (ANOVA) or ``sdc vs svf`` (t-test)."""
    ran: bool
    statistic: float | None = None
    """F (ANOVA) or t (t-test; positive when the reference group's mean is higher)."""
    df: str = ""
    """``"3, 28"`` (between, within) for F; ``"14"`` for t."""
    p: float | None = None
    """Uncorrected p."""
    p_corrected: float | None = None
    """t-tests: min(1, p x planned comparisons); ANOVA: same as p."""
    n: dict = field(default_factory=dict)
    """Condition -> n of the values that entered."""
    note: str = ""
    direction: str = ""
    """t-tests: ``t > 0: sdc mean > svf mean`` (the sign convention of t and d)."""
    effect: str = ""
    """``cohen_d`` (t-test) or ``eta_squared`` (ANOVA)."""
    effect_size: float | None = None
    ci95_low: float | None = None
    """95 % confidence interval of Cohen's d (t-tests only)."""
    ci95_high: float | None = None

    @property
    def stars(self) -> str:
        """Figure 5's marker of the corrected p: ``**`` < .01, ``*`` < .05, ``†`` < .10, else ``""``."""
        return significance_marker(self.p_corrected)


TEST_COLUMNS = ["measure", "test", "comparison", "ran", "statistic", "df", "p", "p_corrected", "marker", "direction",
                "effect", "effect_size", "ci95_low", "ci95_high", "n", "note"]


def significance_marker(p: float | None) -> str:
    if p is None or not math.isfinite(p):
        return ""
    return "**" if p < 0.01 else "*" if p < 0.05 else "\u2020" if p < 0.10 else ""


def summarize(measure: str, groups: dict[str, list[float]]) -> list[GroupSummary]:
    out = []
    for condition, values in groups.items():
        v = np.asarray(values, dtype=np.float64)
        out.append(GroupSummary(measure, condition, len(v), float(v.mean()) if len(v) else None,
                                float(v.std(ddof=1)) if len(v) > 1 else None, float(np.median(v)) if len(v) else None))
    return out


def _finite(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def eta_squared(groups: list[np.ndarray]) -> float | None:
    """SS_between / SS_total of a one-way layout; None when there is no variance at all."""
    allv = np.concatenate(groups)
    grand = allv.mean()
    ss_total = float(np.sum((allv - grand) ** 2))
    if ss_total == 0.0:
        return None
    ss_between = float(sum(len(g) * (g.mean() - grand) ** 2 for g in groups))
    return ss_between / ss_total


def cohens_d(a: np.ndarray, b: np.ndarray) -> tuple[float | None, float | None, float | None]:
    """``(d, ci95_low, ci95_high)`` of two independent groups (see the module docstring); Nones without variance."""
    from scipy import stats

    n1, n2 = len(a), len(b)
    pooled = math.sqrt(((n1 - 1) * np.var(a, ddof=1) + (n2 - 1) * np.var(b, ddof=1)) / (n1 + n2 - 2))
    if pooled == 0.0:
        return None, None, None
    d = float((a.mean() - b.mean()) / pooled)
    se = math.sqrt((n1 + n2) / (n1 * n2) + d * d / (2 * (n1 + n2)))
    crit = float(stats.t.ppf(0.975, n1 + n2 - 2))
    return d, d - crit * se, d + crit * se


def compare_conditions(measure: str, groups: dict[str, list[float]], reference: str = "sdc") -> list[TestResult]:
    """The ANOVA and the reference-vs-other t-tests of one measure (``groups``: condition -> values, in order)."""
    ns = {c: len(v) for c, v in groups.items()}
    usable = {c: np.asarray(v, dtype=np.float64) for c, v in groups.items() if len(v) >= MIN_GROUP_N}
    small = [f"{c} (n = {n})" for c, n in ns.items() if n < MIN_GROUP_N]
    left_out = f"left out for n < {MIN_GROUP_N}: {', '.join(small)}" if small else ""
    results: list[TestResult] = []
    comparison = ", ".join(groups)
    if len(usable) >= 2:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            from scipy import stats

            res = stats.f_oneway(*usable.values())
        n_total = sum(len(v) for v in usable.values())
        df = f"{len(usable) - 1}, {n_total - len(usable)}"
        F, p = _finite(res.statistic), _finite(res.pvalue)
        note = left_out if F is not None else "; ".join(x for x in (left_out, "F not finite (no variance)") if x)
        results.append(TestResult(measure, "anova", ", ".join(usable), True, F, df, p, p,
                                  {c: len(v) for c, v in usable.items()}, note, effect="eta_squared",
                                  effect_size=eta_squared(list(usable.values()))))
    else:
        results.append(TestResult(measure, "anova", comparison, False, n=ns,
                                  note=f"skipped: {len(usable)} group(s) with n >= {MIN_GROUP_N}, needs 2"
                                  + (f"; {left_out}" if left_out else "")))
    others = [c for c in groups if c != reference]
    m = len(others)
    for other in others:
        pair = f"{reference} vs {other}"
        pair_n = {reference: ns.get(reference, 0), other: ns[other]}
        if reference not in usable or other not in usable:
            results.append(TestResult(measure, "t-test", pair, False, n=pair_n,
                                      note=f"skipped: n < {MIN_GROUP_N} in " + ", ".join(
                                          c for c in (reference, other) if c not in usable)))
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            from scipy import stats

            res = stats.ttest_ind(usable[reference], usable[other], equal_var=True)
        t, p = _finite(res.statistic), _finite(res.pvalue)
        df = len(usable[reference]) + len(usable[other]) - 2
        d, lo, hi = cohens_d(usable[reference], usable[other])
        results.append(TestResult(measure, "t-test", pair, True, t, str(df), p,
                                  None if p is None else min(1.0, p * m), pair_n,
                                  f"Bonferroni x{m}" + ("" if t is not None else "; t not finite (no variance)"),
                                  direction=f"t > 0: {reference} mean > {other} mean", effect="cohen_d",
                                  effect_size=d, ci95_low=lo, ci95_high=hi))
    return results
