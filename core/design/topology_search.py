"""Topology search (paper §IV-B, §V-C; docs/model.md §Random search).

`search.strategy` picks where topologies come from: "random" (the paper's: every one a
draw of the grammar's seeded sampler) or "evolve" (`core.design.evolve`: edits of the best
topologies so far through the grammar's rules, with random draws for exploration). Each
new one (by canonical hash) gets its continuous parameters from SLSQP
(core.design.evaluation.evaluate_topology); the best feasible design by sortie rate is kept.
A topology whose run the stall rule ended, with a result within POLISH_MARGIN of the
best so far, is polished (`core.design.continuous.polish`: SLSQP again without the
stall rule) before the comparison, so the leaders are converged fully, the rest cheaply.
The search is a generator yielding one `TopologyRecord` per evaluated topology;
a record carries the design's record (core.design.records.DesignRecord) when it is a new best.

Seeds: the generator of a (mass limit, depth) search is seeded by
SeedSequence([mission seed, mass limit in g, depth in mm]), so the same mission and
seed give the same topologies, in the same order, for every library entry.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from core import validate
from core.catalog import Catalog, load_catalog
from core.constants import MAX_DEPTH_M
from core.design.continuous import POLISH_MARGIN
from core.design.evaluation import evaluate_topology
from core.design.evolve import STRATEGIES, proposer, start_thetas
from core.design.lightest import lightest_vehicle
from core.design.records import DesignRecord, TopologyRecord
from core.design.slsqp import OptimizeResult
from core.design.topology_problem import DesignTask
from core.design.topology_shape import ShapeCache
from core.errors import InfeasibleError, InputError
from core.mission.spec import DEFAULT_STRATEGY
from core.physics import PAPER, Physics

MAX_DRAWS_PER_TOPOLOGY = 50  # duplicate draws allowed per budgeted topology before giving up


def search_seed(mission_seed: int, mass_limit_kg: float, depth_m: float) -> np.random.SeedSequence:
    """The per-(mass, depth) seed derived from the mission seed."""
    return np.random.SeedSequence([int(mission_seed), int(round(mass_limit_kg * 1e3)), int(round(depth_m * 1e3))])


CONFIRM_FRACTION = 0.5  # limits from this fraction of the one-start lightest vehicle up are checked again
CONFIRM_STARTS = 4


def impossible_reason(mass_limit_kg: float, depth_m: float, catalog: Catalog, rho: float,
                      physics: Physics = PAPER) -> str | None:
    """Why no topology can meet the mass limit at this depth, or None. SLSQP's default start can
    stop above the lightest vehicle (engineering, 1000 m: a 30.4 kg hull where restarts reach 25.0),
    so a limit within CONFIRM_FRACTION of that answer is checked again with CONFIRM_STARTS seeded
    starts before the cell is declared impossible."""
    lv = lightest_vehicle(depth_m, catalog=catalog, rho=rho, physics=physics)
    if mass_limit_kg >= lv.mass_kg:
        return None
    if mass_limit_kg >= CONFIRM_FRACTION * lv.mass_kg:
        lv = lightest_vehicle(depth_m, catalog=catalog, rho=rho, physics=physics, starts=CONFIRM_STARTS)
        if mass_limit_kg >= lv.mass_kg:
            return None
    if mass_limit_kg < lv.hull_mass_kg:
        return (f"a {mass_limit_kg:g} kg vehicle cannot carry a {depth_m:g} m hull: "
                f"the lightest feasible hull alone weighs {lv.hull_mass_kg:.3g} kg")
    return (f"a {mass_limit_kg:g} kg vehicle cannot carry a {depth_m:g} m hull: the lightest feasible hull "
            f"alone weighs {lv.hull_mass_kg:.3g} kg and the lightest complete vehicle {lv.mass_kg:.3g} kg")


def search(
    mission: Any,
    mass_limit_kg: float,
    depth_m: float,
    *,
    topologies: int | None = None,
    seed: int | None = None,
    slsqp_max_iter: int | None = None,
    wall_time_s: float | None = None,
    should_stop: Callable[[], bool] | None = None,
    catalog: Catalog | None = None,
    physics: Physics | None = None,
    evaluator: str = "native",
    strategy: str | None = None,
    shapes: ShapeCache | None = None,
) -> Iterator[TopologyRecord]:
    """Yield one record per evaluated topology; stop at the budget, the wall time or `should_stop()`.
    `evaluator`: "native" (default) or "torch" (the reference model; core.design.topology_problem.DesignTask).
    `strategy`: "random" or "evolve" (default: the mission's `search.strategy`, else DEFAULT_STRATEGY).
    `shapes`: topology shapes shared with other searches (core.design.topology_shape)."""
    mass_limit_kg = validate.positive("mass_limit_kg", mass_limit_kg, 1e6, unit="kg")
    depth_m = validate.positive("depth_m", depth_m, MAX_DEPTH_M, unit="m")
    budget_cfg = getattr(mission, "search", None)
    budget = validate.integer("topologies", topologies if topologies is not None else budget_cfg.topologies, 1)
    base_seed = validate.integer("seed", seed if seed is not None else budget_cfg.seed, 0)
    max_iter = validate.integer("slsqp_max_iter",
                                slsqp_max_iter if slsqp_max_iter is not None else budget_cfg.slsqp_max_iter, 1)
    if wall_time_s is None and budget_cfg is not None:
        wall_time_s = getattr(budget_cfg, "wall_time_s", None)
    if wall_time_s is not None:
        wall_time_s = validate.positive("wall_time_s", wall_time_s, unit="s")
    if strategy is None:
        strategy = getattr(budget_cfg, "strategy", DEFAULT_STRATEGY)
    if strategy not in STRATEGIES:
        raise InputError("search.strategy", f"must be one of {' | '.join(STRATEGIES)}, got {strategy!r}")
    cat = catalog if catalog is not None else load_catalog()
    task = DesignTask.from_mission(mission, mass_limit_kg, depth_m, catalog=cat, physics=physics, evaluator=evaluator,
                                   shapes=shapes)
    return _search(task, budget, base_seed, max_iter, wall_time_s, should_stop, strategy)


def _search(task: DesignTask, budget: int, base_seed: int, max_iter: int, wall_time_s: float | None,
            should_stop: Callable[[], bool] | None, strategy: str = "random") -> Iterator[TopologyRecord]:
    t_start = time.perf_counter()
    reason = impossible_reason(task.mass_limit_kg, task.depth_m, task.catalog, task.constants.rho, task.physics)
    if reason is not None:
        yield TopologyRecord(index=0, budget=budget, topology_hash="", explanation="(none)", feasible=False,
                             reason=reason, wall_s=time.perf_counter() - t_start)
        return
    rng = np.random.default_rng(search_seed(base_seed, task.mass_limit_kg, task.depth_m))
    source = proposer(strategy, rng, task.catalog, budget)
    seen: set[str] = set()
    best: DesignRecord | None = None
    best_obj = math.inf  # the least eq. (14) objective so far: which stalled runs are polished
    index = draws = 0

    def out_of_time() -> bool:
        return wall_time_s is not None and time.perf_counter() - t_start >= wall_time_s

    def time_left() -> float | None:
        return None if wall_time_s is None else max(wall_time_s - (time.perf_counter() - t_start), 1e-3)

    def stop_now() -> bool:
        return (should_stop is not None and should_stop()) or out_of_time()

    def leading(res: OptimizeResult) -> bool:  # a stalled run within POLISH_MARGIN of the best objective
        near = res.fun is not None and res.fun < best_obj + POLISH_MARGIN * abs(best_obj)
        return res.success and res.stalled and near

    while index < budget and draws < MAX_DRAWS_PER_TOPOLOGY * budget:
        if stop_now():
            return
        draws += 1
        proposal = source.propose(index)
        h = proposal.design.topology_hash()
        if h in seen:
            continue
        seen.add(h)
        ev = evaluate_topology(proposal.design, task, best, index=index, budget=budget,
                               explanation=proposal.design.explain(),
                               starts=lambda prob, p=proposal: start_thetas(prob, task, p),  # a child may get two
                               max_iter=max_iter, should_stop=stop_now, time_left=time_left, polish=leading)
        index += 1
        if ev.result is None:
            yield ev.record
            continue
        res = ev.result
        source.observe(proposal, ev.record.index, res.success, res.fun, res.theta)
        if res.success and res.fun is not None:
            best_obj = min(best_obj, res.fun)
        best = ev.new_best or best
        yield ev.record.model_copy(update={"feasible_design": ev.feasible_design})
        if ev.cancelled:
            return


def best_design(mission: Any, mass_limit_kg: float, depth_m: float, **kwargs: Any) -> DesignRecord:
    """Run the search to the end; the best feasible design's record, or InfeasibleError saying why."""
    best, records = None, []
    for rec in search(mission, mass_limit_kg, depth_m, **kwargs):
        records.append(rec)
        if rec.design is not None:
            best = rec.design
    if best is None:
        raise InfeasibleError(no_design_reason(records, mass_limit_kg, depth_m))
    return best


def no_design_reason(records: list[TopologyRecord], mass_limit_kg: float, depth_m: float) -> str:
    if len(records) == 1 and not records[0].topology_hash and records[0].reason:
        return records[0].reason
    if not records:
        return f"no topology was evaluated for {mass_limit_kg:g} kg at {depth_m:g} m (stopped before the first)"
    reasons = "; ".join(sorted({(r.reason or "infeasible") for r in records})[:3])
    return (f"none of the {len(records)} topologies tried is feasible for {mass_limit_kg:g} kg at "
            f"{depth_m:g} m: {reasons}")
