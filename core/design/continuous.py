"""Continuous optimisation of one topology: NLopt LD_SLSQP on scaled θ (docs/model.md §Optimiser).

The problem (eq. 14 with trims, t_survey ≥ 0, m ≤ m_max and fit) is
`core.design.topology_problem.TopologyProblem`; the guarded driver is
`core.design.slsqp.minimize`. After NLopt returns, feasibility is re-checked
from scratch at the returned θ (a positive NLopt code is not proof).
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

import nlopt
import numpy as np

from core.design.initial import initial_theta
from core.design.slsqp import Evaluation, OptimizeResult, minimize, minimize_native, violation
from core.design.topology_problem import OBJECTIVE_SCALE, DesignTask, TopologyProblem
from core.grammar import Design

XTOL_REL = 1e-4
FTOL_REL = 1e-6
RESTARTS = 2  # retries from a nudged start when SLSQP's first QP is singular
NUDGE = 0.02  # scaled units; the nudge is seeded (attempt number), so runs repeat exactly
STALL_ITERS = 12  # gradient evaluations without a 1e-4 (relative) gain in merit


def optimize_topology(
    design: Design,
    task: DesignTask,
    *,
    max_iter: int = 1000,
    should_stop: Callable[[], bool] | None = None,
    theta0: dict[str, float] | None = None,
    problem: TopologyProblem | None = None,
    max_time_s: float | None = None,
    stall: bool = True,
    metrics: bool = True,
) -> OptimizeResult:
    """SLSQP on one topology from `theta0` (default: `initial_theta`); `stall=False` turns
    the driver's stall rule off (NLopt's own tolerances or `max_iter` end the run). The
    result's `fun` is eq. (14) in m²/s at the re-checked θ, `success` its feasibility;
    `metrics=False` leaves `metrics` empty (a caller that keeps one of several runs fills
    them once, with `with_metrics`)."""
    t0 = time.perf_counter()
    want_metrics = metrics
    prob = problem if problem is not None else TopologyProblem(design, task)
    th0 = theta0 if theta0 is not None else initial_theta(prob, power=task.physics.propulsion.power)
    eval_s = 0.0
    prob_evaluate, clock = prob.evaluate, time.perf_counter  # bound once: called per evaluation

    def evaluate(x: np.ndarray, need_grad: bool) -> Evaluation:
        nonlocal eval_s
        t = clock()
        try:
            return prob_evaluate(x, need_grad)
        finally:
            eval_s += clock() - t

    x0 = prob.to_x(th0)
    iterations = evaluations = 0
    bounds = (np.zeros(len(prob.names)), np.ones(len(prob.names)), prob.eq_tol, prob.ineq_tol)
    for attempt in range(RESTARTS + 1):
        rules = dict(max_iter=max(max_iter - evaluations, 1), xtol_rel=XTOL_REL, ftol_rel=FTOL_REL,
                     max_time_s=max_time_s, should_stop=should_stop, stall_iters=STALL_ITERS if stall else None)
        if prob.native is not None and task.driver == "native":  # the loop in C++
            res = minimize_native(prob.native, x0, *bounds, prob.names, **rules)
            eval_s += res.eval_s
        else:
            res = minimize(evaluate, x0, *bounds, **rules)
        iterations += res.nit
        evaluations += res.nfev
        # A singular QP subproblem at the very start (e.g. an extra thruster exactly at the CG's
        # x, so the two phases' pitch equations differ by nothing SLSQP can move): nudge x0.
        stuck = res.status == nlopt.ROUNDOFF_LIMITED and res.nit <= 2
        if not stuck or attempt == RESTARTS or evaluations >= max_iter:
            break
        x0 = np.clip(x0 + NUDGE * np.random.default_rng(attempt).standard_normal(x0.size), 0.0, 1.0)
    x = res.x
    reason = res.reason
    try:
        if reason is None and violation(prob.evaluate(x, False), prob.eq_tol, prob.ineq_tol) > 0.0:
            x = project(prob, x)
        theta = prob.to_theta(x)
        # Independent re-check at the returned θ (fresh forward, no cache).
        ev = prob.evaluate(prob.to_x(theta), False)
        finite = bool(np.all(np.isfinite(np.r_[ev.f, ev.eq, ev.ineq])))
        viol = violation(ev, prob.eq_tol, prob.ineq_tol) if finite else float("inf")
        metrics = prob.metrics(theta) if finite and want_metrics else {}
    except (ValueError, ArithmeticError, RuntimeError) as exc:  # InputError is a ValueError
        theta, finite, viol, metrics = prob.to_theta(x), False, float("inf"), {}
        reason = reason or f"error in evaluation: {type(exc).__name__}: {exc}"
        ev = None
    feasible = finite and viol <= 0.0
    if not feasible and reason is None and ev is not None:
        eq_names, in_names = prob.constraint_names()
        vals = np.r_[np.abs(ev.eq) - prob.eq_tol, ev.ineq - prob.ineq_tol]
        names = eq_names + in_names
        worst = int(np.argmax(vals))
        reason = (f"infeasible after SLSQP ({res.message}): "
                  f"worst constraint {names[worst]} misses by {vals[worst]:.3g}")
    if not feasible and reason is None:
        reason = "the model is not finite at the final point"
    return replace(
        res,
        x=x,
        fun=float(ev.f * OBJECTIVE_SCALE) if finite and ev is not None else None,
        success=feasible,
        maxcv=float(max(viol, 0.0)),
        nit=iterations,
        nfev=evaluations,
        wall_s=time.perf_counter() - t0,
        theta=theta,
        metrics=metrics,
        reason=reason,
        eval_s=eval_s,
    )


POLISH_MARGIN = 0.02  # the search polishes stalled topologies within 2 % of its best objective


def with_metrics(prob: TopologyProblem, result: OptimizeResult) -> OptimizeResult:
    """`result` with its metrics at θ (`TopologyProblem.metrics`), if it is feasible and has none."""
    if not result.success or result.metrics:
        return result
    return replace(result, metrics=prob.metrics(result.theta))


def polish(design: Design, task: DesignTask, result: OptimizeResult, *, max_iter: int = 1000,
           should_stop: Callable[[], bool] | None = None, problem: TopologyProblem | None = None,
           max_time_s: float | None = None, metrics: bool = True) -> OptimizeResult:
    """SLSQP again from a stalled run's θ with the stall rule off and a fresh quasi-Newton
    model: it recovers what the stall rule gave up (up to a few %, `bench_design --quality`)
    where it matters, on the search's leading topologies. Returns the better feasible
    result, its counts and times covering both runs."""
    again = optimize_topology(design, task, max_iter=max_iter, should_stop=should_stop, theta0=result.theta,
                              problem=problem, max_time_s=max_time_s, stall=False, metrics=metrics)
    return keep_better(result, again)


def keep_better(a: OptimizeResult, b: OptimizeResult) -> OptimizeResult:
    """The better of two SLSQP runs on one topology (feasible first, then the objective; a
    tie keeps a), with the counts and times of both."""
    b_wins = b.success and b.fun is not None and (not a.success or a.fun is None or b.fun < a.fun)
    best = b if b_wins else a
    return replace(best, nit=a.nit + b.nit, nfev=a.nfev + b.nfev, wall_s=a.wall_s + b.wall_s,
                   eval_s=a.eval_s + b.eval_s)


PROJECTION_STEPS = 4
ACTIVE = 1e-6  # an inequality this close to 0 (scaled units) is held at its value


def project(prob: TopologyProblem, x: np.ndarray) -> np.ndarray:
    """Newton projection onto the equalities and the active inequalities.

    Each step is the least-norm solution of J_A dx = −c_A over the variables not at a
    bound, then clipped to the bounds; it stops at the first feasible point. Returns
    the last point if no step gets feasible (the caller re-checks it anyway)."""
    x = np.asarray(x, dtype=float).copy()
    for _ in range(PROJECTION_STEPS):
        ev = prob.evaluate(x, True)
        if not ev.finite():
            break
        if violation(ev, prob.eq_tol, prob.ineq_tol) <= 0.0:
            return x
        active = ev.ineq > -ACTIVE
        c = np.r_[ev.eq, np.where(ev.ineq[active] > 0.0, ev.ineq[active], 0.0)]
        jac = np.vstack([ev.deq, ev.dineq[active]])
        free = (x > 1e-12) & (x < 1.0 - 1e-12)
        dx = np.zeros_like(x)
        dx[free] = np.linalg.lstsq(jac[:, free], -c, rcond=None)[0]
        x = np.clip(x + dx, 0.0, 1.0)
    return x

