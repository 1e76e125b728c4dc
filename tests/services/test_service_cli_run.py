"""`auvfleet run`: the whole pipeline in-process (Ray tasks, the same DB and controller)."""
from __future__ import annotations

import os
import re
import sqlite3
import subprocess
import sys

import pytest
import yaml
from _service_missions import tiny_mission

pytestmark = pytest.mark.timeout(600)
CLI = [sys.executable, "-m", "services.cli.main"]


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("AUVFLEET_") and k != "RAY_ADDRESS"}
    return {**env, "AUVFLEET_RAY_NUM_CPUS": "2"}


def test_run_prints_fleet_time_and_table_ii_then_reuses_the_library(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(tiny_mission("cli-run", seed=2, homogeneous_counts=[4, 8])))
    db = tmp_path / "run.db"
    first = subprocess.run([*CLI, "run", str(path), "--db", str(db)], env=_env(),
                           capture_output=True, text=True, timeout=500)
    assert first.returncode == 0, first.stderr[-3000:]
    out = first.stdout
    assert "Fleet:" in out and "TABLE II" in out, out
    days = float(re.search(r"Mission time: ([\d.]+) days", out).group(1))
    assert days > 0
    table = out.split("TABLE II")[1].splitlines()[2:4]
    assert [int(line.split()[0]) for line in table] == [4, 8], out
    assert float(table[0].split()[1]) == pytest.approx(1000) and float(table[1].split()[1]) == pytest.approx(500)
    with sqlite3.connect(db) as conn:
        submissions = conn.execute("SELECT SUM(submissions) FROM designs").fetchone()[0]
        state = conn.execute("SELECT state FROM missions").fetchone()[0]
    assert state == "succeeded" and submissions >= 1

    again = subprocess.run([*CLI, "run", str(path), "--db", str(db)], env=_env(),
                           capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr[-3000:]
    # (The cache key holds a hash of the design code in core/: an edit to it between the runs recomputes.)
    assert float(re.search(r"Mission time: ([\d.]+) days", again.stdout).group(1)) == days, again.stdout
    with sqlite3.connect(db) as conn:
        assert conn.execute("SELECT SUM(submissions) FROM designs").fetchone()[0] == submissions, \
            conn.execute("SELECT id, cache_key, status, submissions FROM designs").fetchall()
        assert conn.execute("SELECT COUNT(*) FROM missions WHERE state = 'succeeded'").fetchone()[0] == 2


def test_run_bad_mission_exits_2_naming_the_field(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({**tiny_mission(), "fleet_mass_kg": -1}))
    r = subprocess.run([*CLI, "run", str(path), "--db", str(tmp_path / "x.db")], env=_env(),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "fleet_mass_kg" in r.stderr and r.stderr.count("\n") == 1
