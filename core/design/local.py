"""Local search over the grammar's edits (docs/model.md §Monotone library, "local search").

The last part of a cell's refine step. From the cell's best design so far, every design
one edit away (`core.grammar.edits.neighbours`: add / remove a battery, hull segment or
thruster, move a component, swap a thruster model, mirror) is optimised by SLSQP from
`initial_theta` (the searches' start; LOCAL_STARTS). If the best neighbour beats the
cell's best, it becomes the best and its neighbourhood is swept in turn, for at most
`rounds` sweeps of at most MAX_LOCAL_NEIGHBOURS (200) neighbours each (best improvement;
deterministic, no random draws).

Two things make a sweep cheaper without changing what it can find:

- the memo (`Optimised`): SLSQP is deterministic, so a topology already optimised for this
  cell from `initial_theta` (by the cell's own search, `from_search`, or by an earlier
  sweep) has a known result. A known result that does not beat the best so far cannot
  change the sweep, so it is not optimised again (no record); one that would beat it is
  optimised again as usual (it cannot happen with the memo of the cell's own search: the
  refine step starts from that search's best).
- the order (`by_bound`): the neighbours are swept in decreasing order of an optimistic
  bound on their sortie rate (`rate_bound`), and a neighbour whose bound does not beat the
  best so far is not optimised. The bound is a heuristic, not a proof: what it gives up
  on the paper mission is measured in docs/model.md §Monotone library.

It finds what the sampled searches leave behind near their best: the same components in a
better order (measured in docs/budget_check.md).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field

import nlopt

from core.design.continuous import POLISH_MARGIN
from core.design.evaluation import evaluate_topology, rank
from core.design.evolve import CHILD_STARTS, Proposal, start_thetas
from core.design.records import DesignRecord, TopologyRecord
from core.design.topology_problem import DesignTask
from core.grammar.edits import Realised, neighbours
from core.mission.spec import MAX_LOCAL_NEIGHBOURS

LOCAL_STARTS = "initial"  # `start_thetas` mode: "both" (+ the parent-seeded start) costs 2× for less
SKIP_RTOL = 1e-9  # a known rate this close to the best is optimised again (the roundoff of a renumbered θ)


@dataclass
class Optimised:
    """The memo of one cell's refine step: topology hash → the sortie rate SLSQP reached on it
    for this cell from `initial_theta` with the mission's max_iter (None: infeasible or the
    model raised). `skipped` counts the neighbours it saved, `pruned` those the bound saved."""

    rates: dict[str, float | None] = field(default_factory=dict)
    skipped: int = 0
    pruned: int = 0

    def settles(self, topology_hash: str, best: DesignRecord | None) -> bool:
        """The topology's result is known and does not beat `best`: optimising it again would
        change nothing but the records."""
        if topology_hash not in self.rates:
            return False
        rate = self.rates[topology_hash]
        return rate is None or rate < rank(best) * (1 - SKIP_RTOL)

    def add(self, record: TopologyRecord) -> None:
        """A run of this step from `initial_theta` (not cut short)."""
        if _complete(record):
            self.rates[record.topology_hash] = record.sortie_rate_m2s if record.feasible else None


def _complete(record: TopologyRecord) -> bool:
    """SLSQP ran and ended by itself: not an error (which may have come after a first run),
    not cancelled, not cut by a wall time."""
    return bool(record.topology_hash) and record.nlopt_code is not None and record.reason != "cancelled" \
        and record.nlopt_code != nlopt.MAXTIME_REACHED


def from_search(records: Iterable[TopologyRecord]) -> Optimised:
    """The memo of a cell's own search (its records, any order): every topology the search
    optimised exactly as the local search would, from `initial_theta` alone. Not a topology the
    search may have polished (`core.design.topology_search`: a feasible stalled run within
    POLISH_MARGIN of the best objective so far gets a second, unstalled run; a polished record's
    objective is at most its first run's, so a feasible record below that threshold is left
    out, whether it was polished or not), and none if the search's children start elsewhere."""
    memo = Optimised()
    if CHILD_STARTS != LOCAL_STARTS or LOCAL_STARTS != "initial":
        return memo
    best_obj = math.inf  # the search's best objective before each record (as the search keeps it)
    for r in sorted(records, key=lambda r: r.index):
        if r.feasible and r.objective is not None:
            if r.objective >= best_obj + POLISH_MARGIN * abs(best_obj):
                memo.add(r)
            best_obj = min(best_obj, r.objective)
        else:
            memo.add(r)
    return memo


# ---- the order of a sweep ------------------------------------------------------------

# Edits that only take from the parent: a hull segment fewer (its contents move to a neighbour;
# the parent with that segment at its shortest is nearly the child) or an extra thruster fewer.
# Their bound is the parent's rate: such a child is not expected to beat its parent, the best.
TAKE_ONLY = frozenset({"remove_segment", "remove_thruster"})


def rate_bound(name: str, child: Realised, parent: DesignRecord) -> float:
    """An optimistic bound on the sortie rate of `child`, one edit (`name`) from `parent`:
    the parent's rate for a TAKE_ONLY edit, else none (+inf). Heuristic: the parent is a
    local optimum of SLSQP, not the global one, and a thruster fewer also saves its mass."""
    rate = parent.candidate.sortie_rate_m2s
    return rate if name in TAKE_ONLY and rate is not None else math.inf


def by_bound(around: list[tuple[str, Realised]], parent: DesignRecord,
             bound: Callable[[str, Realised, DesignRecord], float] | None = rate_bound,
             ) -> list[tuple[float, str, Realised]]:
    """The sweep's neighbours with their bounds, the most promising first (ties keep the
    neighbourhood's order); without `bound`, every bound is +inf and the order is kept."""
    scored = [(math.inf if bound is None else bound(name, child, parent), i, name, child)
              for i, (name, child) in enumerate(around)]
    scored.sort(key=lambda s: (-s[0], s[1]))
    return [(b, name, child) for b, _, name, child in scored]


def local_search(task: DesignTask, best: DesignRecord | None, rounds: int, *, index: int = 0,
                 max_iter: int = 1000, should_stop: Callable[[], bool] | None = None,
                 memo: Optimised | None = None,
                 bound: Callable[[str, Realised, DesignRecord], float] | None = rate_bound,
                 ) -> Iterator[TopologyRecord]:
    """Sweep the neighbourhood of `best` (a design of this cell) up to `rounds` times;
    one record per neighbour optimised, numbered from `index`. A record carrying `design` is
    a new best (by sortie rate, the library's rate). `memo`: what this cell already optimised
    from `initial_theta` (grown by the sweeps); `bound`: the order and pruning bound (None:
    the neighbourhood's order, nothing pruned)."""
    memo = Optimised() if memo is None else memo
    for sweep in range(1, rounds + 1):
        if best is None:
            return
        base = best.to_design()
        around = neighbours(base)[:MAX_LOCAL_NEIGHBOURS]  # the bound the mission's work limit counts
        todo = by_bound(around, best, bound)
        budget = index + len(todo)
        leader: DesignRecord | None = None  # the sweep's best neighbour, if one beats `best`
        for position, (b, name, child) in enumerate(todo):
            if should_stop is not None and should_stop():
                return
            kept = leader or best
            if b <= rank(kept):
                memo.pruned += len(todo) - position
                break  # its bound, and every later one (sorted), cannot beat the best so far
            if memo.settles(child.design.topology_hash(), kept):
                memo.skipped += 1
                continue
            proposal = Proposal(child.design, name, dict(base.theta), child.origin)
            ev = evaluate_topology(
                child.design, task, kept, index=index, budget=budget,
                explanation=f"{child.design.explain()} (local search {sweep}: {name} of the cell's best)",
                starts=lambda prob, p=proposal: start_thetas(prob, task, p, LOCAL_STARTS), max_iter=max_iter,
                should_stop=should_stop)
            index += 1
            leader = ev.new_best or leader
            memo.add(ev.record)
            yield ev.record
            if ev.cancelled:
                return
        if leader is None:
            return  # no neighbour beats the best: a local optimum of the edits
        best = leader
