"""The paper mission's wall time, split by stage: `auvfleet run` (embedded Ray on every CPU, a
fresh SQLite file, no report) timed from outside, then read back from its database.

    .venv/bin/python benchmarks/bench_mission.py [examples/paper_mission.yaml] [--topologies N]

Prints, against a fixed single-core Python workload timed in the same run (benchmarks/_workload.py):
  command:  the whole `auvfleet run` (imports, Ray start, the mission, shutdown);
  mission:  started → finished (the figure the README quotes);
  stages:   from the mission's event log: the search (start → the first refine row starts),
            the refine stage (→ the fleet stage), the fleet (→ the end);
  work:     per stage, the topologies evaluated and the CPU seconds inside them (the rows'
            wall_s summed: on 2 workers, about twice the stage's wall time when both are busy).
"""
from __future__ import annotations

import argparse
import os
import sqlite3
import subprocess
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path

import yaml
from _workload import workload_s

ROOT = Path(__file__).resolve().parents[1]


def _t(text: str | None) -> datetime | None:
    return None if text is None else datetime.fromisoformat(text)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mission", nargs="?", default=str(ROOT / "examples" / "paper_mission.yaml"))
    ap.add_argument("--topologies", type=int, default=None, help="override search.topologies")
    args = ap.parse_args()
    mission = yaml.safe_load(Path(args.mission).read_text())
    if args.topologies is not None:
        mission["search"] = {**mission.get("search", {}), "topologies": args.topologies}
    w0 = workload_s()
    with tempfile.TemporaryDirectory() as tmp:
        spec, db = Path(tmp, "mission.yaml"), Path(tmp, "bench.db")
        spec.write_text(yaml.safe_dump(mission))
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "services.cli.main", "run", str(spec), "--db", str(db), "--no-report",
                        "--json"], check=True, cwd=tmp, stdout=subprocess.DEVNULL,
                       env={**os.environ, "PYTHONPATH": str(ROOT)})
        command = time.perf_counter() - t
        con = sqlite3.connect(db)
        started, finished = map(_t, con.execute("SELECT started_at, finished_at FROM missions").fetchone())
        events = [(_t(a), s, m) for a, s, m in con.execute("SELECT at, stage, message FROM mission_events ORDER BY id")]
        work = {s: (n, w or 0.0) for s, n, w in con.execute(
            "SELECT d.stage, COUNT(e.id), SUM(e.wall_s) FROM topology_evaluations e JOIN designs d "
            "ON e.design_id = d.id GROUP BY d.stage")}
        fleet_days = con.execute("SELECT mission_time_days FROM fleets").fetchone()[0]
    w1 = workload_s()
    w = (w0 + w1) / 2

    def first(stage: str) -> datetime | None:
        return next((a for a, s, _ in events if s == stage), None)

    marks = [("search", started), ("refine", first("refine")), ("fleet", first("fleet")), ("end", finished)]
    present = [(n, a) for n, a in marks if a is not None]
    mission_s = (finished - started).total_seconds()
    print(f"workload {w:.3f} s (before {w0:.3f}, after {w1:.3f})")
    print(f"command {command:.1f} s = {command / w:.0f} workloads; mission {mission_s:.1f} s = {mission_s / w:.0f} "
          f"workloads; fleet {fleet_days:.4f} d")
    for (name, a), (_, b) in zip(present, present[1:]):
        s = (b - a).total_seconds()
        n, cpu = work.get(name, (0, 0.0))
        extra = f", {n} topologies, {cpu:.1f} CPU s inside them" if n else ""
        print(f"  {name:<7} {s:7.1f} s ({100 * s / mission_s:4.1f} %{extra})")


if __name__ == "__main__":
    main()
