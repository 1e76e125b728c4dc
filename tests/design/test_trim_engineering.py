"""check_trim under the engineering preset: an optimised design's trim in the C++ rollout with
the preset's hull wrench (friction, blunt-face pressure, thruster appendages).

The wrench balance holds (C++ = reference), but the held trim does not stay steady for 600 s:
the engineering hull wrench has no cross-flow lift (the per-triangle curves are off and the
vehicle has no fins), so nothing opposes the Munk moment and the trim is open-loop unstable
(the linearised dynamics about the Fig. 2 transit trim have λ ≈ +1.7 /s, e-folding ~0.6 s).
The paper curves' C_l supplies that lift. Until the preset gains hull lift or fins, the
600 s check is a strict xfail: it starts failing (XPASS) the day the design holds."""
from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from core.constants import G
from core.design.continuous import optimize_topology
from core.design.topology_problem import DesignTask, TopologyProblem
from core.physics import ENGINEERING
from core.sim import _native, reference
from core.sim.body import RigidBody
from core.sim.trim import check_trim


@pytest.fixture(scope="module")
def optimised(fig2, catalog):
    task = DesignTask(500.0, 600.0, catalog=catalog, physics=ENGINEERING)
    res = optimize_topology(fig2, task, max_iter=300)
    prob = TopologyProblem(fig2, task)
    with torch.no_grad():
        v = prob.vehicle(res.theta)
    # what TopologyProblem.rigid_body must return under a preset (core/design/topology_problem.py)
    body = RigidBody.from_vehicle(v, rho=task.constants.rho, g=task.g, hydro=ENGINEERING.hydro,
                                  thruster_diameters=prob.thruster_diameters)
    return prob, res, body


def _trim(prob, res, phase):
    th = res.theta
    s = np.zeros(12)
    s[6] = th[f"op.v_{phase}"]
    return s, prob.thrust_rows(th, phase)


@pytest.mark.parametrize("phase", ["transit", "survey"])
def test_engineering_trim_balances_in_the_rollout_dynamics(optimised, phase):
    prob, res, body = optimised
    assert res.feasible, res.reason
    s, thrusts = _trim(prob, res, phase)
    nudot = _native.state_derivative(s, thrusts, **body.native_args())[6:]
    ref = reference.state_derivative(body, torch.tensor(s), torch.tensor(thrusts)).numpy()[6:]
    np.testing.assert_allclose(nudot, ref, rtol=0, atol=1e-10 * float(np.abs(thrusts).max()) / body.mass)
    wrench = body.mass_matrix() @ nudot
    weight = body.mass * G
    assert np.abs(wrench[:3]).max() <= 2e-6 * weight
    assert np.abs(wrench[3:]).max() <= 2e-6 * weight * float(np.ptp(body.vertices[:, 0]))
    # the held trim keeps its speed over the first second of the RK4 rollout
    chk = check_trim(body, s[6], thrusts, horizon_s=1.0, dt=0.02)
    assert chk.steady, chk.reason
    # the paper curves' drag (4-8x) at the same thrust does not hold it
    paper = RigidBody.from_vehicle(prob.vehicle(res.theta), rho=body.rho, g=body.g, curves=ENGINEERING.hydro.curves)
    assert check_trim(paper, s[6], thrusts, horizon_s=60.0).velocity_drift > 0.1


def test_engineering_trim_is_open_loop_unstable_without_hull_lift(optimised):
    """Linearised about the transit trim (central differences of the C++ ṡ in Φ, ν), the
    dynamics have an eigenvalue with Re λ > 0.2 /s: the reason the 600 s check below fails."""
    prob, res, body = optimised
    s, thrusts = _trim(prob, res, "transit")
    idx = range(3, 12)
    jac = np.zeros((9, 9))
    for j, k in enumerate(idx):
        d = np.zeros(12)
        d[k] = 1e-6
        jac[:, j] = (_native.state_derivative(s + d, thrusts, **body.native_args())[3:]
                     - _native.state_derivative(s - d, thrusts, **body.native_args())[3:]) / 2e-6
    growth = float(np.linalg.eigvals(jac).real.max())
    assert growth > 0.2, growth


@pytest.mark.xfail(strict=True, reason="engineering preset has no hull lift or fins: the trim is "
                   "open-loop unstable (Munk moment), see the module docstring")
@pytest.mark.parametrize("phase", ["transit", "survey"])
def test_engineering_design_holds_its_trim_for_600_s(optimised, phase):
    prob, res, body = optimised
    s, thrusts = _trim(prob, res, phase)
    chk = check_trim(body, s[6], thrusts, horizon_s=600.0)
    assert chk.steady, f"{phase}: {chk.reason}"
    assert chk.velocity_drift < 0.02 and chk.attitude_drift < math.radians(1.0)
