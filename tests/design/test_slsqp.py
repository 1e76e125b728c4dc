"""The guarded SLSQP driver on small problems with known optima."""
from __future__ import annotations

import numpy as np
import pytest

from core.design.slsqp import Evaluation, minimize


def _quadratic(calls: list | None = None, nan_when=None, raise_when=None):
    """min |x|² s.t. x0 + 2 x1 + 3 x2 = 6, 1 − x0 ≤ 0."""
    a = np.array([1.0, 2.0, 3.0])

    def evaluate(x: np.ndarray, grad: bool) -> Evaluation:
        if calls is not None:
            calls.append((x.tobytes(), grad))
        if raise_when is not None and raise_when(x):
            raise RuntimeError("boom")
        f = float(x @ x)
        if nan_when is not None and nan_when(x):
            f = float("nan")
        eq = np.array([a @ x - 6.0])
        ineq = np.array([1.0 - x[0]])
        if not grad:
            return Evaluation(f, eq, ineq)
        return Evaluation(f, eq, ineq, 2 * x, a[None, :], np.array([[-1.0, 0.0, 0.0]]))

    return evaluate


LO, HI = -np.full(3, 5.0), np.full(3, 5.0)
TOL = np.array([1e-9])


def test_known_optimum_with_active_inequality():
    # KKT by hand: x0 = 1 (active), then min x1² + x2² on 2 x1 + 3 x2 = 5 → 5/13·(2, 3).
    res = minimize(_quadratic(), np.array([3.0, -2.0, 0.5]), LO, HI, TOL, TOL, max_iter=200)
    assert res.feasible and res.nlopt_code > 0 and res.reason is None
    np.testing.assert_allclose(res.x, [1.0, 10 / 13, 15 / 13], atol=1e-6)
    assert res.f == pytest.approx(1 + 325 / 169, abs=1e-6)


def test_each_point_evaluated_once_with_gradient_when_asked():
    calls: list = []
    res = minimize(_quadratic(calls), np.array([3.0, -2.0, 0.5]), LO, HI, TOL, TOL)
    during = calls[: res.evaluations]  # after these come the driver's own checks
    assert len(set(during)) == len(during)  # no point evaluated twice the same way
    grad_keys = [k for k, g in during if g]
    assert len(grad_keys) == res.gradient_evaluations >= 2
    assert res.feasible


def test_infeasible_problem_is_reported_not_claimed():
    def evaluate(x, grad):  # x0 = 1 and x0 = 3 at once
        eq = np.array([x[0] - 1.0, x[0] - 3.0])
        ineq = np.zeros(0)
        if not grad:
            return Evaluation(float(x @ x), eq, ineq)
        return Evaluation(float(x @ x), eq, ineq, 2 * x,
                          np.array([[1.0, 0, 0], [1.0, 0, 0]]), np.zeros((0, 3)))

    res = minimize(evaluate, np.zeros(3), LO, HI, np.full(2, 1e-9), np.zeros(0), max_iter=100)
    assert not res.feasible
    # |x0 − 1| and |x0 − 3| cannot both be below 1: the driver reports at least that.
    assert 1.0 - 1e-6 <= res.max_violation < 3.0


def test_nan_stops_the_run_and_is_recorded():
    res = minimize(_quadratic(nan_when=lambda x: x[0] < 2.0), np.array([3.0, -2.0, 0.5]),
                   LO, HI, TOL, TOL, max_iter=200)
    assert res.reason == "non-finite value or gradient"
    assert res.nlopt_code == -5  # forced stop


def test_exception_in_evaluation_is_recorded():
    res = minimize(_quadratic(raise_when=lambda x: x[0] < 2.0), np.array([3.0, -2.0, 0.5]),
                   LO, HI, TOL, TOL, max_iter=200)
    assert res.reason is not None and "RuntimeError: boom" in res.reason
    assert not res.feasible or res.x[0] >= 2.0


def test_should_stop_cancels_promptly():
    calls: list = []
    res = minimize(_quadratic(calls), np.array([3.0, -2.0, 0.5]), LO, HI, TOL, TOL,
                   should_stop=lambda: len(calls) >= 2)
    assert res.reason == "cancelled"
    assert res.evaluations == 2


def test_a_hopeless_problem_stalls_instead_of_using_the_whole_budget():
    """x0² + x1² + 1 = 0 has no solution (the violation is at least 1): with the stall rule the
    run stops once 3 × stall_iters gradient evaluations bring the violation no lower."""
    def evaluate(x, grad):
        eq = np.array([x[0] ** 2 + x[1] ** 2 + 1.0])
        f = float(np.sin(3 * x[2]) + 0.1 * x @ x)
        if not grad:
            return Evaluation(f, eq, np.zeros(0))
        df = 0.2 * x + np.array([0.0, 0.0, 3 * np.cos(3 * x[2])])
        return Evaluation(f, eq, np.zeros(0), df, np.array([[2 * x[0], 2 * x[1], 0.0]]), np.zeros((0, 3)))

    x0 = np.array([2.0, 1.0, 0.3])
    free = minimize(evaluate, x0, LO, HI, np.full(1, 1e-9), np.zeros(0), max_iter=400)
    res = minimize(evaluate, x0, LO, HI, np.full(1, 1e-9), np.zeros(0), max_iter=400, stall_iters=4)
    assert not res.feasible and res.nlopt_message == "stalled (infeasible)"
    assert res.gradient_evaluations < free.gradient_evaluations
    assert res.max_violation == pytest.approx(free.max_violation, rel=0.05)  # nothing much was missed
    assert res.max_violation >= 1.0 - 1e-6
