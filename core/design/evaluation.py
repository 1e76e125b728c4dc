"""One step of every design loop: optimise one topology for one cell and say whether it
beats the best so far (the search, core.design.topology_search; the refine step's warm
starts, core.design.dominance; and the local search, core.design.local).

`evaluate_topology` runs SLSQP (core.design.continuous.optimize_topology) from each of the
topology's starts and keeps the better run, polishes it when the caller asks, and turns the
outcome into a `TopologyRecord`. A topology whose model raises one of EVALUATION_ERRORS gets a
failed record and the loop goes on. Designs are ranked by one key everywhere, `rank`: the
sortie rate a_sortie / t_sortie (eq. 14's rate without its penalty, the rate the fleet uses).
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from core.design.continuous import keep_better, optimize_topology, with_metrics
from core.design.records import DesignRecord, TopologyRecord, design_record, sortie_rate
from core.design.slsqp import OptimizeResult
from core.design.topology_problem import DesignTask, TopologyProblem
from core.errors import AuvfleetError
from core.grammar import Design

EVALUATION_ERRORS = (AuvfleetError, ValueError, ArithmeticError, RuntimeError)


def rank(design: DesignRecord | None) -> float:
    """The ranking key of a design: its sortie rate (higher is better; −inf without a design)."""
    rate = sortie_rate(design)
    return -math.inf if rate is None else rate


@dataclass(frozen=True)
class Evaluated:
    """One evaluated topology: its record, SLSQP's result (None if the model raised) and the
    design's record when feasible."""

    record: TopologyRecord
    result: OptimizeResult | None
    feasible_design: DesignRecord | None

    @property
    def new_best(self) -> DesignRecord | None:
        return self.record.design

    @property
    def cancelled(self) -> bool:
        return self.result is not None and self.result.reason == "cancelled"


def evaluate_topology(
    design: Design,
    task: DesignTask,
    best: DesignRecord | None,
    *,
    index: int,
    budget: int,
    explanation: str,
    starts: Callable[[TopologyProblem], Iterable[dict[str, float]]],
    max_iter: int = 1000,
    should_stop: Callable[[], bool] | None = None,
    time_left: Callable[[], float | None] = lambda: None,
    polish: Callable[[OptimizeResult], bool] | None = None,
) -> Evaluated:
    """SLSQP on `design` for `task`'s cell from each of `starts(problem)` (stopping after a
    cancelled run), then `continuous.polish` if `polish(result)`; the record says whether the
    design beats `best` by `rank`."""
    from core.design.continuous import polish as polish_run

    t0 = time.perf_counter()
    common = dict(index=index, budget=budget, topology_hash=design.topology_hash(), explanation=explanation)
    best_rate = sortie_rate(best)
    try:
        prob = TopologyProblem(design, task)
        res: OptimizeResult | None = None
        for theta0 in starts(prob):
            run = optimize_topology(design, task, max_iter=max_iter, should_stop=should_stop, problem=prob,
                                    max_time_s=time_left(), theta0=theta0, metrics=False)
            res = run if res is None else keep_better(res, run)
            if run.reason == "cancelled":
                break
        assert res is not None, "a topology needs at least one start"
        if polish is not None and polish(res):
            res = polish_run(design, task, res, max_iter=max_iter, should_stop=should_stop, problem=prob,
                             max_time_s=time_left(), metrics=False)
        res = with_metrics(prob, res)  # once, for the run kept
        feasible = design_record(design, res, task) if res.success else None
    except EVALUATION_ERRORS as exc:
        survey = None if best is None else best.candidate.survey_rate_m2s
        failed = TopologyRecord.failed(exc, t0, **common, best_survey_rate_m2s=survey, best_sortie_rate_m2s=best_rate)
        return Evaluated(failed, None, None)
    new_best = feasible if feasible is not None and rank(feasible) > rank(best) else None
    kept = new_best or best
    record = TopologyRecord.evaluated(
        res, **common, design=new_best, wall_s=time.perf_counter() - t0,
        best_survey_rate_m2s=None if kept is None else kept.candidate.survey_rate_m2s,
        best_sortie_rate_m2s=sortie_rate(kept))
    return Evaluated(record, res, feasible)
