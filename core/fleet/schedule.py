"""Who surveys what: deepest-first filling of the bins, and an independent check.

Filling proves eq. (20) sufficient. Go through the bins deepest first; bin j may
use any remaining capacity of vehicles with ℓ > j. Before bin j, the deeper bins
took exactly D_{j+1} of area, all from vehicles with ℓ > j+1 ⊆ {ℓ > j}, so the
capacity left for bin j is Σ_{ℓ_i > j} k_i a_i − D_{j+1} ≥ D_j − D_{j+1} = Â_j.
Within a bin the shallowest-rated vehicles go first, to keep deep ones free.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from core.fleet.closed_form import sorties_for_area, time_for_area
from core.fleet.problem import FleetProblem
from core.mission.spec import DepthBin

# Area and time comparisons in checks are relative to this (floating-point sums).
CHECK_RTOL = 1e-9


@dataclass(frozen=True)
class VehicleSchedule:
    """One vehicle: its design, sorties, working time and area per bin (m²)."""

    design_id: str
    index: int  # 0..count−1 among the vehicles of its design
    sorties: int
    working_time_s: float
    area_by_bin_m2: tuple[float, ...]


def fill_deepest_first(p: FleetProblem, counts: np.ndarray, time_limit_s: float) -> np.ndarray:
    """Area (m²) each design type surveys in each bin, shape [n, K]."""
    cap = counts * p.areas(time_limit_s)
    assign = np.zeros((p.n, len(p.bins)))
    order = np.argsort(p.level, kind="stable")  # shallowest-rated first
    for j in range(len(p.bins) - 1, -1, -1):
        left = p.bins[j].area_m2
        for i in order:
            if left <= 0:
                break
            if p.level[i] <= j or cap[i] <= 0:
                continue
            take = min(cap[i], left)
            assign[i, j] += take
            cap[i] -= take
            left -= take
        if left > CHECK_RTOL * p.tails[0]:
            raise ArithmeticError(f"bin {j} short by {left} m²: the fleet does not meet eq. (20)")
        if left > 0:  # a rounding residue: give it to the last eligible type that was used
            used = [i for i in order if p.level[i] > j and counts[i] > 0]
            assign[used[-1], j] += left
    return assign


def vehicle_schedules(p: FleetProblem, counts: np.ndarray, assign: np.ndarray) -> list[VehicleSchedule]:
    """Split each type's areas equally among its vehicles; each flies the fewest
    sorties for its share and works the least time for it (inverse of eq. 21)."""
    out: list[VehicleSchedule] = []
    for i in np.flatnonzero(counts):
        share = assign[i] / counts[i]
        total = float(share.sum())
        c = p.candidates[i]
        sorties = int(sorties_for_area(total, c.survey_rate_m2s, c.t_survey_s))
        t_work = float(time_for_area(total, c.survey_rate_m2s, c.t_survey_s, c.t_transit_s, p.charge_time_s))
        for v in range(int(counts[i])):
            out.append(VehicleSchedule(c.id, v, sorties, t_work, tuple(float(x) for x in share)))
    return out


def check_schedule(
    schedule: list[VehicleSchedule],
    candidates: dict[str, tuple[float, float, float, float]],
    bins: tuple[DepthBin, ...] | list[DepthBin],
    charge_time_s: float,
    time_limit_s: float,
) -> list[str]:
    """Problems with a schedule, checked from first principles (empty list: valid).

    `candidates` maps id → (depth_m, survey_rate_m2s, t_survey_s, t_transit_s).
    Checks: every bin covered; each vehicle only in bins whose deep edge it is rated
    for; its sorties hold its area (N·r·ts ≥ area); its working time is at least
    N·tt + (N−1)·tc + area/r (eqs. 18–19) and at most the time limit."""
    problems: list[str] = []
    total = sum(b.area_m2 for b in bins)
    covered = [0.0] * len(bins)
    for v in schedule:
        depth, rate, ts, tt = candidates[v.design_id]
        area = sum(v.area_by_bin_m2)
        for k, (b, x) in enumerate(zip(bins, v.area_by_bin_m2)):
            if x < -CHECK_RTOL * total:
                problems.append(f"{v.design_id}#{v.index}: negative area in bin {k}")
            if x > 0 and b.hi_m > depth + 1e-6:
                problems.append(f"{v.design_id}#{v.index}: surveys bin {k} ({b.hi_m} m) but is rated {depth} m")
            covered[k] += x
        n = v.sorties
        if area > 0 and n * rate * ts < area * (1 - CHECK_RTOL):
            problems.append(f"{v.design_id}#{v.index}: {n} sorties cannot hold {area} m²")
        need = (n * tt + (n - 1) * charge_time_s + area / rate) if n > 0 else 0.0
        if v.working_time_s < need * (1 - CHECK_RTOL):
            problems.append(f"{v.design_id}#{v.index}: works {v.working_time_s} s, needs {need} s")
        if v.working_time_s > time_limit_s * (1 + CHECK_RTOL):
            problems.append(f"{v.design_id}#{v.index}: works {v.working_time_s} s > T* = {time_limit_s} s")
    for k, b in enumerate(bins):
        if not math.isclose(covered[k], b.area_m2, rel_tol=CHECK_RTOL, abs_tol=CHECK_RTOL * total) \
                and covered[k] < b.area_m2:
            problems.append(f"bin {k} covered {covered[k]} m² of {b.area_m2} m²")
    return problems

