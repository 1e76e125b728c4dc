"""The paper's qualitative findings, checked on the committed full run (docs/results/run.json).

The run is the README's main command on examples/paper_mission.yaml at the default budget;
`docs/results.md` says how to regenerate it.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from core.report.data import RunData

RESULTS = Path(__file__).resolve().parents[2] / "docs" / "results" / "run.json"
# The one cell allowed to break monotonicity in mass; None: no exception allowed.
ALLOWED_EXCEPTION: tuple[float, float] | None = None


@pytest.fixture(scope="module")
def run() -> RunData:
    return RunData.load(RESULTS)


def test_the_committed_run_is_the_paper_mission_at_the_default_budget(run):
    from core.mission.spec import load_mission, mission_from_dict

    assert mission_from_dict(run.mission) == load_mission(RESULTS.parents[2] / "examples" / "paper_mission.yaml")
    assert len(run.library) == 24 and all(d.candidate for d in run.library)


def test_heterogeneous_fleet_beats_the_best_homogeneous_fleet(run):
    times = [r["mission_time_days"] for r in run.homogeneous if r.get("mission_time_days") is not None]
    assert times, "no feasible homogeneous fleet"
    assert run.fleet["mission_time_days"] < min(times)


def _rate(d) -> float:  # noqa: ANN001
    return d.candidate["sortie_rate_m2s"]


def test_survey_rate_is_non_decreasing_in_mass_at_fixed_depth(run):
    exceptions = []
    for depth in sorted({d.depth_m for d in run.library}):
        row = sorted((d for d in run.library if d.depth_m == depth), key=lambda d: d.mass_limit_kg)
        for a, b in zip(row, row[1:]):
            if _rate(b) < _rate(a) * (1 - 1e-3):
                exceptions.append((b.mass_limit_kg, depth))
    assert len(exceptions) <= 1, f"more than one exception: {exceptions}"
    assert exceptions == ([] if ALLOWED_EXCEPTION is None else [ALLOWED_EXCEPTION]), (
        f"exceptions {exceptions}, named exception {ALLOWED_EXCEPTION}")


def test_table_ii_minimum_is_interior(run):
    rows = sorted((r for r in run.homogeneous if r.get("mission_time_days") is not None), key=lambda r: r["n"])
    ns = [r["n"] for r in rows]
    best = min(rows, key=lambda r: r["mission_time_days"])["n"]
    assert ns[0] == 1 and ns[-1] == 24
    assert best not in (1, 24), f"Table II minimum at N = {best}"
