"""A guarded NLopt LD_SLSQP driver (docs/model.md §Optimiser).

The problem is given as one function that evaluates, at a point x, the
objective, the equality and the inequality constraints (≤ 0), and optionally
their gradients. The driver

- evaluates each x once (values and gradients cached by the bytes of x;
  line-search trials come with an empty `grad` and skip the gradient),
- fills NLopt's `grad` arrays in place,
- stops the run (`force_stop`) on a non-finite value or gradient, on an
  exception inside the problem, or when `should_stop()` says so, and records why,
- re-checks feasibility itself after NLopt returns (a positive result code is not
  proof) and keeps the best feasible point it has seen.

`minimize` is the reference, in Python around any `evaluate`. `minimize_native` runs the
same rules with the whole loop in C++ (core/sim/native/slsqp_driver.hpp) around the
native design evaluation, on the same NLopt library (`nlopt_library`), so both stop at the
same point (tests/design/test_native_driver.py).
"""
from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import nlopt
import numpy as np


@dataclass(frozen=True)
class Evaluation:
    """Values (and, if asked for, gradients) of a problem at one point."""

    f: float
    eq: np.ndarray  # [m_eq], wanted == 0
    ineq: np.ndarray  # [m_in], wanted <= 0
    df: np.ndarray | None = None  # [n]
    deq: np.ndarray | None = None  # [m_eq, n]
    dineq: np.ndarray | None = None  # [m_in, n]

    def finite(self) -> bool:
        """Every value (and gradient, if present) is finite."""
        isfinite = np.isfinite  # one ufunc call per array, the methods' .all() (np.all is slower)
        if not (math.isfinite(self.f) and isfinite(self.eq).all() and isfinite(self.ineq).all()):
            return False
        if self.df is None:
            return True
        return bool(isfinite(self.df).all() and isfinite(self.deq).all() and isfinite(self.dineq).all())


EvaluateFn = Callable[[np.ndarray, bool], Evaluation]


# OptimizeResult.status: NLopt's result code (nlopt.SUCCESS ... nlopt.FORCED_STOP), or the
# driver's own stop by its stall rule (NLopt then returned FORCED_STOP).
STALLED_CONVERGED = 7
STALLED_INFEASIBLE = 8
_STALLED = {"converged": STALLED_CONVERGED, "infeasible": STALLED_INFEASIBLE}


@dataclass(frozen=True)
class OptimizeResult:
    """One optimisation, in scipy.optimize.OptimizeResult's vocabulary.

    From `minimize`, `x` and `fun` are in the problem's scaled units; from
    core.design.continuous.optimize_topology, `fun` is eq. (14) in m²/s at the re-checked θ
    and `theta`, `metrics` and `eval_s` are filled."""

    x: np.ndarray
    fun: float  # nan (minimize) or None (optimize_topology) when no point could be verified
    success: bool  # x is feasible, re-checked from scratch
    status: int  # NLopt's result code, or STALLED_CONVERGED / STALLED_INFEASIBLE
    message: str
    nit: int  # evaluations with gradients (≈ SLSQP iterations)
    nfev: int  # distinct points evaluated
    maxcv: float  # max(|eq| − tol_eq, ineq − tol_in, 0) at x, scaled units
    wall_s: float
    reason: str | None = None  # why the run stopped early or failed, if it did
    theta: dict[str, float] = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)
    eval_s: float = 0.0  # time inside the model (forward + backward)

    @property
    def stalled(self) -> bool:
        """The driver's stall rule ended the run with a feasible best (see continuous.polish)."""
        return self.status == STALLED_CONVERGED

    @property
    def nlopt_code(self) -> int:
        """NLopt's own result code (a stall is NLopt's FORCED_STOP)."""
        return nlopt.FORCED_STOP if self.status in _STALLED.values() else self.status


STALL_PENALTY = 10.0  # merit = f + 10 · violation (scaled units) for the stall rule
INFEASIBLE_STALL_FACTOR = 3  # no near-feasible point and 3 × stall_iters without a 1 % lower violation
INFEASIBLE_RTOL = 0.01

_MESSAGES = {
    nlopt.SUCCESS: "success",
    nlopt.STOPVAL_REACHED: "stopval reached",
    nlopt.FTOL_REACHED: "ftol reached",
    nlopt.XTOL_REACHED: "xtol reached",
    nlopt.MAXEVAL_REACHED: "maxeval reached",
    nlopt.MAXTIME_REACHED: "maxtime reached",
    nlopt.FAILURE: "generic failure",
    nlopt.INVALID_ARGS: "invalid arguments",
    nlopt.OUT_OF_MEMORY: "out of memory",
    nlopt.ROUNDOFF_LIMITED: "roundoff limited",
    nlopt.FORCED_STOP: "forced stop",
}


def violation(ev: Evaluation, eq_tol: np.ndarray, ineq_tol: np.ndarray) -> float:
    """Largest amount by which a constraint misses its tolerance (0 if feasible)."""
    worst = 0.0
    if ev.eq.size:
        worst = max(worst, float((np.abs(ev.eq) - eq_tol).max()))
    if ev.ineq.size:
        worst = max(worst, float((ev.ineq - ineq_tol).max()))
    return worst


class _Run:
    """One `minimize` run's state and NLopt callbacks (cheap: NLopt calls them several
    times per point). The last Evaluation is kept by the bytes of x, so the objective and
    constraint callbacks at one x share it; a line-search point (no gradient asked for) is
    evaluated again, with gradients, only if NLopt later asks for them there."""

    def __init__(self, opt: nlopt.opt, evaluate: EvaluateFn, eq_tol: np.ndarray, ineq_tol: np.ndarray,
                 should_stop: Callable[[], bool] | None, stall_iters: int | None, stall_rtol: float,
                 stall_violation: float):
        self.opt, self.evaluate, self.should_stop = opt, evaluate, should_stop
        self.eq_tol, self.ineq_tol = eq_tol, ineq_tol
        self.stall_iters, self.stall_rtol, self.stall_violation = stall_iters, stall_rtol, stall_violation
        self.key: bytes | None = None
        self.ev: Evaluation | None = None
        self.n_eval = self.n_grad = 0
        self.reason: str | None = None
        self.stalled: str | bool = False
        self.best_x: np.ndarray | None = None  # best feasible point
        self.best_f = np.inf
        self.best_viol = np.inf  # smallest violation seen, at best_any_x
        self.best_any_x: np.ndarray | None = None
        self.last_x: np.ndarray | None = None  # last point evaluated with gradients
        self.best_merit = np.inf
        self.best_merit_x: np.ndarray | None = None
        self.since_gain = 0
        self.best_grad_viol = np.inf
        self.since_viol_gain = 0

    def kept(self) -> list[np.ndarray]:
        """The points kept during the run: best feasible, best merit, least violation, last."""
        return [x for x in (self.best_x, self.best_merit_x, self.best_any_x, self.last_x) if x is not None]

    def stop(self, reason: str) -> None:
        if self.reason is None:
            self.reason = reason
        self.opt.force_stop()

    def at(self, x: np.ndarray, need_grad: bool) -> Evaluation | None:
        """The Evaluation at x (NLopt's own buffer: copied before it is kept), or None once stopped."""
        if self.reason is not None:
            return None
        key = x.tobytes()
        ev = self.ev if self.key == key else None
        if ev is not None and (ev.df is not None or not need_grad):
            return ev
        if self.should_stop is not None and self.should_stop():
            self.stop("cancelled")
            return None
        try:
            ev = self.evaluate(x.copy(), need_grad)
        except Exception as exc:  # recorded, never raised through NLopt
            self.stop(f"error in evaluation: {type(exc).__name__}: {exc}")
            return None
        self.n_eval += 1
        if need_grad:
            self.n_grad += 1
        if not ev.finite():
            self.stop("non-finite value or gradient")
            return None
        self.key, self.ev = key, ev
        viol = violation(ev, self.eq_tol, self.ineq_tol)
        kept = None  # one copy of x for all the points kept below (none of them is modified)
        if viol <= 0.0 and ev.f < self.best_f:
            kept = x.copy()
            self.best_x, self.best_f = kept, ev.f
        if need_grad:
            if kept is None:
                kept = x.copy()
            self.last_x = kept
            if self.stall_iters is not None:
                self.progress(ev.f, viol)
        if viol < self.best_viol:
            self.best_viol, self.best_any_x = viol, kept if kept is not None else x.copy()
        return ev

    def progress(self, f: float, viol: float) -> None:
        """Count gradient evaluations since the best merit last improved (see `minimize`)."""
        stall_iters = self.stall_iters
        assert stall_iters is not None
        if not math.isfinite(self.best_merit):  # nowhere near feasible yet: is the violation falling?
            if viol < self.best_grad_viol * (1.0 - INFEASIBLE_RTOL):
                self.best_grad_viol, self.since_viol_gain = viol, 0
            else:
                self.since_viol_gain += 1
            if self.since_viol_gain >= INFEASIBLE_STALL_FACTOR * stall_iters and viol > self.stall_violation:
                self.stalled = "infeasible"
                self.opt.force_stop()
                return
        merit = f + STALL_PENALTY * viol if viol <= self.stall_violation else np.inf
        best = self.best_merit
        if merit < best - self.stall_rtol * max(abs(best), 1e-12) or not math.isfinite(best):
            self.since_gain = 0
        else:
            self.since_gain += 1
        if merit < best:
            self.best_merit, self.best_merit_x = merit, self.last_x
        if math.isfinite(self.best_merit) and self.since_gain >= stall_iters:
            self.stalled = "converged"
            self.opt.force_stop()

    # NLopt's callbacks: fill its arrays in place from the shared Evaluation.
    def objective(self, x: np.ndarray, grad: np.ndarray) -> float:
        ev = self.at(x, grad.size > 0)
        if ev is None:
            if grad.size:
                grad[:] = 0.0
            return 0.0
        if grad.size:
            grad[:] = ev.df
        return float(ev.f)

    def equalities(self, result: np.ndarray, x: np.ndarray, grad: np.ndarray) -> None:
        ev = self.at(x, grad.size > 0)
        _fill(result, grad, None if ev is None else ev.eq, None if ev is None else ev.deq)

    def inequalities(self, result: np.ndarray, x: np.ndarray, grad: np.ndarray) -> None:
        ev = self.at(x, grad.size > 0)
        _fill(result, grad, None if ev is None else ev.ineq, None if ev is None else ev.dineq)


def _fill(result: np.ndarray, grad: np.ndarray, values: np.ndarray | None, jacobian: np.ndarray | None) -> None:
    """A vector constraint's values (and Jacobian, if NLopt asks) into NLopt's arrays; zeros
    once the run is being stopped (no Evaluation)."""
    result[:] = 0.0 if values is None else values
    if grad.size:
        grad[:] = 0.0 if jacobian is None else jacobian


def minimize(
    evaluate: EvaluateFn,
    x0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    eq_tol: np.ndarray,
    ineq_tol: np.ndarray,
    *,
    max_iter: int = 1000,
    xtol_rel: float = 1e-8,
    ftol_rel: float = 1e-10,
    max_time_s: float | None = None,
    should_stop: Callable[[], bool] | None = None,
    stall_iters: int | None = None,
    stall_rtol: float = 1e-4,
    stall_violation: float = 1e-3,
) -> OptimizeResult:
    """Minimise f(x) s.t. eq(x) = 0 (± eq_tol), ineq(x) ≤ ineq_tol, lower ≤ x ≤ upper.

    `max_iter` bounds the number of objective evaluations NLopt makes. With
    `stall_iters`, the run also stops ("stalled (converged)") once `stall_iters` gradient
    evaluations in a row have not improved the best merit f + STALL_PENALTY·violation
    (over points with violation ≤ `stall_violation`) by `stall_rtol` relative.
    Near a curved equality manifold SLSQP's full step is rejected by its own merit
    function again and again (the Maratos effect) and the run crawls with a tiny
    accepted step; the caller's final projection onto the constraints is cheaper.
    While no point within `stall_violation` of feasible has been seen, the run stops
    ("stalled (infeasible)") once INFEASIBLE_STALL_FACTOR × `stall_iters` gradient
    evaluations have not lowered the smallest violation by INFEASIBLE_RTOL (relative): a
    topology that cannot carry its mission otherwise spends the whole evaluation budget.
    """
    t0 = time.perf_counter()
    x0 = np.clip(np.asarray(x0, dtype=float), lower, upper)
    eq_tol = np.asarray(eq_tol, dtype=float)
    ineq_tol = np.asarray(ineq_tol, dtype=float)
    opt = nlopt.opt(nlopt.LD_SLSQP, x0.size)
    run = _Run(opt, evaluate, eq_tol, ineq_tol, should_stop, stall_iters, stall_rtol, stall_violation)
    _configure(opt, run, lower, upper, max_iter=max_iter, xtol_rel=xtol_rel, ftol_rel=ftol_rel,
               max_time_s=max_time_s)
    x_out, code = _optimize(opt, run, x0)

    # Verify the returned point ourselves; fall back on the best feasible point seen.
    best = _best_verified(evaluate, [x_out, *run.kept()], lower, upper, eq_tol, ineq_tol, stall_violation)
    if best is None:
        x_fin = run.best_any_x if run.best_any_x is not None else x0
        viol, f_val = float(run.best_viol), float("nan")
    else:
        viol, f_val, x_fin = best
    return OptimizeResult(
        x=np.asarray(x_fin, dtype=float),
        fun=float(f_val),
        success=bool(viol <= 0.0 and np.isfinite(f_val)),
        status=_STALLED[run.stalled] if run.stalled else code,
        message=f"stalled ({run.stalled})" if run.stalled else _MESSAGES.get(code, str(code)),
        nit=int(run.n_grad),
        nfev=int(run.n_eval),
        maxcv=float(max(viol, 0.0)) if np.isfinite(viol) else float("inf"),
        wall_s=time.perf_counter() - t0,
        reason=run.reason,
    )


def _configure(opt: nlopt.opt, run: _Run, lower: np.ndarray, upper: np.ndarray, *, max_iter: int,
               xtol_rel: float, ftol_rel: float, max_time_s: float | None) -> None:
    """The run's callbacks, bounds and stopping rules on NLopt's optimiser."""
    opt.set_min_objective(run.objective)
    if run.eq_tol.size:
        opt.add_equality_mconstraint(run.equalities, list(run.eq_tol))
    if run.ineq_tol.size:
        opt.add_inequality_mconstraint(run.inequalities, list(run.ineq_tol))
    opt.set_lower_bounds(list(map(float, lower)))
    opt.set_upper_bounds(list(map(float, upper)))
    opt.set_maxeval(int(max_iter))
    opt.set_xtol_rel(xtol_rel)
    opt.set_ftol_rel(ftol_rel)
    if max_time_s is not None:
        opt.set_maxtime(float(max_time_s))


def _optimize(opt: nlopt.opt, run: _Run, x0: np.ndarray) -> tuple[np.ndarray, int]:
    """NLopt from x0: the point it returns (x0 if it raised) and its result code; why it
    stopped early goes to `run.reason`."""
    x_out = x0
    try:
        x_out = np.asarray(opt.optimize(x0), dtype=float)
        code = int(opt.last_optimize_result())
    except nlopt.ForcedStop:
        code = nlopt.FORCED_STOP
    except nlopt.RoundoffLimited:
        code = nlopt.ROUNDOFF_LIMITED
        run.reason = run.reason or "roundoff limited"
    except Exception as exc:  # SystemError from callbacks, RuntimeError = FAILURE, ...
        code = int(opt.last_optimize_result())
        run.reason = run.reason or f"NLopt {type(exc).__name__}: {exc}"
    if code == nlopt.FORCED_STOP and run.reason is None and not run.stalled:
        run.reason = "forced stop"
    return x_out, code


def _rank(viol: float, f: float, stall_violation: float) -> tuple[int, float]:
    """Feasible points by f, then near-feasible ones by the stall merit, then the rest by violation."""
    if viol <= 0.0:
        return (0, f)
    return (1, f + STALL_PENALTY * viol) if viol <= stall_violation else (2, viol)


def _best_verified(evaluate: EvaluateFn, points: list[np.ndarray], lower: np.ndarray, upper: np.ndarray,
                   eq_tol: np.ndarray, ineq_tol: np.ndarray,
                   stall_violation: float) -> tuple[float, float, np.ndarray] | None:
    """(violation, f, x) of the best of `points` (clipped to the bounds), each evaluated afresh
    once; None if none of them evaluates to finite values."""
    best: tuple[float, float, np.ndarray] | None = None
    checked: set[bytes] = set()
    for x in points:
        x = np.clip(x, lower, upper)
        if x.tobytes() in checked:  # these often coincide; each point is re-checked once
            continue
        checked.add(x.tobytes())
        try:
            ev = evaluate(x, False)
        except Exception:
            continue
        if not ev.finite():
            continue
        viol = violation(ev, eq_tol, ineq_tol)
        if best is None or _rank(viol, ev.f, stall_violation) < _rank(best[0], best[1], stall_violation):
            best = (viol, ev.f, x)
    return best


@functools.cache
def nlopt_library() -> Any:
    """NLopt's C library for the C++ loop: the very file the nlopt module loaded, so the two
    drivers run one NLopt build (loaded once per process)."""
    from core.sim import _native

    return _native.Nlopt(nlopt._nlopt.__file__)


def minimize_native(
    evaluator: Any,
    x0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    eq_tol: np.ndarray,
    ineq_tol: np.ndarray,
    names: Sequence[str],
    *,
    max_iter: int = 1000,
    xtol_rel: float = 1e-8,
    ftol_rel: float = 1e-10,
    max_time_s: float | None = None,
    should_stop: Callable[[], bool] | None = None,
    stall_iters: int | None = None,
    stall_rtol: float = 1e-4,
    stall_violation: float = 1e-3,
) -> OptimizeResult:
    """`minimize` on a `_native.DesignEvaluator` (its rows: objective, equalities, inequalities),
    the loop in C++; the same arguments, rules and result. `names` name x's entries (errors)."""
    from core.sim import _native

    t0 = time.perf_counter()
    options = _native.SlsqpOptions(nlopt.LD_SLSQP, max(int(max_iter), 1), xtol_rel, ftol_rel,
                                   None if max_time_s is None else float(max_time_s), stall_iters, stall_rtol,
                                   stall_violation)
    run = evaluator.minimize(nlopt_library(), np.asarray(x0, dtype=float), np.asarray(lower, dtype=float),
                             np.asarray(upper, dtype=float), np.asarray(eq_tol, dtype=float),
                             np.asarray(ineq_tol, dtype=float), list(names), options, should_stop)
    return OptimizeResult(x=run.x, fun=float(run.fun), success=bool(run.success), status=int(run.status),
                          message=run.message, nit=int(run.nit), nfev=int(run.nfev), maxcv=float(run.maxcv),
                          wall_s=time.perf_counter() - t0, reason=run.reason, eval_s=float(run.eval_s))
