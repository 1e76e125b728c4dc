"""Smooth max/min (core.geometry.smooth): exact at equal inputs, within ε elsewhere, C¹."""
from __future__ import annotations

import torch

from core.geometry.smooth import SMOOTH_REL, smooth_amax, smooth_max, smooth_min

D = torch.float64


def test_exact_where_the_inputs_are_equal():
    a = torch.tensor([0.1, 0.3, 2.0], dtype=D)
    assert torch.equal(smooth_max(a, a.clone()), a)
    assert torch.equal(smooth_min(a, a.clone()), a)


def test_within_eps_of_the_true_max_and_min():
    g = torch.Generator().manual_seed(0)
    a = 0.05 + torch.rand(1000, generator=g, dtype=D)
    b = a * (1 + 0.02 * (torch.rand(1000, generator=g, dtype=D) - 0.5))  # near-ties and clear gaps
    b[:500] = 0.05 + torch.rand(500, generator=g, dtype=D)
    eps = SMOOTH_REL * 0.5 * (a + b)
    hi, lo = torch.maximum(a, b), torch.minimum(a, b)
    assert bool(((smooth_max(a, b) - hi).abs() <= eps + 1e-15).all())
    assert bool(((smooth_min(a, b) - lo).abs() <= eps + 1e-15).all())
    assert bool((smooth_max(a, b) <= hi + 1e-15).all()) and bool((smooth_min(a, b) >= lo - 1e-15).all())
    far = (a - b).abs() > 100 * eps  # far from a tie the error tends to ε: max − ε + ε²/|a − b|
    assert torch.allclose((hi - smooth_max(a, b))[far], eps[far], rtol=0.02, atol=0)


def test_no_kink_at_a_tie():
    a = torch.tensor(0.3, dtype=D, requires_grad=True)
    for b0 in (0.3 - 1e-9, 0.3, 0.3 + 1e-9):
        (ga,) = torch.autograd.grad(smooth_max(a, torch.tensor(b0, dtype=D)), [a])
        assert abs(float(ga) - 0.5) < 1e-3  # max(a, b) would give 0 or 1 here


def test_gradcheck():
    a = torch.tensor([0.3, 0.2, 0.5], dtype=D, requires_grad=True)
    b = torch.tensor([0.3003, 0.25, 0.1], dtype=D, requires_grad=True)
    assert torch.autograd.gradcheck(smooth_max, (a, b))
    assert torch.autograd.gradcheck(smooth_min, (a, b))
    assert torch.autograd.gradcheck(lambda x, y: smooth_amax([x, y, 0.9 * x]), (a, b))
