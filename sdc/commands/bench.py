"""``sdc bench``: speed and memory targets, measured (never asserted in timed tests)."""

from __future__ import annotations

import argparse
import importlib
import json
import pkgutil

import sdc.bench


def _sections() -> list:
    modules = []
    for info in sorted(pkgutil.iter_modules(sdc.bench.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"sdc.bench.{info.name}")
        if hasattr(module, "KEY") and hasattr(module, "run"):
            modules.append(module)
    return modules


def register(subparsers) -> argparse.ArgumentParser:
    sections = _sections()
    parser = subparsers.add_parser(
        "bench",
        help="measure solver, IK and pipeline speed",
        description="Example: sdc bench --json --only sdc\n\nSections: " + ", ".join(m.KEY for m in sections),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object, one key per section")
    parser.add_argument("--only", action="append", metavar="KEY", help="run only these sections (repeatable)")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run, not a measurement)")
    parser.set_defaults(func=_run)
    return parser


def _run(args) -> int:
    sections = _sections()
    known = [m.KEY for m in sections]
    for key in args.only or []:
        if key not in known:
            raise ValueError(f"unknown bench section {key!r}; known: {', '.join(known)}")
    report = {}
    for module in sections:
        if args.only and module.KEY not in args.only:
            continue
        result = module.run(quick=args.quick)
        report[module.KEY] = result
        if not args.json:
            print(f"== {module.KEY}")
            print(module.describe(result))
    if args.json:
        print(json.dumps(report))
    return 0
