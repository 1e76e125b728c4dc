"""Eq. (21): the most area one vehicle can survey within a time limit T.

With N sorties and working time T̃ ≤ T, the vehicle surveys
    a(N, T̃) = r · (T̃ − N·tt − (N−1)·tc),   N·tt + (N−1)·tc ≤ T̃ ≤ N·(tt+ts) + (N−1)·tc.
For fixed N the best T̃ is min(T, N(tt+ts)+(N−1)tc), so
    a(N) = r · min(T − N·tt − (N−1)·tc, N·ts),
the minimum of a decreasing and an increasing line in N: a concave function whose
integer maximum lies at ⌊x⌋ or ⌈x⌉, x = (T+tc)/(tt+ts+tc) (the paper's rule).

Written per sortie cycle c = tt+ts+tc, the same maximum is, for n = ⌊(T+tc)/c⌋,
    a(T) = r · (n·ts + clip(T − n·c − tt, 0, ts)),
which is continuous, non-decreasing and piecewise linear in T: slope r while a
sortie is surveying, slope 0 while in transit or charging. Its breakpoints are
n·c + tt (survey starts) and n·c + tt + ts (survey ends), n = 0, 1, ...
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# An area a rounding error above k full sorties needs k sorties, not k + 1.
_CEIL_RTOL = 1e-12


@dataclass(frozen=True)
class SortiePlan:
    """The optimum of eq. (21): area, number of sorties N and working time T̃."""

    area_m2: float
    sorties: int
    working_time_s: float


def sortie_plan(time_limit_s: float, rate: float, t_survey: float, t_transit: float, t_charge: float) -> SortiePlan:
    """Eq. (21) solved as the paper states it: try N = ⌊x⌋ and ⌈x⌉, reject infeasible N."""
    if time_limit_s < t_transit or t_survey <= 0 or rate <= 0:
        return SortiePlan(0.0, 0, 0.0)  # not even one round trip fits (or nothing to survey)
    x = (time_limit_s + t_charge) / (t_transit + t_survey + t_charge)
    best = SortiePlan(0.0, 0, 0.0)
    for n in sorted({max(1, math.floor(x)), max(1, math.ceil(x))}):
        overhead = n * t_transit + (n - 1) * t_charge  # eq. (18) lower bound on T̃
        if overhead > time_limit_s:
            continue  # infeasible N
        t_work = min(time_limit_s, n * (t_transit + t_survey) + (n - 1) * t_charge)  # eq. (19)
        area = rate * (t_work - overhead)
        if area > best.area_m2:
            best = SortiePlan(area, n, t_work)
    return best


def max_area(time_limit_s, rate, t_survey, t_transit, t_charge):
    """Vectorised a(T) (eq. 21 in the per-cycle form above); broadcasts over arrays."""
    t = np.asarray(time_limit_s, dtype=float)
    cycle = t_transit + t_survey + t_charge
    n = np.floor((t + t_charge) / cycle)
    return rate * (n * t_survey + np.clip(t - n * cycle - t_transit, 0.0, t_survey))


def time_for_area(area_m2, rate, t_survey, t_transit, t_charge):
    """Inverse of a(T): the least T with a(T) ≥ area; vectorised.

    Needs q = area/r of survey time: N = ⌈q/ts⌉ sorties, the last one partial, so
    T = (N−1)·c + tt + (q − (N−1)·ts)."""
    q = np.asarray(area_m2, dtype=float) / rate
    n = np.maximum(np.ceil(q / t_survey * (1 - _CEIL_RTOL)), 1.0)
    cycle = t_transit + t_survey + t_charge
    return np.where(q > 0, (n - 1) * cycle + t_transit + (q - (n - 1) * t_survey), 0.0)


def sorties_for_area(area_m2, rate, t_survey):
    """Fewest sorties that survey `area_m2`: ⌈area/(r·ts)⌉ (0 for no area)."""
    q = np.asarray(area_m2, dtype=float) / rate
    return np.where(q > 0, np.maximum(np.ceil(q / t_survey * (1 - _CEIL_RTOL)), 1.0), 0.0).astype(int)


def breakpoints(lo: float, hi: float, t_survey, t_transit, t_charge) -> np.ndarray:
    """Sorted breakpoints of a(T) strictly inside (lo, hi) for every vehicle given (arrays)."""
    ts = np.atleast_1d(np.asarray(t_survey, dtype=float))
    tt = np.broadcast_to(np.asarray(t_transit, dtype=float), ts.shape)
    tc = float(t_charge)
    out = []
    for s, t in zip(ts, tt):
        c = t + s + tc
        n0 = max(0, math.floor((lo - t - s) / c))
        n1 = math.floor((hi - t) / c)
        if n1 < n0:
            continue
        n = np.arange(n0, n1 + 1, dtype=float)
        pts = np.concatenate([n * c + t, n * c + t + s])
        out.append(pts[(pts > lo) & (pts < hi)])
    if not out:
        return np.empty(0)
    return np.unique(np.concatenate(out))


def breakpoint_count(lo: float, hi: float, t_survey, t_transit, t_charge) -> int:
    """Upper estimate of the number of breakpoints in (lo, hi), without listing them:
    at most 2·((hi−lo)/c + 1) per vehicle."""
    ts = np.atleast_1d(np.asarray(t_survey, dtype=float))
    cycle = np.asarray(t_transit, dtype=float) + ts + t_charge
    return int(np.sum(2.0 * ((hi - lo) / cycle + 1.0)))
