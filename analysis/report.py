"""The HTML report of an analysis: one self-contained file (figures embedded, and linked next to it)."""

from __future__ import annotations

import base64
import html
from collections import Counter
from pathlib import Path

from analysis.statistics import MIN_GROUP_N
from server.summary import write_atomic

CSS = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}table{border-collapse:collapse;margin:.5em 0 1.5em}
td,th{border:1px solid #bbb;padding:3px 8px;font-size:13px;text-align:left}th{background:#eee}.sim{background:#fff3cd;
border:1px solid #e0c060;padding:.8em;margin:1em 0}.skip{color:#888}img{max-width:100%}code{background:#f4f4f4}"""


def _e(x) -> str:
    return html.escape("" if x is None else str(x))


def _f(x, digits: int = 3) -> str:
    if x is None:
        return "&ndash;"
    if isinstance(x, float):
        return f"{x:.{digits}f}" if abs(x) >= 10 ** -digits or x == 0 else f"{x:.2e}"
    return _e(x)


def _table(headers: list[str], rows: list[list[str]]) -> str:
    head = "".join(f"<th>{_e(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _p(p) -> str:
    if p is None:
        return "&ndash;"
    return "&lt; .001" if p < 0.001 else f"{p:.3f}"


def _tests_table(tests) -> str:
    rows = []
    for t in tests:
        cls = "" if t.ran else ' class="skip"'
        n = ", ".join(f"{c} {k}" for c, k in t.n.items())
        stat = ("F" if t.test == "anova" else "t") + f" = {_f(t.statistic)}" if t.statistic is not None else "&ndash;"
        rows.append([f"<span{cls}>{_e(t.test)}</span>", _e(t.comparison), "ran" if t.ran else "skipped", stat, _e(t.df),
                     _p(t.p), _p(t.p_corrected) if t.test == "t-test" else "", _e(t.stars), _e(n), _e(t.note)])
    return _table(["test", "comparison", "status", "statistic", "df", "p", "p (Bonferroni)", "marker", "n", "note"], rows)


def _measure_section(result, measure: str, title: str, labels) -> str:
    """One measure's heading, its per-condition table and its tests."""
    return "\n".join([f"<h3>{_e(title)}</h3>",
                      _groups_table([g for g in result.groups if g.measure == measure], labels),
                      _tests_table(result.tests_of(measure))])


def _groups_table(groups, labels) -> str:
    return _table(["condition", "n", "mean", "SD", "median"],
                  [[_e(labels.get(g.condition, g.condition)), _e(g.n), _f(g.mean), _f(g.sd), _f(g.median)] for g in groups])


def _img(out: Path, name: str, alt: str) -> str:
    path = out / name
    if not path.is_file():
        return ""
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<p><img alt="{_e(alt)}" src="data:image/png;base64,{data}"><br><a href="{_e(name)}">{_e(name)}</a></p>'


def _pilot_section(pilot: dict) -> str:
    parts = ['<div class="sim"><b>Simulated data.</b> This session was produced by <code>sdc pilot</code>: simulated '
             "participants on the simulated rig. Every difference below follows from the simulation's assumptions, "
             "listed here; none of it is a finding about people.</div>"]
    for key, title in (("participant_model", "Motor model"), ("learning_model", "Learning model"),
                       ("response_model", "Questionnaire response model")):
        model = pilot.get(key)
        if model:
            parts.append(f"<h3>{_e(title)}</h3><pre>{_e(model.get('assumptions', ''))}</pre>")
            params = model.get("parameters")
            if params:
                parts.append(_table(["parameter", "value"], [[_e(k), _e(v)] for k, v in params.items()]))
    settings = pilot.get("settings")
    if settings:
        parts.append("<h3>Pilot settings</h3>" + _table(["setting", "value"], [[_e(k), _e(v)] for k, v in settings.items()]))
    return "\n".join(parts)


def write_report(result, path: Path) -> Path:
    """Write ``result`` (an :class:`analysis.analyze.AnalysisResult`) as HTML to ``path``."""
    data = result.data
    study = data.study
    out = path.parent
    labels = {name: c.title for name, c in study.conditions.items()}
    per_condition = Counter(p.condition for p in data.participants)
    withdrawn = Counter(p.condition for p in data.participants if p.status == "withdrawn")
    with_q = Counter(data.condition_of(pid) for pid in data.questionnaires)
    states = Counter(r["state"] for r in data.trials if r["kind"] == "trial")
    early = [r for r in data.trials if r["kind"] == "trial" and r["state"] == "completed" and not r["finished"]
             and r["proficiency"] == "segments"]
    h = [f"<!doctype html><html><head><meta charset='utf-8'><title>Study analysis: {_e(data.directory.name)}</title>"
         f"<style>{CSS}</style></head><body>",
         f"<h1>Study analysis: {_e(data.directory.name)}</h1>",
         f"<p>Session <code>{_e(data.directory)}</code>; study <b>{_e(study.name)}</b> (version {_e(study.version)}), "
         f"session seed {_e(data.session_seed)}. Reference condition: <b>{_e(result.reference)}</b>.</p>"]
    if data.pilot:
        h.append(_pilot_section(data.pilot))
    h.append("<h2>Participants</h2>")
    h.append(_table(["condition", "registered", "withdrawn", "questionnaire"],
                    [[_e(labels.get(c, c)), _e(per_condition.get(c, 0)), _e(withdrawn.get(c, 0)), _e(with_q.get(c, 0))]
                     for c in data.conditions]))
    h.append("<p>Trial attempts by state: " + _e(", ".join(f"{k} {v}" for k, v in sorted(states.items())) or "none") + ".</p>")
    h.append("<h2>Measures</h2><p>Per trial (section 5.4, DESIGN decision 8), t<sub>max</sub> the trial's time limit: "
             "p = ((t<sub>max</sub> &minus; t) / t<sub>max</sub>) &middot; (s / s<sub>max</sub>) for toy-on-peg and pouring, "
             "p = ((t<sub>max</sub> &minus; t) / t<sub>max</sub>) &middot; ((e<sub>max</sub> &minus; e) / e<sub>max</sub>) "
             f"for stirring (e clipped to e<sub>max</sub> = {_e(study.measures.e_max)}). t is the completion time; "
             "an unfinished trial (timed out, or an edge-hit task stopped before its laps were done) has t = t<sub>max</sub>. "
             f"p_before is trial 1, p_after trial {_e(study.trials_per_task)} (both direct control); "
             "L = (1 + p_after) / (1 + p_before). Aborted, e-stopped or interrupted attempts do not count: the last "
             "completed or timed-out attempt of a slot does; a slot without one is missing.</p>")
    if early:
        h.append(f"<p>{len(early)} segment-task trial(s) were stopped by the experimenter before every segment was done: "
                 "they count at their stop time with the segments completed (server/summary.py's reading of "
                 "decision 8, where only a timed-out trial is 'unfinished').</p>")
    h.append(f"<p>Tests (DESIGN decision 9): one-way ANOVA per measure over the conditions (scipy.stats.f_oneway); "
             f"{_e(result.reference)} against each other condition by Student's t-test (scipy.stats.ttest_ind, "
             "equal variances), p multiplied by the number of planned comparisons (Bonferroni) and capped at 1. "
             f"Groups with n &lt; {MIN_GROUP_N} are left out of the tests of that measure. "
             "Markers: &dagger; p &lt; .10, * p &lt; .05, ** p &lt; .01 (corrected).</p>")
    h.append("<h2>Objective: learning per task</h2>")
    h.append(_img(out, "objective.png", "Tukey boxplots of L per task"))
    for task in data.tasks:
        h.append(_measure_section(result, f"L {task}", study.tasks[task].title, labels))
    h.append("<h2>Subjective: questionnaire scales</h2>")
    if study.questionnaire is not None:
        inverted = [f"q{i + 1}" for i, it in enumerate(study.questionnaire.items) if it.inverted]
        h.append(f"<p>Scale score: mean of the scale's answered items; inverted item(s) {_e(', '.join(inverted) or 'none')} "
                 f"reversed as {study.questionnaire.points + 1} &minus; x. A skipped item is left out of the score "
                 "(not imputed); Cronbach's alpha uses complete cases only.</p>")
        h.append(_table(["scale", "items", "complete cases", "Cronbach's alpha", "note"],
                        [[_e(r.scale), _e(r.items), _e(r.complete_cases), _f(r.alpha), _e(r.note)] for r in result.reliability]))
        h.append(_img(out, "subjective.png", "Tukey boxplots of the questionnaire scales"))
        for scale in result.scales:
            h.append(_measure_section(result, f"scale {scale}", scale.replace("_", " "), labels))
    h.append("<h2>Missing data and how it was handled</h2>")
    if result.missing:
        h.append(_table(["measure", "participant", "what was missing", "handling"],
                        [[_e(m.measure), _e(m.participant), _e(m.reason), _e(m.handling)] for m in result.missing]))
    else:
        h.append("<p>Nothing was missing.</p>")
    h.append("<h2>Files</h2><ul>" + "".join(f'<li><a href="{_e(f.name)}">{_e(f.name)}</a></li>' for f in result.files
                                             if f.parent == out) + "</ul>")
    h.append("</body></html>")
    write_atomic(path, "\n".join(h))
    return path
