"""Thruster power from actuator-disk momentum theory with inflow (DESIGN.md §5).

    v_i = (−u_a + sqrt(u_a² + 2|T|/(ρ A_disk)))/2,    P = |T| (u_a + v_i) / η

u_a is the inflow along the thrust's own axis: the vehicle's speed along the
thruster direction for forward thrust, and minus it for reverse thrust (the jet
flips). Smooth in both signs of T: |T| ≈ sqrt(T² + τ²) − τ and
sign(T) ≈ T/sqrt(T² + τ²) with τ = 1e-6 N; the square root carries a guard
ε² = (1e-9 m/s)² so the gradient is finite at T = u_a = 0.

Static check (u_a = 0): P = |T|^{3/2} / sqrt(2ρA) / η. A T200-class thruster at
51 N (disk Ø 76 mm, A = 4.536e-3 m², ρ = 1027, η = 0.5) needs 238.6 W.
"""
from __future__ import annotations

import math

import torch

from core.errors import InputError

Tensor = torch.Tensor
THRUST_SMOOTHING_N = 1e-6
INFLOW_GUARD_MS = 1e-9


def _positive(name: str, x: float | Tensor) -> None:
    v = float(x.detach().min()) if isinstance(x, Tensor) else float(x)
    if not (math.isfinite(v) and v > 0):
        raise InputError(name, f"must be finite and > 0, got {v}")


def thruster_power(thrust: float | Tensor, inflow: float | Tensor = 0.0, rho: float = 1027.0,
                   disk_area: float | Tensor = math.pi * 0.038**2, eta: float = 0.5) -> Tensor:
    """Electrical power (W) of a thruster giving `thrust` (N, signed) at axial inflow (m/s)."""
    _positive("rho", rho)
    _positive("disk_area", disk_area)
    _positive("eta", eta)
    if not 0 < float(eta) <= 1:
        raise InputError("eta", f"must be in (0, 1], got {eta}")
    t = torch.as_tensor(thrust, dtype=torch.float64)
    u = torch.as_tensor(inflow, dtype=torch.float64)
    if not (torch.isfinite(t).all() and torch.isfinite(u).all()):
        raise InputError("thrust", "thrust and inflow must be finite")
    hyp = torch.sqrt(t * t + THRUST_SMOOTHING_N**2)
    t_abs = hyp - THRUST_SMOOTHING_N
    u_axis = (t / hyp) * u  # inflow along the thrust's axis
    root = torch.sqrt(u_axis * u_axis + 2 * t_abs / (rho * disk_area) + INFLOW_GUARD_MS**2)
    v_i = 0.5 * (-u_axis + root)  # induced velocity
    return t_abs * (u_axis + v_i) / eta


def disk_area(diameter_m: float) -> float:
    """A_disk = π D²/4."""
    _positive("diameter_m", diameter_m)
    return math.pi * diameter_m**2 / 4
