"""`auvfleet run MISSION.yaml`: the whole pipeline in this process (no HTTP server).

Same database, controller and Ray tasks as the service. An unfinished mission with
the same spec in the database is resumed rather than started again; stored designs
are reused either way (the design cache).

A mission that ends without a fleet exits 5 with its reason; a database that cannot be written
(read-only, full disk) ends the run with one line and exit status 1 after a few failed steps;
every transaction is atomic, so the database stays consistent and a later run resumes the mission.
"""
from __future__ import annotations

import json
import math
import sys
import time

PROGRESS_EVERY_S = 0.5  # how often `run` re-reads its progress report (a query over every row)


def register(subparsers) -> None:
    p = subparsers.add_parser("run", help="run a mission end to end in-process and print the fleet")
    p.add_argument("mission", help="mission YAML or JSON file")
    p.add_argument("--db", default=None, metavar="PATH", help="SQLite file (default ./auvfleet.db)")
    p.add_argument("--ray-address", default=None, metavar="ADDR", help="join this Ray cluster")
    p.add_argument("--json", action="store_true", help="print the fleet as JSON")
    p.add_argument("--report", default=None, metavar="DIR",
                   help="where to write the HTML report (default ./runs/mission-ID)")
    p.add_argument("--no-report", action="store_true", help="do not write a report")
    p.set_defaults(func=run)


def run(args) -> int:
    from services.controller import DATABASE_DOWN, short_reason
    from services.errors import StorageError

    try:
        return _run(args)
    except StorageError:
        raise
    except DATABASE_DOWN as exc:
        raise StorageError(f"the database cannot be written: {short_reason(exc)}") from None


def _run(args) -> int:
    from dataclasses import replace

    from core.mission.spec import load_mission
    from core.report.build import write_report
    from services.api.schemas import FleetOut
    from services.controller import Controller
    from services.db import repository as repo
    from services.db.engine import open_database
    from services.db.migrate import upgrade
    from services.ray_runtime import shutdown_ray
    from services.report_data import collect_run
    from services.settings import Settings

    from ._client import design_names, fleet_text, show_progress
    from .progress import ProgressDisplay

    mission = load_mission(args.mission)
    overrides = {k: v for k, v in {"db_path": args.db, "ray_address": args.ray_address}.items() if v}
    settings = Settings(**overrides)
    db = open_database(settings.database_url, settings.db_busy_timeout_ms)
    upgrade(db)
    controller = Controller(db, settings)
    started = time.perf_counter()
    controller.start(background=False)
    unfinished = controller.unfinished_mission(mission)
    mission_id = unfinished if unfinished is not None else controller.submit(mission)[0]
    print(f"mission {mission_id} ({'resumed' if unfinished else 'new'}), database {settings.database_url}",
          file=sys.stderr)
    display = ProgressDisplay()

    shown_at = [-math.inf]

    def show(force: bool = False) -> None:  # at most every PROGRESS_EVERY_S: a report reads every row
        if not force and time.monotonic() - shown_at[0] < PROGRESS_EVERY_S:
            return
        shown_at[0] = time.monotonic()
        with db.read_session() as s:
            show_progress(display, repo.mission_detail(s, repo.get_mission(s, mission_id), controller.parallelism))

    parallelism = controller.parallelism
    try:
        state = controller.run_until_done(mission_id, on_progress=show)
        show(force=True)
    finally:
        display.close()
        controller.stop()
        shutdown_ray(settings)
    wall = time.perf_counter() - started
    with db.read_session() as s:
        m = repo.get_mission(s, mission_id)
        reason = m.reason
        fleet = FleetOut.model_validate(m.fleet).model_dump(mode="json") if m.fleet is not None else None
        names = design_names(repo.mission_designs(s, m)[0])
        run_data = collect_run(s, mission_id) if fleet is not None and not args.no_report else None
    db.dispose()
    report_path = None
    if run_data is not None:
        run_data = replace(run_data, wall_s=wall, extras={**run_data.extras, "cores": parallelism})
        report_path = write_report(run_data, args.report or f"runs/mission-{mission_id}")
    if fleet is None:
        from services.errors import MissionFailedError

        raise MissionFailedError(f"mission {mission_id} {state}: {reason}")
    if args.json:
        print(json.dumps({"mission_id": mission_id, "wall_s": wall, **fleet}, indent=2))
    else:
        print(fleet_text(fleet, names))
        if reason:
            print(f"\nnote: {reason}")
        print(f"\nmission {mission_id} {state} in {wall:.0f} s wall time")
    if report_path is not None:
        print(f"report: {report_path}", file=sys.stderr)
    return 0
