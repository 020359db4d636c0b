"""``sdc analyze``: the study analysis of section 5.4 over a session directory (report, tables, figures)."""

from __future__ import annotations

import argparse


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "analyze",
        help="learning measures, questionnaire scales, ANOVA / t-tests and Figure 5 boxplots of a session",
        description=(
            "Example: sdc analyze data/pilot-1 --out data/pilot-1/analysis\n\n"
            "Reads the session database (read-only; the session may stay open in the console) and writes\n"
            "report.html, CSV tables (learning, questionnaire_scores, reliability, groups, tests, missing)\n"
            "and PNG boxplots (objective.png, subjective.png). Progress goes to stderr."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("session", metavar="SESSION_DIR", help="a session directory (holds session.sqlite3)")
    parser.add_argument("--out", metavar="DIR", help="output folder (default SESSION_DIR/analysis)")
    parser.add_argument("--reference", default="sdc", help="the condition compared with every other one (default sdc)")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures (tables and report only)")
    parser.set_defaults(func=_run)
    return parser


def _run(args) -> int:
    from analysis import analyze

    result = analyze(args.session, args.out, reference=args.reference, figures=not args.no_figures)
    ran = sum(t.ran for t in result.tests)
    print(f"{result.out / 'report.html'}: {len(result.data.participants)} participant(s), {ran} test(s) ran, "
          f"{len(result.tests) - ran} skipped, {len(result.missing)} note(s) on missing data and skipped tests")
    return 0
