"""Gradients of the objective and of every constraint w.r.t. θ against central differences."""
from __future__ import annotations

import numpy as np
import pytest

from core.design.topology_problem import DesignTask, TopologyProblem
from core.errors import InputError


@pytest.mark.parametrize("which", ["fig2", "mirrored", "single"])
def test_gradients_match_finite_differences(which, request, catalog):
    design = request.getfixturevalue(which)
    if which == "single":  # the case with centre-line thrusters that can turn vertical
        assert any(not t.main and not t.mirrored for t in design.topology().thrusters)
    prob = TopologyProblem(design, DesignTask(500.0, 600.0, catalog=catalog))
    rng = np.random.default_rng(7)
    # a generic point: thrusts away from 0, where the actuator-disk power has its kink
    x = np.clip(prob.to_x(prob.default_theta()) + rng.uniform(-0.15, 0.15, len(prob.names)), 0.05, 0.95)
    for name in prob.names:
        if name.startswith("iface"):  # distinct radii: min/max of end radii kink where they tie
            x[prob.index[name]] = 0.3 + 0.07 * int(name[5:].split(".")[0])
        if "angle" in name:
            x[prob.index[name]] = 0.85  # tilted well away from axial
        if "thrust" in name:
            x[prob.index[name]] = 0.55 + 0.1 * rng.random()
    ev = prob.evaluate(x, True)
    jac = np.vstack([ev.df, ev.deq, ev.dineq])
    def central(i: int, h: float) -> np.ndarray:
        e = np.zeros_like(x)
        e[i] = h
        hi, lo = prob.evaluate(x + e, False), prob.evaluate(x - e, False)
        return (np.r_[hi.f, hi.eq, hi.ineq] - np.r_[lo.f, lo.eq, lo.ineq]) / (2 * h)

    h = 1e-5  # Richardson: (4 D(h/2) − D(h)) / 3 cancels the h² term of the central difference
    fd = np.stack([(4 * central(i, h / 2) - central(i, h)) / 3 for i in range(x.size)], axis=1)
    eq_names, in_names = prob.constraint_names()
    rows = ["objective"] + eq_names + in_names
    assert len(rows) == jac.shape[0]
    for r, name in enumerate(rows):
        scale = max(np.abs(fd[r]).max(), 1e-8)
        err = np.abs(jac[r] - fd[r]).max()
        col = prob.names[int(np.argmax(np.abs(jac[r] - fd[r])))]
        assert err <= 1e-5 * scale + 1e-9, f"{name} w.r.t. {col}: |J − FD| = {err:.3g} (scale {scale:.3g})"


@pytest.mark.parametrize("which", ["mirrored", "single"])
def test_one_pass_jacobian_equals_one_reverse_pass_per_row(which, request, catalog):
    """The batched-copies Jacobian (frusta, spliced mission model) against the plain way: the
    unbatched mesh model and one torch backward per output row."""
    import torch

    design = request.getfixturevalue(which)
    prob = TopologyProblem(design, DesignTask(500.0, 600.0, catalog=catalog))
    rng = np.random.default_rng(3)
    x = np.clip(prob.to_x(prob.default_theta()) + rng.uniform(-0.1, 0.1, len(prob.names)), 0.05, 0.95)
    y, jac = prob.jacobian(x)
    xt = torch.tensor(x, dtype=torch.float64, requires_grad=True)
    ref = prob.scaled(prob.outputs(torch.from_numpy(prob.lower) + xt * torch.from_numpy(prob.span)))
    rows = np.stack([torch.autograd.grad(ref[i], xt, retain_graph=True, allow_unused=True)[0].numpy()
                     for i in range(ref.numel())])
    np.testing.assert_allclose(y, ref.detach().numpy(), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(jac, rows, rtol=1e-8, atol=1e-10 * np.abs(rows).max())
    with pytest.raises(InputError):
        prob.evaluate(np.full_like(x, np.nan), True)
