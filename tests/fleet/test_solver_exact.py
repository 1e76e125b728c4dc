"""The solver's T* against brute force (small) and an independent MILP (medium)."""
from __future__ import annotations

import numpy as np
import pytest
from fleet_instances import assert_feasible, random_instance, tails_at
from scipy.optimize import Bounds, LinearConstraint, milp

from core.fleet import solve_fleet
from core.fleet.brute import brute_force

# Stated precision: the solver certifies a relative gap of 1e-9; both it and the
# brute force return the exact time of an actual fleet.
RTOL = 3e-9


@pytest.mark.parametrize("block", range(10))
def test_small_instances_match_brute_force(block):
    """10 blocks × 22 = 220 seeded instances: 3–8 types, 1–4 bins, varied budgets."""
    for seed in range(block * 22, block * 22 + 22):
        rng = np.random.default_rng(seed)
        cands, bins, budget, tc = random_instance(
            rng, int(rng.integers(3, 9)), int(rng.integers(1, 5)), integer_masses=seed % 3 == 0)
        sol = solve_fleet(cands, bins, budget, tc)
        ref = brute_force(cands, bins, budget, tc)
        assert sol.mission_time_s == pytest.approx(ref.time_s, rel=RTOL), seed
        assert sol.lower_bound_s <= ref.time_s * (1 + 1e-12), seed
        assert_feasible(cands, sol.counts, bins, budget, tc, sol.mission_time_s)
        # the brute-force fleet is feasible at its own time too (the oracle is sane)
        assert_feasible(cands, ref.counts, bins, budget, tc, ref.time_s)


def milp_feasible(cands, bins, budget, tc, t):
    """Is there an integer fleet meeting eq. (20) at time t? (HiGHS via scipy)"""
    demand, _ = tails_at(cands, {}, bins, tc, t)
    areas = np.array([tails_at(cands, {c.id: 1}, bins, tc, t)[1] for c in cands])  # [n, K]
    mass = np.array([c.mass_kg for c in cands])
    keep = demand > 0
    a_mat = areas[:, keep].T / demand[0]
    cons = [LinearConstraint(mass[None, :] / budget, -np.inf, 1.0),
            LinearConstraint(a_mat, demand[keep] / demand[0], np.inf)]
    res = milp(c=mass / budget, constraints=cons, integrality=np.ones(len(cands)),
               bounds=Bounds(0, np.floor(budget / mass)))
    if res.status != 0:
        return None
    x = np.round(res.x).astype(int)
    counts = {c.id: int(k) for c, k in zip(cands, x) if k > 0}
    # accept only what checks out exactly (HiGHS works to a tolerance)
    d, have = tails_at(cands, counts, bins, tc, t)
    if mass @ x > budget * (1 + 1e-12) or np.any(have < d * (1 - 1e-12)):
        return None
    return counts


def milp_min_time(cands, bins, budget, tc, hi, rtol=1e-8):
    lo = 0.0
    assert milp_feasible(cands, bins, budget, tc, hi) is not None
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if milp_feasible(cands, bins, budget, tc, mid) is not None:
            hi = mid
        else:
            lo = mid
    return lo, hi


@pytest.mark.parametrize("block", range(5))
def test_medium_instances_match_milp(block):
    """5 blocks × 11 = 55 instances with up to 30 types."""
    for seed in range(1000 + block * 11, 1000 + block * 11 + 11):
        rng = np.random.default_rng(seed)
        cands, bins, budget, tc = random_instance(
            rng, int(rng.integers(10, 31)), int(rng.integers(1, 7)), budget_scale=(2.0, 8.0))
        sol = solve_fleet(cands, bins, budget, tc)
        lo, hi = milp_min_time(cands, bins, budget, tc, hi=sol.mission_time_s * 1.5)
        # MILP bracket [lo, hi] holds its optimum; the solver's T* must lie in it (to 1e-8)
        assert lo * (1 - 1e-9) <= sol.mission_time_s <= hi * (1 + 1e-9), (seed, lo, sol.mission_time_s, hi)
        assert_feasible(cands, sol.counts, bins, budget, tc, sol.mission_time_s)
