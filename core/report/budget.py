"""Budget adequacy: re-search a subset of designs with k× the topologies and re-solve the fleet.

The search is seeded per (mass, depth), so a k× budget evaluates the default budget's
topologies first and can only find designs at least as good. If the fleet's mission
time moves by less than the threshold, the default budget is adequate for this mission.
"""
from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

from core.fleet import solve_fleet
from core.mission.spec import mission_from_dict
from core.report.data import RunData


@dataclass(frozen=True)
class BudgetCheck:
    factor: float
    topologies: int
    redesigned: tuple[str, ...]  # "mass kg / depth m" of the re-searched cells
    days_default: float
    days_more: float
    threshold: float = 0.02

    @property
    def relative_change(self) -> float:
        return abs(self.days_more - self.days_default) / self.days_default

    @property
    def adequate(self) -> bool:
        return self.relative_change < self.threshold

    def text(self) -> str:
        verdict = "adequate" if self.adequate else "NOT adequate"
        return (f"Re-searched {len(self.redesigned)} designs ({', '.join(self.redesigned)}) with "
                f"{self.factor:g}× the topologies ({self.topologies}): the fleet's mission time goes from "
                f"{self.days_default:.2f} to {self.days_more:.2f} days ({100 * self.relative_change:.2f} %); "
                f"the default budget is {verdict} (threshold {100 * self.threshold:g} %).")

    def to_json(self) -> dict[str, Any]:
        return {"factor": self.factor, "topologies": self.topologies, "redesigned": list(self.redesigned),
                "days_default": self.days_default, "days_more": self.days_more,
                "relative_change": self.relative_change, "adequate": self.adequate, "text": self.text()}


def _search_cell(args: tuple[dict, float, float, int]) -> dict | None:
    import torch

    from core.design.search import best_design
    from core.errors import InfeasibleError

    torch.set_num_threads(1)
    spec, mass, depth, topologies = args
    try:
        return best_design(mission_from_dict(spec), mass, depth, topologies=topologies)["candidate"]
    except InfeasibleError:
        return None


def budget_check(run: RunData, *, factor: float = 2.0, workers: int = 2) -> BudgetCheck:
    """Re-search the library cells the optimal fleet uses with `factor`× the topologies."""
    mission = mission_from_dict(run.mission)
    lib = [d for d in run.library if d.candidate]
    used = {e["design_id"] for e in (run.fleet or {}).get("fleet", [])}
    subset = [d for d in lib if d.candidate["id"] in used]
    topologies = int(round(factor * mission.search.topologies))
    jobs = [(run.mission, d.mass_limit_kg, d.depth_m, topologies) for d in subset]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        better = list(pool.map(_search_cell, jobs))
    candidates = []
    for d in lib:
        c = dict(d.candidate)
        if d in subset:
            new = better[subset.index(d)]
            if new is not None:
                c.update({k: new[k] for k in ("mass_kg", "survey_rate_m2s", "t_survey_s", "t_transit_s")})
        candidates.append(c)
    bins, budget, tc = mission.depth_bins(), mission.fleet_mass_kg, mission.charge_time_s
    default = solve_fleet([d.candidate for d in lib], bins, budget, tc)
    more = solve_fleet(candidates, bins, budget, tc)
    return BudgetCheck(factor, topologies, tuple(f"{d.mass_limit_kg:g} kg / {d.depth_m:g} m" for d in subset),
                       default.mission_time_days, more.mission_time_days)
