"""The monotone library (docs/model.md §Monotone library).

A design feasible for (mass limit m', depth d') is feasible for every (m ≥ m', d ≤ d'): it
is light enough, and a hull rated deeper holds at a shallower depth. Cell (m, d) therefore
*dominates* (m', d') when m ≥ m' and d ≤ d' (and they differ), and the best survey rate can
only grow with the mass limit and towards shallower depth. Independent random searches per
cell do not respect that. After the per-cell searches, `refine` gives each cell

1. warm starts: the best K topologies (by sortie rate) of every cell it dominates, each
   re-optimised by SLSQP for this cell from that design's θ; the walls, caps and
   everything else depending on the depth rating are re-sized by the model itself;
2. floors: the final design of every cell it dominates, as it is (rated for its own,
   deeper, depth and within its own, smaller, mass limit, so feasible here);

and keeps the best of its own search, the warm starts and the floors, by sortie rate
(a_sortie/t_sortie, the library's rate). Floors use the dominated cells' *final* designs,
so the cells are refined in dominance order (`refine_order`) and the result is monotone
by construction: no cell is below a cell it dominates.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable, Iterator

from core.design.continuous import optimize_topology
from core.design.problem import DesignTask
from core.design.records import TopologyRecord
from core.design.search import design_json
from core.errors import AuvfleetError
from core.grammar import Design

MASS_RTOL = 1e-6  # a floor's mass may exceed the limit by this (the search's mass tolerance)


@dataclass(frozen=True, order=True)
class Cell:
    mass_limit_kg: float
    depth_m: float

    def dominates(self, other: Cell) -> bool:
        """Every design feasible for `other` is feasible here (and the cells differ)."""
        return self != other and self.mass_limit_kg >= other.mass_limit_kg and self.depth_m <= other.depth_m

    def label(self) -> str:
        return f"{self.mass_limit_kg:.4g} kg / {self.depth_m:.4g} m"


def dominated(cell: Cell, cells: list[Cell]) -> list[Cell]:
    """The cells `cell` dominates, sorted (mass, then depth)."""
    return sorted({c for c in cells if cell.dominates(c)})


def refine_order(cells: list[Cell]) -> list[list[Cell]]:
    """Waves of cells: each cell comes after every cell it dominates (a topological order)."""
    left, done, waves = sorted(set(cells)), set(), []
    while left:
        wave = [c for c in left if all(d in done for d in dominated(c, left + sorted(done)))]
        waves.append(wave)
        done.update(wave)
        left = [c for c in left if c not in done]
    return waves


def sortie_rate(design: dict[str, Any] | None) -> float | None:
    if not design:
        return None
    rate = (design.get("candidate") or {}).get("sortie_rate_m2s")
    return float(rate) if isinstance(rate, (int, float)) else None


def top_k(designs: list[dict[str, Any]], k: int) -> list[dict[str, Any]]:
    """The k best designs by sortie rate, one per topology (its best θ); ties keep the earlier."""
    best: dict[str, dict[str, Any]] = {}
    for d in designs:
        h, r = d.get("topology_hash"), sortie_rate(d)
        if h is None or r is None:
            continue
        if h not in best or r > sortie_rate(best[h]):
            best[h] = d
    ranked = sorted(best.values(), key=lambda d: -sortie_rate(d))
    return ranked[:k]


@dataclass(frozen=True)
class Donor:
    """What a dominated cell offers: its final design (the floor) and its search's leaders."""

    cell: Cell
    final: dict[str, Any] | None
    leaders: tuple[dict[str, Any], ...] = ()


def warm_starts(donors: list[Donor], k: int) -> list[tuple[Cell, dict[str, Any]]]:
    """Each donor's best k topologies (its final design among them), deduplicated by topology
    across donors keeping the highest rate; deterministic order (donor cell, then rank)."""
    picked: dict[str, tuple[Cell, dict[str, Any]]] = {}
    for donor in sorted(donors, key=lambda d: d.cell):
        pool = list(donor.leaders) + ([donor.final] if donor.final else [])
        for d in top_k(pool, k):
            h = d["topology_hash"]
            if h not in picked or sortie_rate(d) > sortie_rate(picked[h][1]):
                picked[h] = (donor.cell, d)
    return sorted(picked.values(), key=lambda cd: (cd[0], -sortie_rate(cd[1])))


def feasible_floor(design: dict[str, Any], cell: Cell) -> bool:
    """A dominated cell's design, as it is, is feasible here: light enough and rated deep enough."""
    c = design.get("candidate") or {}
    mass, depth = c.get("mass_kg"), c.get("depth_m")
    return (isinstance(mass, (int, float)) and isinstance(depth, (int, float))
            and mass <= cell.mass_limit_kg * (1 + MASS_RTOL) and depth >= cell.depth_m)


def _inherited(design: dict[str, Any], donor: Cell) -> dict[str, Any]:
    return {**design, "inherited_from": {"mass_limit_kg": donor.mass_limit_kg, "depth_m": donor.depth_m}}


def refine(task: DesignTask, own: dict[str, Any] | None, donors: list[Donor], k: int, *,
           max_iter: int = 1000, should_stop: Callable[[], bool] | None = None) -> Iterator[TopologyRecord]:
    """Warm starts and floors for `task`'s cell (module docstring); one record per warm start,
    then one per floor (adopted or not). A record carrying `design` is a new best over `own`."""
    cell = Cell(task.mass_limit_kg, task.depth_m)
    starts = warm_starts(donors, k)
    floors = [(d.cell, d.final) for d in sorted(donors, key=lambda d: d.cell) if d.final]
    budget = len(starts) + len(floors)
    best, best_rate = own, sortie_rate(own)
    index = 0
    for source, start in starts:
        if should_stop is not None and should_stop():
            return
        t0 = time.perf_counter()
        common = dict(index=index, budget=budget, topology_hash=start["topology_hash"],
                      explanation=f"{start.get('explanation', '')} (warm start from {source.label()})")
        index += 1
        try:
            design = Design.from_json(start)
            res = optimize_topology(design, task, max_iter=max_iter, should_stop=should_stop,
                                    theta0=dict(design.theta))
        except (AuvfleetError, ValueError, ArithmeticError, RuntimeError) as exc:
            yield TopologyRecord(**common, feasible=False, reason=f"{type(exc).__name__}: {exc}",
                                 wall_s=time.perf_counter() - t0, best_sortie_rate_m2s=best_rate)
            continue
        rate = res.metrics.get("sortie_rate_m2s") if res.feasible else None
        design_out = None
        if rate is not None and (best_rate is None or rate > best_rate):
            best = design_out = design_json(design, res, task)
            best_rate = rate
        yield TopologyRecord(
            **common, feasible=res.feasible, survey_rate_m2s=res.metrics.get("r_survey_m2s") if res.feasible else None,
            sortie_rate_m2s=rate, objective=res.objective, max_violation=res.max_violation,
            iterations=res.iterations, nlopt_code=res.nlopt_code, wall_s=res.wall_s, reason=res.reason,
            best_so_far_m2s=(best or {}).get("candidate", {}).get("survey_rate_m2s"),
            best_sortie_rate_m2s=best_rate, design=design_out)
    for source, final in floors:  # one record per floor, adopted or not
        rate, c = sortie_rate(final), final.get("candidate") or {}
        ok = rate is not None and feasible_floor(final, cell)
        adopt = ok and (best_rate is None or rate > best_rate)
        if adopt:
            best, best_rate = _inherited(final, source), rate
        yield TopologyRecord(
            index=index, budget=budget, topology_hash=final.get("topology_hash", ""),
            explanation=f"{final.get('explanation', '')} (the design of {source.label()}, as it is)",
            feasible=ok, survey_rate_m2s=c.get("survey_rate_m2s") if ok else None,
            sortie_rate_m2s=rate if ok else None,
            reason=None if ok else f"not feasible for {cell.label()} as it is (mass or depth rating)",
            best_so_far_m2s=(best or {}).get("candidate", {}).get("survey_rate_m2s"),
            best_sortie_rate_m2s=best_rate, design=best if adopt else None)
        index += 1


def violations(rates: dict[Cell, float | None], rtol: float = 0.0) -> list[tuple[Cell, Cell, float]]:
    """(cell, a cell it dominates, shortfall) wherever a cell's rate is below a dominated cell's
    by more than rtol (relative); a cell with no design counts as rate 0."""
    out = []
    for c, r in rates.items():
        for d in dominated(c, list(rates)):
            rd = rates[d]
            if rd is None:
                continue
            rc = r or 0.0
            if rc < rd * (1 - rtol):
                out.append((c, d, (rd - rc) / rd))
    return sorted(out, key=lambda v: -v[2])
