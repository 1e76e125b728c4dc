"""Seeded random fleet instances and first-principles helpers shared by the fleet tests."""
from __future__ import annotations

import numpy as np

from core.fleet import Candidate, sortie_plan
from core.mission.spec import DepthBin

DAY = 86400.0


def random_bins(rng: np.random.Generator, k: int) -> list[DepthBin]:
    cuts = np.sort(rng.choice(np.arange(3, 21) * 50.0, size=k, replace=False))
    edges = np.concatenate([[100.0], cuts])
    areas = rng.uniform(0.2, 1.5, size=k) * 1e9
    if k > 1 and rng.random() < 0.15:
        areas[rng.integers(k)] = 0.0  # an empty bin now and then
    return [DepthBin(float(a), float(b), float(s)) for a, b, s in zip(edges, edges[1:], areas)]


def random_instance(rng: np.random.Generator, n_types: int, n_bins: int, *, budget_scale=(1.5, 5.0),
                    integer_masses: bool = False):
    """(candidates, bins, budget_kg, charge_time_s); at least one affordable full-depth type."""
    bins = random_bins(rng, n_bins)
    his = [b.hi_m for b in bins]
    cands = []
    for i in range(n_types):
        depth = float(rng.choice(his)) if i > 0 else his[-1]
        if rng.random() < 0.2:
            depth += float(rng.uniform(0, 40))  # rated between cutoffs
        mass = float(rng.integers(1, 11) * 100) if integer_masses else float(rng.uniform(80, 1200))
        cands.append(Candidate(
            id=f"c{i}",
            mass_kg=mass,
            depth_m=depth,
            survey_rate_m2s=float(rng.uniform(80, 500)),
            t_survey_s=float(rng.uniform(0.3, 4.0) * DAY),
            t_transit_s=float(rng.uniform(0.0, 2.5) * DAY),
        ))
    tc = float(rng.choice([0.0, 0.5 * DAY, DAY, float(rng.uniform(0, 2) * DAY)]))
    full_masses = [c.mass_kg for c in cands if c.depth_m >= his[-1]]
    budget = max(min(full_masses), float(np.median([c.mass_kg for c in cands])) * rng.uniform(*budget_scale))
    if integer_masses and rng.random() < 0.5:
        budget = float(round(budget / 100) * 100) or 100.0
        budget = max(budget, min(full_masses))
    return cands, bins, budget, tc


def tails_at(cands, counts: dict[str, int], bins, tc: float, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(demand D_j, fleet area) for every j of eq. (20), from the paper's form of eq. (21)."""
    demand = np.array([sum(b.area_m2 for b in bins[j:]) for j in range(len(bins))])
    have = np.zeros(len(bins))
    by_id = {c.id: c for c in cands}
    for cid, k in counts.items():
        c = by_id[cid]
        a = sortie_plan(t, c.survey_rate_m2s, c.t_survey_s, c.t_transit_s, tc).area_m2
        for j, _b in enumerate(bins):
            if c.depth_m + 1e-6 >= bins[j].hi_m:
                have[j] += k * a
    return demand, have


def assert_feasible(cands, counts, bins, budget, tc, t, rtol=1e-9):
    by_id = {c.id: c for c in cands}
    mass = sum(by_id[i].mass_kg * k for i, k in counts.items())
    assert mass <= budget * (1 + 1e-12), (mass, budget)
    demand, have = tails_at(cands, counts, bins, tc, t)
    assert np.all(have >= demand * (1 - rtol) - 1e-6), (have, demand)
