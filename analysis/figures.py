"""Tukey boxplots like the paper's Figure 5 (matplotlib, Agg backend: no display needed).

One panel per measure (a task's L, or a questionnaire scale), one box per condition (whiskers at
1.5 IQR) and every value drawn once as a jittered dot; an outlier (beyond the whiskers) is that same
dot drawn as a hollow ring instead of a second mark. A bracket from the reference condition
to each other condition whose corrected t-test p is below .10, marked ``†`` (p < .10), ``*`` (p < .05)
or ``**`` (p < .01).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from analysis.statistics import TestResult
from server.atomic_file import atomic_file

WHISKERS = 1.5
"""Tukey's whiskers: 1.5 x the interquartile range."""


def outliers(values: np.ndarray) -> np.ndarray:
    """Which values lie beyond Tukey's whiskers (1.5 IQR past the quartiles, matplotlib's quartiles)."""
    if len(values) == 0:
        return np.zeros(0, dtype=bool)
    q1, q3 = np.percentile(values, [25, 75])
    iqr = q3 - q1
    return (values < q1 - WHISKERS * iqr) | (values > q3 + WHISKERS * iqr)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def boxplot_figure(panels: list[tuple[str, dict[str, list[float]], list[TestResult]]], *, ylabel: str,
                   labels: dict[str, str] | None = None, reference: str = "sdc", title: str = "", seed: int = 0):
    """A figure with one panel per ``(title, condition -> values, tests)``; returns the matplotlib Figure."""
    plt = _pyplot()
    labels = labels or {}
    n = max(len(panels), 1)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n + 0.6, 3.8), squeeze=False)
    rng = np.random.default_rng(seed)
    for ax, (name, groups, tests) in zip(axes[0], panels):
        conditions = list(groups)
        data = [np.asarray(groups[c], dtype=float) for c in conditions]
        positions = np.arange(1, len(conditions) + 1)
        drawn = [d if len(d) else np.array([np.nan]) for d in data]
        ax.boxplot(drawn, positions=positions, whis=WHISKERS, widths=0.55, showfliers=False,
                   medianprops={"color": "black"})
        for x, d in zip(positions, data):
            if len(d):
                out = outliers(d)
                xs = x + rng.uniform(-0.12, 0.12, len(d))
                ax.scatter(xs[~out], d[~out], s=9, alpha=0.6, color="tab:blue", zorder=3, gid="values")
                ax.scatter(xs[out], d[out], s=16, facecolors="none", edgecolors="tab:red", zorder=3, gid="outliers")
        ax.set_xticks(positions)
        ax.set_xticklabels([f"{labels.get(c, c)}\nn={len(d)}" for c, d in zip(conditions, data)], fontsize=7)
        ax.set_title(name, fontsize=9)
        finite = np.concatenate([d[np.isfinite(d)] for d in data if len(d)] or [np.array([0.0, 1.0])])
        lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        span = (hi - lo) or 1.0
        level = hi + 0.08 * span
        if reference in conditions:
            x_ref = positions[conditions.index(reference)]
            for t in tests:
                if t.test != "t-test" or not t.ran or not t.stars:
                    continue
                other = t.comparison.split(" vs ", 1)[1]
                if other not in conditions:
                    continue
                x_other = positions[conditions.index(other)]
                ax.plot([x_ref, x_ref, x_other, x_other], [level - 0.02 * span, level, level, level - 0.02 * span],
                        color="black", linewidth=0.8)
                ax.text((x_ref + x_other) / 2, level, t.stars, ha="center", va="bottom", fontsize=9)
                level += 0.1 * span
        ax.set_ylim(lo - 0.08 * span, level + 0.06 * span)
        ax.grid(axis="y", alpha=0.3)
    axes[0][0].set_ylabel(ylabel)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def save_png(fig, path: str | Path, dpi: int = 120) -> Path:
    """Write ``fig`` as PNG and close it."""
    plt = _pyplot()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path, "wb") as f:
        fig.savefig(f, dpi=dpi, format="png")
    plt.close(fig)
    return path
