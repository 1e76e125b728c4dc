"""Homogeneous baselines: fleets of N identical vehicles (the paper's Table II).

N identical full-depth vehicles finish when each has surveyed D_0/N (an equal
split is optimal: the fleet finishes when its slowest vehicle does, and all have
the same a(T)), i.e. at T = a⁻¹(D_0/N) (closed_form.time_for_area).
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from core import validate
from core.constants import DAY_S
from core.errors import InputError
from core.fleet.candidate import Candidate
from core.fleet.closed_form import sorties_for_area, time_for_area
from core.fleet.demand import DEPTH_TOL_M, as_bins
from core.fleet.problem import MASS_RTOL
from core.mission.spec import DepthBin


@dataclass(frozen=True)
class HomogeneousRow:
    """One row of Table II: N vehicles of one design, each at most budget/N kg."""

    n: int
    mass_per_vehicle_kg: float  # the design's mass limit, budget / N
    design_id: str | None
    mission_time_s: float | None  # None when the row is infeasible
    sorties_per_vehicle: int | None
    reason: str | None = None  # why the row is infeasible

    @property
    def mission_time_days(self) -> float | None:
        return None if self.mission_time_s is None else self.mission_time_s / DAY_S


def _homogeneous_time(c: Candidate, n: int, total_m2: float, charge_time_s: float) -> tuple[float, int]:
    share = total_m2 / n
    t = float(time_for_area(share, c.survey_rate_m2s, c.t_survey_s, c.t_transit_s, charge_time_s))
    return t, int(sorties_for_area(share, c.survey_rate_m2s, c.t_survey_s))


def _unusable(c: Candidate, bins: tuple[DepthBin, ...]) -> str | None:
    if c.depth_m + DEPTH_TOL_M < bins[-1].hi_m:
        return f"design {c.id!r} is rated {c.depth_m:g} m, not full depth ({bins[-1].hi_m:g} m)"
    if c.t_survey_s <= 0 or c.survey_rate_m2s <= 0:
        return f"design {c.id!r} cannot survey (t_survey_s = {c.t_survey_s:g}, rate = {c.survey_rate_m2s:g})"
    return None


def homogeneous_table(
    designs: Mapping[int, Candidate | Mapping[str, Any] | None],
    bins: Iterable[DepthBin | Mapping[str, Any]],
    mass_budget_kg: float,
    charge_time_s: float,
) -> list[HomogeneousRow]:
    """Table II: for each N, the time of N identical vehicles of the design supplied
    for N (made for budget/N kg at full depth; None when that design is missing)."""
    bins = as_bins(bins)
    validate.positive("mass_budget_kg", mass_budget_kg, unit="kg")
    validate.number("charge_time_s", charge_time_s, 0, unit="s")
    total = sum(b.area_m2 for b in bins)
    rows: list[HomogeneousRow] = []
    for n in sorted(designs):
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise InputError("designs", f"keys must be vehicle counts >= 1, got {n!r}")
        limit = mass_budget_kg / n
        c = designs[n]
        if c is None:
            rows.append(HomogeneousRow(n, limit, None, None, None, "no design for this mass"))
            continue
        if not isinstance(c, Candidate):
            c = Candidate.from_mapping(c)
        why = _unusable(c, bins)
        if why is None and c.mass_kg > limit * (1 + MASS_RTOL) + 1e-9:
            why = f"design {c.id!r} weighs {c.mass_kg:g} kg > {limit:g} kg"
        if why:
            rows.append(HomogeneousRow(n, limit, c.id, None, None, why))
            continue
        t, sorties = _homogeneous_time(c, n, total, charge_time_s)
        rows.append(HomogeneousRow(n, limit, c.id, t, sorties))
    return rows


def best_homogeneous(
    candidates: Iterable[Candidate],
    bins: Iterable[DepthBin | Mapping[str, Any]],
    mass_budget_kg: float,
    charge_time_s: float,
) -> list[HomogeneousRow]:
    """For each full-depth design of a library, its best single-design fleet (as many
    as fit the budget: more identical vehicles never take longer), fastest first."""
    bins = as_bins(bins)
    total = sum(b.area_m2 for b in bins)
    rows = []
    for c in candidates:
        if _unusable(c, bins) is not None:
            continue
        n = int(np.floor(mass_budget_kg * (1 + MASS_RTOL) / c.mass_kg))
        if n < 1:
            continue
        t, sorties = _homogeneous_time(c, n, total, charge_time_s)
        rows.append(HomogeneousRow(n, c.mass_kg, c.id, t, sorties))
    return sorted(rows, key=lambda r: r.mission_time_s)


def format_table_ii(rows: list[HomogeneousRow]) -> str:
    """Rows in the layout of the paper's Table II."""
    lines = [
        "TABLE II  MISSION TIMES USING A SINGLE VEHICLE TYPE",
        f"{'Number of vehicles':>18}  {'Mass per vehicle (kg)':>21}  {'Mission time (days)':>19}",
    ]
    for r in rows:
        days = f"{r.mission_time_days:.1f}" if r.mission_time_s is not None else f"- ({r.reason})"
        lines.append(f"{r.n:>18d}  {math.floor(r.mass_per_vehicle_kg + 1e-9):>21d}  {days:>19}")
    return "\n".join(lines)
