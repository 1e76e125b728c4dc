"""Thruster power from actuator-disk momentum theory with inflow (DESIGN.md §5).

    v_i = (−u_a + sqrt(u_a² + 2|T|/(ρ A_disk)))/2,    P = |T| (u_a + v_i) / η

u_a is the inflow along the thrust's own axis: the vehicle's speed along the
thruster direction for forward thrust, and minus it for reverse thrust (the jet
flips). A negative u_a (a thrust opposing the motion: the windmill-brake state,
where momentum theory does not hold) is counted as no inflow, so braking costs
the static power and is never cheaper than holding still.

Smoothing, exact outside small windows so the optimiser sees no kink at T = 0:
|T| ≈ p(|T|) = 2|T|²/τ − |T|³/τ² for |T| < τ (C¹, exact for |T| ≥ τ, τ = 0.5 N);
sign(T) ≈ T/sqrt(T² + 1e-12); max(u_a, 0) ≈ 2u_a²/δ − u_a³/δ² for 0 < u_a < δ
(δ = 0.01 m/s); the square root carries a guard ε² = (1e-9 m/s)².

Static check (u_a = 0): P = |T|^{3/2} / sqrt(2ρA) / η. A T200-class thruster at
51 N (disk Ø 76 mm, A = 4.536e-3 m², ρ = 1027, η = 0.5) needs 238.6 W.
"""
from __future__ import annotations

import math

import torch

from core.errors import InputError

Tensor = torch.Tensor
THRUST_SMOOTHING_N = 0.5  # τ: |T| is smoothed only below this
SIGN_SMOOTHING_N = 1e-6
INFLOW_SMOOTHING_MS = 0.01  # δ: max(u_a, 0) is smoothed only on (0, δ)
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
    if not bool(torch.isfinite(t.detach() * u.detach()).all()):  # inf·0 and NaN are not finite either
        raise InputError("thrust", "thrust and inflow must be finite")
    tau, delta = THRUST_SMOOTHING_N, INFLOW_SMOOTHING_MS
    a = torch.abs(t)
    t_abs = torch.where(a < tau, 2 * a * a / tau - a**3 / tau**2, a)  # C¹ |T|
    u_signed = (t / torch.sqrt(t * t + SIGN_SMOOTHING_N**2)) * u  # inflow along the thrust's axis
    u_pos = torch.clamp(u_signed, min=0.0)
    u_axis = torch.where(u_pos >= delta, u_pos, 2 * u_pos**2 / delta - u_pos**3 / delta**2)  # C¹ max(u_a, 0)
    root = torch.sqrt(u_axis * u_axis + 2 * t_abs / (rho * disk_area) + INFLOW_GUARD_MS**2)
    v_i = 0.5 * (-u_axis + root)  # induced velocity
    return t_abs * (u_axis + v_i) / eta


def disk_area(diameter_m: float) -> float:
    """A_disk = π D²/4."""
    _positive("diameter_m", diameter_m)
    return math.pi * diameter_m**2 / 4
