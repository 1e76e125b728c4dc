"""Monotonicity and the schedule, checked from first principles."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from fleet_instances import random_instance

from core.fleet import Candidate, check_schedule, solve_fleet, sortie_plan

RTOL = 3e-9


@pytest.mark.parametrize("seed", range(30))
def test_more_budget_or_more_candidates_never_slower(seed):
    rng = np.random.default_rng(5000 + seed)
    cands, bins, budget, tc = random_instance(rng, int(rng.integers(3, 12)), int(rng.integers(1, 5)))
    base = solve_fleet(cands, bins, budget, tc).mission_time_s
    for factor in (1.1, 1.5, 2.5):
        more = solve_fleet(cands, bins, budget * factor, tc).mission_time_s
        assert more <= base * (1 + RTOL)
    extra_rng = np.random.default_rng(9000 + seed)
    extra, _, _, _ = random_instance(extra_rng, 3, len(bins))
    # re-rate the extras onto this instance's bins and give them fresh ids
    his = [b.hi_m for b in bins]
    added = list(cands)
    for k, c in enumerate(extra):
        added.append(dataclasses.replace(c, id=f"extra{k}", depth_m=float(extra_rng.choice(his))))
        t_new = solve_fleet(added, bins, budget, tc).mission_time_s
        assert t_new <= base * (1 + RTOL)
        base = t_new


def _check_independently(sol, cands, bins, tc):
    """Every bin covered, vehicles only where rated, areas within eq. (21), times ≤ T*."""
    by_id = {c.id: c for c in cands}
    t_star = sol.mission_time_s
    covered = np.zeros(len(bins))
    per_design: dict[str, int] = {}
    for v in sol.schedule:
        c = by_id[v.design_id]
        per_design[v.design_id] = per_design.get(v.design_id, 0) + 1
        area = np.array(v.area_by_bin_m2)
        for k, b in enumerate(bins):
            if area[k] > 0:
                assert c.depth_m + 1e-6 >= b.hi_m, (v, b)
        covered += area
        assert area.sum() <= sortie_plan(t_star, c.survey_rate_m2s, c.t_survey_s, c.t_transit_s, tc).area_m2 \
            * (1 + 1e-9) + 1e-6
        assert v.working_time_s <= t_star * (1 + 1e-9)
        n = v.sorties
        if area.sum() > 0:
            # the sorties hold the area and the time covers transits, charges and surveying
            assert n * c.survey_rate_m2s * c.t_survey_s >= area.sum() * (1 - 1e-12)
            assert v.working_time_s >= (n * c.t_transit_s + (n - 1) * tc + area.sum() / c.survey_rate_m2s) \
                * (1 - 1e-12)
    need = np.array([b.area_m2 for b in bins])
    assert np.all(covered >= need * (1 - 1e-9) - 1e-3), (covered, need)
    assert per_design == sol.counts
    assert sum(by_id[i].mass_kg * k for i, k in sol.counts.items()) <= sol.mass_budget_kg * (1 + 1e-12)


@pytest.mark.parametrize("seed", range(60))
def test_schedule_is_valid(seed):
    rng = np.random.default_rng(7000 + seed)
    cands, bins, budget, tc = random_instance(rng, int(rng.integers(3, 15)), int(rng.integers(1, 6)))
    sol = solve_fleet(cands, bins, budget, tc)
    _check_independently(sol, cands, bins, tc)
    info = {c.id: (c.depth_m, c.survey_rate_m2s, c.t_survey_s, c.t_transit_s) for c in cands}
    assert check_schedule(list(sol.schedule), info, bins, tc, sol.mission_time_s) == []
    # the fleet's busiest vehicle works until T* (else T* would not be minimal)
    assert max(v.working_time_s for v in sol.schedule) == pytest.approx(sol.mission_time_s, rel=1e-9)


def test_check_schedule_catches_broken_schedules():
    rng = np.random.default_rng(3)
    cands, bins, budget, tc = random_instance(rng, 6, 3)
    sol = solve_fleet(cands, bins, budget, tc)
    info = {c.id: (c.depth_m, c.survey_rate_m2s, c.t_survey_s, c.t_transit_s) for c in cands}
    sched = list(sol.schedule)
    short = sched[1:]  # drop a vehicle: some bin is no longer covered
    assert any("covered" in p for p in check_schedule(short, info, bins, tc, sol.mission_time_s))
    late = check_schedule(sched, info, bins, tc, sol.mission_time_s * 0.9)
    assert any("T*" in p for p in late)
    shallow = {k: (1.0, *v[1:]) for k, v in info.items()}  # nobody is rated for any bin
    assert any("rated" in p for p in check_schedule(sched, shallow, bins, tc, sol.mission_time_s))


def test_deep_vehicles_cover_deep_bins_first():
    """Two bins; only the deep type can reach the deep bin; the shallow type is cheap."""
    from core.mission.spec import DepthBin

    day = 86400.0
    bins = [DepthBin(0, 500, 1e9), DepthBin(500, 1000, 1e9)]
    deep = Candidate("deep", 500, 1000, 200, 2 * day, day)
    shallow = Candidate("shallow", 100, 500, 200, 2 * day, day)
    sol = solve_fleet([shallow, deep], bins, 1500, day)
    assert sol.counts.get("deep", 0) >= 1
    for e in sol.fleet:
        if e.design_id == "shallow":
            assert e.area_by_bin_m2[1] == 0
    deep_area = sum(e.area_by_bin_m2[1] for e in sol.fleet)
    assert deep_area == pytest.approx(1e9, rel=1e-9)
