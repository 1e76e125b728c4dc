"""Eq. (21): the closed form against a brute-force maximisation over N and T̃."""
from __future__ import annotations

import numpy as np
import pytest

from core.fleet.closed_form import breakpoints, max_area, sortie_plan, sorties_for_area, time_for_area

DAY = 86400.0


def grid_max(t_limit, r, ts, tt, tc, n_grid=400):
    """max over N = 0..60 and T̃ on a grid of [0, T] of eqs. (18)-(19), (21)."""
    best = 0.0
    t_tilde = np.linspace(0.0, t_limit, n_grid + 1)
    for n in range(1, 61):
        lo = n * tt + (n - 1) * tc
        hi = n * (tt + ts) + (n - 1) * tc
        ok = (t_tilde >= lo) & (t_tilde <= hi)
        # include the constraint corners exactly (the optimum sits on one)
        cand = np.concatenate([t_tilde[ok], [x for x in (lo, hi, t_limit) if lo <= x <= min(hi, t_limit)]])
        if len(cand):
            best = max(best, float(np.max(r * (cand - lo))))
    return best


@pytest.mark.parametrize("seed", range(40))
def test_closed_form_equals_grid_brute_force(seed):
    rng = np.random.default_rng(seed)
    r, ts, tt = rng.uniform(50, 500), rng.uniform(0.2, 3) * DAY, rng.uniform(0, 2) * DAY
    tc = rng.choice([0.0, rng.uniform(0, 2) * DAY])
    for t in rng.uniform(0, 20 * (tt + ts + tc), size=5):
        plan = sortie_plan(t, r, ts, tt, tc)
        ref = grid_max(t, r, ts, tt, tc)
        assert plan.area_m2 == pytest.approx(ref, rel=1e-12, abs=1e-6)
        # the plan itself satisfies (18)-(19) and T̃ ≤ T
        if plan.sorties:
            n = plan.sorties
            assert n * tt + (n - 1) * tc <= plan.working_time_s * (1 + 1e-12) + 1e-9
            assert plan.working_time_s <= min(t, n * (tt + ts) + (n - 1) * tc) * (1 + 1e-12) + 1e-9
            assert plan.area_m2 == pytest.approx(r * (plan.working_time_s - n * tt - (n - 1) * tc), rel=1e-12)
        # the vectorised per-cycle form agrees with the paper's floor/ceil form
        assert float(max_area(t, r, ts, tt, tc)) == pytest.approx(plan.area_m2, rel=1e-12, abs=1e-6)


def test_shorter_than_one_transit_gives_nothing():
    plan = sortie_plan(0.5 * DAY, 100.0, DAY, DAY, DAY)
    assert plan == type(plan)(0.0, 0, 0.0)
    assert float(max_area(0.5 * DAY, 100.0, DAY, DAY, DAY)) == 0.0


def test_known_values_by_hand():
    # tt = 1, ts = 2, tc = 1 (days), r = 1: one sortie gives 2 after 3 days; the
    # second starts surveying at day 5 and ends at day 7.
    r, ts, tt, tc = 1.0, 2.0, 1.0, 1.0
    expect = {0.5: 0, 1: 0, 2: 1, 3: 2, 4: 2, 5: 2, 6: 3, 7: 4, 8: 4, 9: 4, 10: 5}
    for t, a in expect.items():
        assert sortie_plan(t, r, ts, tt, tc).area_m2 == pytest.approx(a)
        assert float(max_area(t, r, ts, tt, tc)) == pytest.approx(a)
    assert sortie_plan(7, r, ts, tt, tc).sorties == 2
    assert sortie_plan(9, r, ts, tt, tc).sorties == 2  # plateau: a third sortie adds nothing yet


@pytest.mark.parametrize("seed", range(10))
def test_inverse_and_breakpoints(seed):
    rng = np.random.default_rng(100 + seed)
    r, ts, tt, tc = rng.uniform(50, 500), rng.uniform(0.2, 3) * DAY, rng.uniform(0, 2) * DAY, rng.uniform(0, 2) * DAY
    areas = rng.uniform(0, 30) * r * ts * rng.random(20)
    t = time_for_area(areas, r, ts, tt, tc)
    got = max_area(t, r, ts, tt, tc)
    assert np.allclose(got, areas, rtol=1e-10, atol=1e-3)
    # least such time: a little earlier there is less area (areas > 0)
    pos = areas > 0
    assert np.all(max_area(t[pos] * (1 - 1e-9), r, ts, tt, tc) < areas[pos])
    n = sorties_for_area(areas, r, ts)
    assert np.all(n * r * ts >= areas * (1 - 1e-12)) and np.all((n - 1) * r * ts < areas)
    # a(T) is linear between consecutive breakpoints (midpoint = mean of ends)
    bp = np.concatenate([[0.0], breakpoints(0.0, 10 * (tt + ts + tc), ts, tt, tc)])
    mid = 0.5 * (bp[1:] + bp[:-1])
    a0, a1, am = (max_area(x, r, ts, tt, tc) for x in (bp[:-1], bp[1:], mid))
    assert np.allclose(am, 0.5 * (a0 + a1), rtol=1e-12, atol=1e-6)
    # and not linear across a breakpoint (slope changes)
    inner = bp[1:-1]
    h = 1e-3 * min(ts, tt + tc) if tt + tc > 0 else 1e-3 * ts
    left = max_area(inner, r, ts, tt, tc) - max_area(inner - h, r, ts, tt, tc)
    right = max_area(inner + h, r, ts, tt, tc) - max_area(inner, r, ts, tt, tc)
    if tt + tc > 0:
        assert np.all(np.abs(left - right) > 0.5 * r * h)
