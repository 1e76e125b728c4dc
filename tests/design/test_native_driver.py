"""The SLSQP loop in C++ (core.design.slsqp.minimize_native, core/sim/native/slsqp_driver.hpp)
against the Python reference driver (core.design.slsqp.minimize): on the same evaluation and
the same NLopt build the two must stop at the same point, with the same counts, status and
reason, through the whole of optimize_topology (stall rule, nudged restarts, projection and
the re-check)."""
from __future__ import annotations

import dataclasses

import nlopt
import numpy as np
import pytest

from core.design.continuous import optimize_topology
from core.design.initial import initial_theta
from core.design.slsqp import Evaluation, minimize, minimize_native, nlopt_library
from core.design.topology_problem import DesignTask, TopologyProblem
from core.grammar import sample_design
from core.physics import physics_preset
from core.sim import _native

TOPOLOGIES = 50


def _same(a, b) -> None:
    """Two OptimizeResults of one topology agree: the same point, counts, status and reason."""
    assert a.status == b.status and a.message == b.message
    assert a.reason == b.reason
    assert (a.nit, a.nfev) == (b.nit, b.nfev)
    assert a.success == b.success
    np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-12)
    if a.fun is None or b.fun is None:
        assert a.fun is b.fun
    else:
        assert a.fun == pytest.approx(b.fun, rel=1e-9, abs=1e-12)


def _tasks(catalog, preset: str, mass: float = 500.0, depth: float = 600.0) -> tuple[DesignTask, DesignTask]:
    native = DesignTask(mass, depth, catalog=catalog, physics=physics_preset(preset))
    return native, dataclasses.replace(native, driver="python")


@pytest.mark.parametrize("preset", ["paper", "engineering"])
def test_both_drivers_give_the_same_design_on_50_topologies(catalog, preset):
    native, python = _tasks(catalog, preset)
    stalled = feasible = 0
    for seed in range(TOPOLOGIES):
        design = sample_design(seed, catalog=catalog)
        a = optimize_topology(design, native)
        b = optimize_topology(design, python)
        _same(a, b)
        stalled += a.stalled
        feasible += a.success
    # the comparison covers the stall rule and feasible designs, not only failures
    assert stalled >= 5 and feasible >= TOPOLOGIES // 2


@pytest.mark.parametrize("preset", ["paper", "engineering"])
def test_same_design_without_the_stall_rule_and_with_a_short_budget(catalog, preset):
    """Polish's setting (stall off), a budget that ends runs at maxeval, and a light, shallow cell."""
    native, python = _tasks(catalog, preset, mass=150.0, depth=100.0)
    for seed in range(10):
        design = sample_design(seed, catalog=catalog)
        _same(optimize_topology(design, native, stall=False), optimize_topology(design, python, stall=False))
        short_a = optimize_topology(design, native, max_iter=7)
        short_b = optimize_topology(design, python, max_iter=7)
        _same(short_a, short_b)
        assert short_a.nfev <= 7 + 8  # the budget, plus the projection's and re-check's calls


def _problem(catalog, seed: int = 3) -> tuple[TopologyProblem, np.ndarray]:
    task = DesignTask(500.0, 600.0, catalog=catalog, physics=physics_preset("paper"))
    prob = TopologyProblem(sample_design(seed, catalog=catalog), task)
    return prob, prob.to_x(initial_theta(prob, power=task.physics.propulsion.power))


def _both(prob: TopologyProblem, x0: np.ndarray, lower: np.ndarray, upper: np.ndarray, **rules):
    py = minimize(prob.evaluate, x0, lower, upper, prob.eq_tol, prob.ineq_tol, **rules)
    cc = minimize_native(prob.native, x0, lower, upper, prob.eq_tol, prob.ineq_tol, prob.names, **rules)
    return py, cc


def test_a_cancel_stops_both_drivers_at_the_same_evaluation(catalog):
    prob, x0 = _problem(catalog)
    lo, hi = np.zeros(x0.size), np.ones(x0.size)

    def after(k: int):
        calls = [0]

        def should_stop() -> bool:
            calls[0] += 1
            return calls[0] > k

        return should_stop

    py = minimize(prob.evaluate, x0, lo, hi, prob.eq_tol, prob.ineq_tol, should_stop=after(9), stall_iters=12)
    cc = minimize_native(prob.native, x0, lo, hi, prob.eq_tol, prob.ineq_tol, prob.names, should_stop=after(9),
                         stall_iters=12)
    assert py.reason == cc.reason == "cancelled"
    assert py.nfev == cc.nfev == 9
    np.testing.assert_array_equal(py.x, cc.x)


def test_an_evaluation_error_is_recorded_by_name_like_the_reference(catalog):
    """Bounds below x = 0 let SLSQP reach θ ≤ 0 for a length: the model refuses it."""
    prob, x0 = _problem(catalog)
    lo, hi = np.full(x0.size, -50.0), np.full(x0.size, 50.0)
    py, cc = _both(prob, x0, lo, hi, stall_iters=12)
    assert py.reason is not None and py.reason.startswith("error in evaluation: InputError: ")
    assert cc.reason == py.reason
    assert (cc.nfev, cc.nit, cc.status) == (py.nfev, py.nit, py.status)
    np.testing.assert_array_equal(py.x, cc.x)


def test_the_c_loop_runs_the_nlopt_build_of_the_python_module():
    lib = nlopt_library()
    assert lib.path == nlopt._nlopt.__file__
    assert lib.version == f"{nlopt.version_major()}.{nlopt.version_minor()}.{nlopt.version_bugfix()}"
    with pytest.raises(ValueError, match="^path: cannot load NLopt"):
        _native.Nlopt("/nonexistent/libnlopt.so")


def test_bad_options_and_shapes_name_the_field(catalog):
    prob, x0 = _problem(catalog)
    with pytest.raises(ValueError, match=r"SlsqpOptions\.max_eval: must be >= 1"):
        _native.SlsqpOptions(nlopt.LD_SLSQP, 0, 1e-4, 1e-6)
    with pytest.raises(ValueError, match=r"SlsqpOptions\.stall_iters"):
        _native.SlsqpOptions(nlopt.LD_SLSQP, 10, 1e-4, 1e-6, None, 0)
    lo, hi = np.zeros(x0.size), np.ones(x0.size)
    with pytest.raises(ValueError, match="eq_tol, ineq_tol: must have"):
        minimize_native(prob.native, x0, lo, hi, prob.eq_tol[:-1], prob.ineq_tol, prob.names)
    with pytest.raises(ValueError, match="^names: must name"):
        minimize_native(prob.native, x0, lo, hi, prob.eq_tol, prob.ineq_tol, prob.names[:-1])
    with pytest.raises(ValueError, match=r"^x: must be a float array of shape"):
        minimize_native(prob.native, x0[:-1], lo, hi, prob.eq_tol, prob.ineq_tol, prob.names)


def test_the_driver_fills_nlopt_from_one_evaluation_per_point(catalog):
    """The C++ loop evaluates as often as the reference, checked against an independent count
    of the reference's calls."""
    prob, x0 = _problem(catalog, seed=8)
    calls: list[tuple[bytes, bool]] = []

    def counted(x: np.ndarray, grad: bool) -> Evaluation:
        calls.append((x.tobytes(), grad))
        return prob.evaluate(x, grad)

    lo, hi = np.zeros(x0.size), np.ones(x0.size)
    py = minimize(counted, x0, lo, hi, prob.eq_tol, prob.ineq_tol, stall_iters=12)
    cc = minimize_native(prob.native, x0, lo, hi, prob.eq_tol, prob.ineq_tol, prob.names, stall_iters=12)
    assert cc.nit == py.nit == sum(g for _, g in calls)  # the re-check asks for no gradients
    assert cc.nfev == py.nfev
    assert py.nfev < len(calls) <= py.nfev + 5  # + the re-check of at most 5 kept points
