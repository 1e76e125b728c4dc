"""Depth demand: the bins Â_k and the tail sums of eq. (20).

A vehicle rated d can survey bin k when the bin's deep edge hi_k ≤ d. Bins sorted
shallowest first make each vehicle's reachable set a prefix 0..ℓ−1 of the bins
(ℓ is its *level*), so eq. (20) reads: for every j,
    D_j = Σ_{k ≥ j} Â_k  ≤  Σ_{i : ℓ_i > j} a_i.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from core.errors import InputError
from core.mission.spec import DepthBin

# A rating within this many metres of a bin's deep edge counts as reaching it.
DEPTH_TOL_M = 1e-6


def as_bins(bins: Iterable[DepthBin | Mapping[str, Any]]) -> tuple[DepthBin, ...]:
    """Validate depth bins (shallowest first, not overlapping, area ≥ 0, total > 0)."""
    out: list[DepthBin] = []
    for i, b in enumerate(bins):
        if isinstance(b, Mapping):
            try:
                b = DepthBin(float(b["lo_m"]), float(b["hi_m"]), float(b["area_m2"]))
            except (KeyError, TypeError, ValueError) as exc:
                raise InputError(f"bins[{i}]", f"needs numbers lo_m, hi_m, area_m2 ({exc})") from None
        if not isinstance(b, DepthBin):
            raise InputError(f"bins[{i}]", f"must be a DepthBin, got {type(b).__name__}")
        for name in ("lo_m", "hi_m", "area_m2"):
            v = getattr(b, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(f"bins[{i}].{name}", f"must be a finite number, got {v!r}")
        if b.lo_m < 0 or b.hi_m <= b.lo_m:
            raise InputError(f"bins[{i}]", f"needs 0 <= lo_m < hi_m, got {b.lo_m}..{b.hi_m}")
        if b.area_m2 < 0:
            raise InputError(f"bins[{i}].area_m2", f"must be >= 0, got {b.area_m2}")
        if out and b.lo_m < out[-1].hi_m:
            raise InputError(f"bins[{i}]", "bins must be sorted shallowest first and must not overlap")
        out.append(b)
    if not out:
        raise InputError("bins", "is empty: at least one depth bin is needed")
    if sum(b.area_m2 for b in out) <= 0:
        raise InputError("bins", "the total area must be > 0")
    return tuple(out)


def tail_demand(bins: tuple[DepthBin, ...]) -> np.ndarray:
    """D_j = Σ_{k ≥ j} Â_k, j = 0..K−1 (D_0 is the whole area)."""
    areas = np.array([b.area_m2 for b in bins], dtype=float)
    return np.cumsum(areas[::-1])[::-1].copy()


def levels(depths_m: np.ndarray, bins: tuple[DepthBin, ...]) -> np.ndarray:
    """Number of bins (from the shallowest) a vehicle of each rating can survey."""
    his = np.array([b.hi_m for b in bins], dtype=float)
    return np.searchsorted(his, np.asarray(depths_m, dtype=float) + DEPTH_TOL_M, side="right")
