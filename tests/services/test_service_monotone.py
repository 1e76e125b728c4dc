"""The monotone library end to end (`auvfleet run`: real Ray tasks, the real controller, a
SQLite file): the same small grid with and without the refine stage (`search.refine_top_k`)."""
from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys

import pytest
import yaml
from _service_missions import tiny_mission

from core.design.dominance import Cell, violations

pytestmark = pytest.mark.timeout(900)
CLI = [sys.executable, "-m", "services.cli.main"]


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("AUVFLEET_") and k != "RAY_ADDRESS"}
    return {**env, "AUVFLEET_RAY_NUM_CPUS": "2"}


def _mission(k: int) -> dict:
    # 3 masses × 2 depths and a tiny budget: seed 4 leaves 200 kg / 800 m below 200 kg / 1000 m
    return tiny_mission(f"monotone-k{k}", topologies=3, seed=4, slsqp_max_iter=300, homogeneous_counts=[10],
                        mass_limits_kg=[200, 250, 300], depth_cutoffs_m=[800, 1000], fleet_mass_kg=2000,
                        search={"topologies": 3, "seed": 4, "slsqp_max_iter": 300, "refine_top_k": k})


def _run(tmp_path, k: int) -> tuple[dict, str]:
    path = tmp_path / f"k{k}.yaml"
    path.write_text(yaml.safe_dump(_mission(k)))
    db, report = tmp_path / f"k{k}.db", tmp_path / f"report-k{k}"
    r = subprocess.run([*CLI, "run", str(path), "--db", str(db), "--report", str(report)], env=_env(),
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads((report / "run.json").read_text()), str(db)


def _rates(run: dict) -> dict[Cell, float | None]:
    return {Cell(d["mass_limit_kg"], d["depth_m"]): (d.get("candidate") or {}).get("sortie_rate_m2s")
            for d in run["designs"]}


def test_the_refine_stage_makes_the_library_monotone(tmp_path):
    without, _ = _run(tmp_path, 0)
    with_, db = _run(tmp_path, 3)
    before, after = violations(_rates(without)), violations(_rates(with_))
    assert before, "the baseline grid should show a dominance violation (else this test proves nothing)"
    assert after == [], after
    # never worse than the cell's own search, and the fleet can only gain
    for cell, rate in _rates(without).items():
        if rate is not None:
            assert _rates(with_)[cell] >= rate * (1 - 1e-9), cell
    assert with_["fleet"]["mission_time_days"] <= without["fleet"]["mission_time_days"] * (1 + 1e-9)
    with sqlite3.connect(db) as conn:
        stages = dict(conn.execute("SELECT stage, COUNT(*) FROM designs GROUP BY stage").fetchall())
        # one refine row per distinct cell, each task points at its refine row and its search
        assert stages["refine"] == stages["search"] == len(_rates(with_))
        bad = conn.execute(
            "SELECT COUNT(*) FROM design_tasks t JOIN designs d ON d.id = t.design_id "
            "JOIN designs s ON s.id = t.search_design_id WHERE d.stage != 'refine' OR s.stage != 'search' "
            "OR d.base_id != s.id").fetchone()[0]
        assert bad == 0
        # the refine stage's warm starts are streamed like the searches' topologies
        streamed = conn.execute("SELECT COUNT(*) FROM topology_evaluations e JOIN designs d ON d.id = e.design_id "
                                "WHERE d.stage = 'refine'").fetchone()[0]
        assert streamed > 0
        leaders = [json.loads(x) for (x,) in conn.execute("SELECT leaders FROM designs WHERE stage = 'search'")]
        assert all(isinstance(x, list) and len(x) <= 3 for x in leaders) and any(leaders)
