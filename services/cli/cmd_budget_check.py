"""`auvfleet budget-check MISSION_ID|RUN_DIR -o DIR`: is the default search budget enough?"""
from __future__ import annotations

import sys


def register(subparsers) -> None:  # noqa: ANN001
    p = subparsers.add_parser("budget-check",
                              help="re-search the fleet's designs with more topologies; re-write the report")
    p.add_argument("source", help="a mission id in the database, or a run directory holding run.json")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="report directory to (re)write")
    p.add_argument("--db", default=None, metavar="PATH", help="SQLite file (default ./auvfleet.db)")
    p.add_argument("--factor", type=float, default=2.0, help="topology budget multiplier (default 2)")
    p.add_argument("--workers", type=int, default=2, help="parallel searches (default 2)")
    p.set_defaults(func=run)


def run(args) -> int:  # noqa: ANN001
    from dataclasses import replace

    from core.errors import InputError
    from core.report.budget import budget_check
    from core.report.build import write_report
    from services.cli.cmd_report import load_run

    if not 1.0 < args.factor <= 10.0:
        raise InputError("--factor", f"must be in (1, 10], got {args.factor}")
    if not 1 <= args.workers <= 64:
        raise InputError("--workers", f"must be in [1, 64], got {args.workers}")
    data = load_run(args.source, args.db)
    check = budget_check(data, factor=args.factor, workers=args.workers)
    print(check.text())
    write_report(replace(data, extras={**data.extras, "budget_check": check.to_json()}), args.out)
    print(f"report written to {args.out}", file=sys.stderr)
    return 0
