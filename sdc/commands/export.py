"""``sdc export``: one zip of a session directory (database copy, MCAP trial logs, CSV summaries)."""

from __future__ import annotations

import argparse


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "export",
        help="zip a session directory (database, trial logs, summaries)",
        description="Example: sdc export data/pilot-1 --to pilot-1.zip",
    )
    parser.add_argument("session_dir", metavar="SESSION_DIR", help="the session directory (holds session.sqlite3)")
    parser.add_argument("--to", required=True, metavar="FILE.zip", help="the zip to write (its directory must exist)")
    parser.add_argument("--force", action="store_true", help="overwrite FILE.zip if it exists")
    parser.set_defaults(func=_run)
    return parser


def _run(args) -> int:
    from server import export_session

    result = export_session(args.session_dir, args.to, force=args.force)
    n_logs = sum(1 for m in result.members if m.endswith(".mcap"))
    print(f"wrote {result.path}: the database, {n_logs} trial log(s), {len(result.members) - 1 - n_logs} summary file(s)")
    for skipped in result.skipped:
        print(f"  skipped {skipped}")
    return 0
