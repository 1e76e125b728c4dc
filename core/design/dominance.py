"""The monotone library (docs/model.md §Monotone library).

A design feasible for (mass limit m', depth d') is feasible for every (m ≥ m', d ≤ d'): it
is light enough, and a hull rated deeper holds at a shallower depth. Cell (m, d) therefore
*dominates* (m', d') when m ≥ m' and d ≤ d' (and they differ), and the best survey rate can
only grow with the mass limit and towards shallower depth. Independent searches per cell do
not respect that. After the per-cell searches, each cell is refined (`refine`, one Ray task
per cell, all in parallel):

1. warm starts: the best K topologies (by sortie rate) of every cell it dominates, and the
   best topology of every cell that dominates it, each re-optimised by SLSQP for this cell
   from that design's θ; the walls, caps and everything else depending on the depth rating
   are re-sized by the model itself;
2. a local search (`core.design.local`) over the grammar's edits of the best so far;

and keeps the best of its own search, the warm starts and the local search, by sortie rate
(a_sortie/t_sortie, the library's rate). Then, once every cell is refined, the floors
(`best_floor`): a cell takes, as it is, the best refined design of any cell it dominates
when that beats its own (rated for its own, deeper, depth and within its own, smaller, mass
limit, so feasible here). Dominance is transitive, so a cell's floor is the best refined
design over all the cells below it, in any order of the pass, and no cell ends below a cell
it dominates: monotone by construction.
"""
from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass

from core.design.evaluation import EVALUATION_ERRORS, evaluate_topology, rank
from core.design.local import Optimised, from_search, local_search, rate_bound
from core.design.records import DesignRecord, InheritedFrom, TopologyRecord, sortie_rate
from core.design.topology_problem import DesignTask
from core.grammar.edits import Realised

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


def top_k(designs: list[DesignRecord], k: int) -> list[DesignRecord]:
    """The k best designs by sortie rate, one per topology (its best θ); ties keep the earlier."""
    best: dict[str, DesignRecord] = {}
    for d in designs:
        h, r = d.topology_hash, sortie_rate(d)
        if h not in best or r > sortie_rate(best[h]):
            best[h] = d
    ranked = sorted(best.values(), key=lambda d: -sortie_rate(d))
    return ranked[:k]


@dataclass(frozen=True)
class Donor:
    """What a comparable cell offers as warm starts: its search's leaders (a cell that
    dominates the refined cell offers its search's best only)."""

    cell: Cell
    leaders: tuple[DesignRecord, ...] = ()


def warm_starts(donors: list[Donor], k: int) -> list[tuple[Cell, DesignRecord]]:
    """Each donor's best k topologies, deduplicated by topology across donors keeping the
    highest rate; deterministic order (donor cell, then rank)."""
    picked: dict[str, tuple[Cell, DesignRecord]] = {}
    for donor in sorted(donors, key=lambda d: d.cell):
        for d in top_k(list(donor.leaders), k):
            h = d.topology_hash
            if h not in picked or sortie_rate(d) > sortie_rate(picked[h][1]):
                picked[h] = (donor.cell, d)
    return sorted(picked.values(), key=lambda cd: (cd[0], -sortie_rate(cd[1])))


def feasible_floor(design: DesignRecord, cell: Cell) -> bool:
    """A dominated cell's design, as it is, is feasible here: light enough and rated deep enough."""
    c = design.candidate
    return c.mass_kg <= cell.mass_limit_kg * (1 + MASS_RTOL) and c.depth_m >= cell.depth_m


def refine(task: DesignTask, own: DesignRecord | None, donors: list[Donor], k: int, *,
           local_rounds: int = 0, max_iter: int = 1000,
           should_stop: Callable[[], bool] | None = None,
           searched: Iterable[TopologyRecord] = (), memo: Optimised | None = None,
           bound: Callable[[str, Realised, DesignRecord], float] | None = rate_bound,
           ) -> Iterator[TopologyRecord]:
    """Warm starts and the local search for `task`'s cell (module docstring): one record per
    warm start, then one per local-search neighbour optimised. `donors`: the comparable cells;
    `searched`: the records of the cell's own search (own is its best), which the local search
    does not optimise again (`core.design.local.from_search`), or `memo` (given: filled here);
    `bound`: the local search's order and pruning bound, and with it the warm starts' (None:
    neither): a warm start from a cell that dominates this one is not optimised when its rate
    there does not beat the best so far, as its topology's optimum here cannot exceed its optimum
    there (this cell's designs are feasible there), which SLSQP found or came near. A record
    carrying `design` is a new best over `own`. The floors come after (`best_floor`)."""
    memo = from_search(searched) if memo is None else memo
    here = Cell(task.mass_limit_kg, task.depth_m)
    starts = warm_starts(donors, k)
    if bound is not None:  # the cells below first (they raise the best), then the bounded ones, best first
        starts.sort(key=lambda cd: (cd[0].dominates(here), -rank(cd[1]) if cd[0].dominates(here) else 0))
    best, index = own, 0
    for position, (source, start) in enumerate(starts):
        if should_stop is not None and should_stop():
            return
        if bound is not None and source.dominates(here) and rank(start) <= rank(best):
            memo.pruned += len(starts) - position  # and every later one (sorted): none can beat the best
            break
        explanation = f"{start.explanation} (warm start from {source.label()})"
        try:
            design = start.to_design()
        except EVALUATION_ERRORS as exc:
            yield TopologyRecord.failed(exc, time.perf_counter(), index=index, budget=len(starts),
                                        topology_hash=start.topology_hash, explanation=explanation,
                                        best_sortie_rate_m2s=sortie_rate(best))
            index += 1
            continue
        ev = evaluate_topology(design, task, best, index=index, budget=len(starts), explanation=explanation,
                               starts=lambda prob, d=design: [dict(d.theta)], max_iter=max_iter,
                               should_stop=should_stop)
        best = ev.new_best or best
        index += 1
        yield ev.record
        if ev.cancelled:
            return
    yield from local_search(task, best, local_rounds, index=index, max_iter=max_iter, should_stop=should_stop,
                            memo=memo, bound=bound)


def best_floor(cell: Cell, own: DesignRecord | None,
               below: list[tuple[Cell, DesignRecord]]) -> tuple[Cell, DesignRecord] | None:
    """The floor `cell` adopts: the refined design, of a cell it dominates, with the highest
    sortie rate above `own`'s that is feasible here as it is (`feasible_floor`); None if
    none beats `own`. Ties keep the earlier cell (sorted), so the choice is deterministic."""
    pick, rate = None, sortie_rate(own)
    for donor, design in sorted(below, key=lambda cd: cd[0]):
        r = sortie_rate(design)
        if cell.dominates(donor) and r is not None and feasible_floor(design, cell) and (rate is None or r > rate):
            pick, rate = (donor, design), r
    return pick


def inherited(design: DesignRecord, donor: Cell) -> DesignRecord:
    """A floor's design record: the donor's, marked with the cell it came from."""
    return design.model_copy(update={"inherited_from": InheritedFrom(mass_limit_kg=donor.mass_limit_kg,
                                                                     depth_m=donor.depth_m)})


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
