"""The Table I mission with the hand-made 24-design library (examples/)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fleet_instances import assert_feasible

from core.fleet import load_library, solve_fleet, sortie_plan
from core.fleet.homogeneous import best_homogeneous, format_table_ii, homogeneous_table
from core.mission import load_mission

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def setup():
    mission = load_mission(ROOT / "examples/paper_mission.yaml")
    library = load_library(ROOT / "examples/library_example.json")
    return mission, library


def homogeneous_time(c, n, total, tc):
    """Least T with n·a(T) ≥ total, by bisection on the paper's form of eq. (21)."""
    lo, hi = 0.0, 1.0
    while n * sortie_plan(hi, c.survey_rate_m2s, c.t_survey_s, c.t_transit_s, tc).area_m2 < total:
        hi *= 2
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if n * sortie_plan(mid, c.survey_rate_m2s, c.t_survey_s, c.t_transit_s, tc).area_m2 >= total:
            hi = mid
        else:
            lo = mid
    return hi


def test_library_matches_the_mission_grid(setup):
    mission, library = setup
    assert len(library) == 24
    grid = {(m, d) for m, d in mission.library_grid()}
    for c in library:
        limit = min(m for m, d in grid if d == c.depth_m and m >= c.mass_kg)
        assert (limit, c.depth_m) in grid and c.mass_kg <= limit


def test_heterogeneous_fleet_beats_every_homogeneous_fleet(setup):
    mission, library = setup
    bins, budget, tc = mission.depth_bins(), mission.fleet_mass_kg, mission.charge_time_s
    sol = solve_fleet(library, bins, budget, tc)
    assert_feasible(library, sol.counts, bins, budget, tc, sol.mission_time_s)
    assert len(sol.fleet) >= 2  # the point of the paper: more than one design
    total = sum(b.area_m2 for b in bins)
    best_single = np.inf
    for c in library:
        if c.depth_m < bins[-1].hi_m:
            continue
        for n in range(1, int(budget // c.mass_kg) + 1):
            best_single = min(best_single, homogeneous_time(c, n, total, tc))
    assert sol.mission_time_s < best_single * (1 - 1e-6)
    # best_homogeneous finds that same best single-design fleet
    assert best_homogeneous(library, bins, budget, tc)[0].mission_time_s == pytest.approx(best_single, rel=1e-9)


def test_table_ii_rows_from_supplied_designs(setup):
    """Designs for budget/N at full depth: here the library's full-depth design that fits."""
    mission, library = setup
    bins, budget, tc = mission.depth_bins(), mission.fleet_mass_kg, mission.charge_time_s
    full = sorted((c for c in library if c.depth_m >= mission.full_depth_m), key=lambda c: -c.mass_kg)
    designs = {}
    for n, per_vehicle, _ in mission.homogeneous_grid():
        designs[n] = next((c for c in full if c.mass_kg <= per_vehicle), None)
    rows = homogeneous_table(designs, bins, budget, tc)
    total = sum(b.area_m2 for b in bins)
    assert [r.n for r in rows] == list(mission.homogeneous_counts)
    for r in rows:
        c = designs[r.n]
        if c is None:
            assert r.mission_time_s is None
            continue
        assert r.mission_time_s == pytest.approx(homogeneous_time(c, r.n, total, tc), rel=1e-9)
        assert r.mass_per_vehicle_kg == pytest.approx(budget / r.n)
    text = format_table_ii(rows)
    lines = text.splitlines()
    assert lines[1].split() == ["Number", "of", "vehicles", "Mass", "per", "vehicle", "(kg)", "Mission", "time",
                                "(days)"]
    by_n = {int(line.split()[0]): line.split() for line in lines[2:]}
    assert by_n[3][1] == "1333" and by_n[14][1] == "285" and by_n[1][1] == "4000"
    r1 = next(r for r in rows if r.n == 1)
    assert by_n[1][2] == f"{r1.mission_time_days:.1f}"


def test_finer_bathymetry_bins(setup):
    """A histogram demand (more area shallow) needs no more time than the uniform slope
    when the deep share shrinks, and the solution stays feasible."""
    mission, library = setup
    from core.mission import mission_from_dict

    data = mission.model_dump()
    data["depth_bins"] = [{"lo_m": 200, "hi_m": 400, "area_km2": 1600}, {"lo_m": 400, "hi_m": 600, "area_km2": 1200},
                          {"lo_m": 600, "hi_m": 800, "area_km2": 800}, {"lo_m": 800, "hi_m": 1000, "area_km2": 400}]
    skewed = mission_from_dict(data)
    a = solve_fleet(library, mission.depth_bins(), mission.fleet_mass_kg, mission.charge_time_s)
    b = solve_fleet(library, skewed.depth_bins(), skewed.fleet_mass_kg, skewed.charge_time_s)
    assert_feasible(library, b.counts, skewed.depth_bins(), skewed.fleet_mass_kg, skewed.charge_time_s,
                    b.mission_time_s)
    assert b.mission_time_s <= a.mission_time_s * (1 + 1e-9)
