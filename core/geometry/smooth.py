"""Smooth max and min for quantities SLSQP differentiates.

max(a, b) and min(a, b) have a kink where a = b, and an optimum of the design problem
often sits exactly there (a straight hull segment: both end radii equal). SLSQP's
quadratic model then fails at every step and the run crawls. These replace them with

    smax(a, b) = (a + b)/2 + sqrt(((a − b)/2)² + ε²) − ε
    smin(a, b) = (a + b)/2 − sqrt(((a − b)/2)² + ε²) + ε

which are C^∞, exact where a = b (a straight segment gets the textbook wall and bore)
and within ε of the true max/min everywhere (smax ≤ max, smin ≥ min; the gap grows from
0 at a tie to ε far from it): for a tapered segment the wall is sized
for a radius at most ε below its larger end (ε = 0.1 % of r, far inside the hull's
1.5 safety factor) and the bore is at most ε larger than at its narrow end. ε is
relative to the mean of |a| and |b| (SMOOTH_REL), so the error is scale-free.
"""
from __future__ import annotations

from functools import reduce

import torch

SMOOTH_REL = 1e-3  # ε = 0.1 % of the mean magnitude: 0.3 mm on a 0.3 m radius


def _excess(a: torch.Tensor, b: torch.Tensor, rel: float) -> torch.Tensor:
    """sqrt(((a − b)/2)² + ε²) − ε: |a − b|/2 smoothed, 0 at a = b."""
    eps = rel * 0.5 * (a + b).abs()  # the module's inputs are radii (≥ 0): = rel·(|a| + |b|)/2
    return torch.sqrt((0.5 * (a - b)) ** 2 + eps**2) - eps


def smooth_max(a: torch.Tensor, b: torch.Tensor, rel: float = SMOOTH_REL) -> torch.Tensor:
    """C^∞ max(a, b): exact at a = b, within ε = rel·(|a| + |b|)/2 (below) elsewhere."""
    return 0.5 * (a + b) + _excess(a, b, rel)


def smooth_min(a: torch.Tensor, b: torch.Tensor, rel: float = SMOOTH_REL) -> torch.Tensor:
    """C^∞ min(a, b): exact at a = b, within ε = rel·(|a| + |b|)/2 (above) elsewhere."""
    return 0.5 * (a + b) - _excess(a, b, rel)


def smooth_amax(values: list[torch.Tensor], rel: float = SMOOTH_REL) -> torch.Tensor:
    """smooth_max folded over a list."""
    return reduce(lambda a, b: smooth_max(a, b, rel), values)
