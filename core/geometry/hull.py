"""Pressure-hull sizing from the depth rating (docs/model.md §Hull).

Design pressure P = ρ g d · SF with SF = 1.5 (g = core.physics.G). A cylindrical
segment of outer radius r (outer diameter D = 2r) gets wall thickness from yield
and elastic buckling; `core.physics.HullRules` selects the rules:

- yield (thin-wall hoop stress σ = P r / t):   t_yield = P r / σ_y
- buckling "long_tube" (today's rule), the Bresse/Bryan formula for a tube of
  any length, P_cr = 2E/(1 − ν²) · (t/D)³  ⇒  t = D (P' (1 − ν²) / 2E)^(1/3)
- buckling "finite_length": Windenburg & Trilling (1934, Trans. ASME 56,
  APM-56-20), their simplification of von Mises for a tube of length L between
  stiff ends,
      P_cr = 2.42 E (t/D)^2.5 / [(1 − ν²)^0.75 (L/D − 0.45 (t/D)^0.5)],
  solved for t by Newton (see `finite_length_buckling_thickness`). It falls as
  1/L without bound, while the real (von Mises) pressure levels off at the
  long-tube value (one n = 2 lobe) past the critical length
  L_c ≈ 1.2 D (D/t)^0.5; so P_cr = max(P_WT, P_long) and the required wall is
  t_buckle = soft_min(t_WT, t_long): W–T for short vessels, the long-tube wall
  for long ones (both limits exact), within 0.1 % below min(t_WT, t_long) near L_c.
- in both, the elastic pressure is multiplied by the knockdown k (imperfections):
  k · P_cr(t) = P, i.e. P' = P / k above.
- wall: long_tube → max(t_yield, t_buckle) (today, bit for bit); finite_length →
  soft_max(t_yield, t_buckle): C^∞, never below the max, within 0.1 % above it
  (see `_soft_max`: the optimiser sees no kink where the governing rule changes).

D is the OUTER diameter in both buckling formulas (as ASME VIII-1 UG-28 uses D_o;
a little conservative against the mean diameter).

End caps close each run of contiguous hull segments (one vessel, no internal
bulkheads: the buckling length L is the whole run):

- "flat": a clamped circular plate under uniform pressure whose maximum (edge
  radial) stress is σ = 3 P a² / (4 t²) (Roark, Table 11.2 case 10b), so
  t_cap = a · (3 P / (4 σ_y))^(1/2), a = the inner radius of the tube it closes.
- "hemispherical": a hemispherical shell of the vessel's outer radius r, domed
  outward into the free-flooding nose/tail fairing, t = soft_max(membrane, buckling):
  membrane σ = P r / (2t) ⇒ t = P r / (2 σ_y); Zoelly's classical buckling of a
  sphere P_cr = 2E/√(3(1 − ν²)) (t/r)², times the cap knockdown k_s (NASA SP-8032,
  1969: k_s = 0.14 + 3.2/λ², → 0.14 for deep caps such as a hemisphere)
  ⇒ t = r (P √(3(1 − ν²)) / (2 E k_s))^(1/2). With hemispherical heads the
  buckling length is L + (r_front + r_back)/3 (ASME VIII-1 UG-28: one third of
  each head's depth).
Nose and tail are free-flooding fairings and are not pressure hull.
"""
from __future__ import annotations

import math

import numpy as np
import torch

from core.constants import SEAWATER_DENSITY, G
from core.errors import InputError
from core.geometry.smooth import SMOOTH_REL
from core.physics import HullRules

SAFETY_FACTOR = 1.5
LEGACY_RULES = HullRules()  # long_tube, knockdown 1, flat caps: today's behaviour

Scalar = float | np.ndarray | torch.Tensor


def _t(x: Scalar) -> torch.Tensor:
    return x.to(torch.float64) if isinstance(x, torch.Tensor) else torch.as_tensor(x, dtype=torch.float64)


def _check_positive(name: str, x: torch.Tensor, unit: str) -> None:
    if not x.requires_grad and x.ndim == 0:  # a plain number: no tensor ops needed
        value = float(x)
        if math.isfinite(value) and value > 0:
            return
    v = x.detach()
    if not bool(((v > 0) & (v < math.inf)).all()):  # NaN fails both comparisons
        bad = v.flatten()[~(torch.isfinite(v.flatten()) & (v.flatten() > 0))][0].item()
        raise InputError(name, f"must be finite and > 0 (allowed range (0, inf) {unit}), got {bad:g}")


def _rules(rules: HullRules | None) -> HullRules:
    if rules is None:
        return LEGACY_RULES
    if not isinstance(rules, HullRules):
        raise InputError("hull_rules", f"must be a core.physics.HullRules, got {type(rules).__name__}")
    return rules


def design_pressure(depth_m: Scalar, rho: float = SEAWATER_DENSITY,
                    safety_factor: float = SAFETY_FACTOR) -> torch.Tensor:
    """P = ρ g d · SF (Pa)."""
    d = _t(depth_m)
    _check_positive("depth_m", d, "m")
    if not (rho > 0 and math.isfinite(rho)):
        raise InputError("rho", f"must be finite and > 0 kg/m^3, got {rho!r}")
    if not (safety_factor >= 1 and math.isfinite(safety_factor)):
        raise InputError("safety_factor", f"must be in [1, inf), got {safety_factor!r}")
    return rho * G * d * safety_factor


def yield_thickness(pressure: Scalar, radius: Scalar, yield_strength: float) -> torch.Tensor:
    """Thin-wall hoop stress: t_yield = P r / σ_y."""
    return _t(pressure) * _t(radius) / yield_strength


def buckling_thickness(pressure: Scalar, radius: Scalar, youngs_modulus: float, poisson: float) -> torch.Tensor:
    """Bresse/Bryan long-tube buckling P = 2E/(1−ν²)(t/2r)³ solved for t."""
    return 2.0 * _t(radius) * (_t(pressure) * (1.0 - poisson**2) / (2.0 * youngs_modulus)) ** (1.0 / 3.0)


def windenburg_trilling_pressure(thickness: Scalar, radius: Scalar, length: Scalar, youngs_modulus: float,
                                 poisson: float) -> torch.Tensor:
    """Windenburg–Trilling (1934) P_cr = 2.42 E (t/D)^2.5 / [(1−ν²)^0.75 (L/D − 0.45 (t/D)^0.5)], D = 2r."""
    D = 2.0 * _t(radius)
    td = _t(thickness) / D
    return 2.42 * youngs_modulus * td**2.5 / ((1.0 - poisson**2) ** 0.75 * (_t(length) / D - 0.45 * td**0.5))


def finite_length_buckling_thickness(pressure: Scalar, radius: Scalar, length: Scalar, youngs_modulus: float,
                                     poisson: float, iterations: int = 12) -> torch.Tensor:
    """t with P_WT(t) = P (Windenburg–Trilling), for a tube of outer radius r and length L.

    With x = (t/D)^½, λ = L/D and c = P (1−ν²)^0.75 / (2.42 E) the equation is
    f(x) = x⁵ + 0.45 c x − c λ = 0: f is increasing and convex on x > 0 with
    f(0) < 0, so there is one root for every L > 0 (and there L/D − 0.45 x =
    x⁵/c > 0: the formula's denominator stays positive). Newton from
    x₀ = (c λ)^(1/5), where f(x₀) > 0, converges monotonically (quadratically).
    The iterations run without the graph; one last Newton step on the graph gives
    the implicit-function derivative dx = −(∂f/∂c dc + ∂f/∂λ dλ)/f'(x) exactly
    (the terms it drops are ∝ f(x) = 0)."""
    P, r, L = _t(pressure), _t(radius), _t(length)
    D = 2.0 * r
    lam = L / D
    c = P * (1.0 - poisson**2) ** 0.75 / (2.42 * youngs_modulus)

    def step(x: torch.Tensor, c: torch.Tensor, lam: torch.Tensor) -> torch.Tensor:
        return x - (x**5 + 0.45 * c * x - c * lam) / (5.0 * x**4 + 0.45 * c)

    with torch.no_grad():
        cd, ld = torch.broadcast_tensors(c.detach(), lam.detach())
        x = (cd * ld) ** 0.2
        for _ in range(iterations):
            x = step(x, cd, ld)
    x = step(x, c, lam)
    return D * x * x


# C^∞ max and min of two wall thicknesses, increasing in both arguments. With
# u = (a − b)/2 and h = (u² + ε²)^½ (h − |u| ∈ (0, ε], → ε²/2|u| far from a tie):
#   soft_max = (a + b)/2 + h   = max + (h − |u|)   ∈ [max, max + ε]   (never thinner)
#   soft_min = (a + b)/2 − h   = min − (h − |u|)   ∈ [min − ε, min]
# Both tend to the exact max/min away from the tie, so each limiting formula is recovered.
# soft_min only merges the two buckling estimates: near their crossover the real (von
# Mises) pressure lies above both, so the exact wall there is below min(t_WT, t_long) anyway.
def _soft_max(a: torch.Tensor, b: torch.Tensor, rel: float = SMOOTH_REL) -> torch.Tensor:
    """C^∞ max(a, b) ≥ max, within ε = rel·(a + b)/2 (thicknesses: a, b > 0)."""
    eps = rel * 0.5 * (a + b)
    return 0.5 * (a + b) + torch.sqrt((0.5 * (a - b)) ** 2 + eps**2)


def _soft_min(a: torch.Tensor, b: torch.Tensor, rel: float = SMOOTH_REL) -> torch.Tensor:
    """C^∞ min(a, b) ≤ min, within ε = rel·b; b is the long-tube asymptote, recovered as a → ∞."""
    eps = rel * b
    return 0.5 * (a + b) - torch.sqrt((0.5 * (a - b)) ** 2 + eps**2)


def wall_thickness(depth_m: Scalar, radius: Scalar, material, rho: float = SEAWATER_DENSITY, *,
                   length: Scalar | None = None, rules: HullRules | None = None) -> torch.Tensor:
    """Wall thickness (m) for outer radius r and depth rating d (m).

    `material` has yield_strength_pa, youngs_modulus_pa, poisson_ratio (a
    catalog HullMaterial). `length`: the buckling length L between the vessel's
    ends (m), needed by rules.buckling == "finite_length". Default rules: today's
    long tube, t = max(t_yield, t_buckle)."""
    rules = _rules(rules)
    r = _t(radius)
    _check_positive("radius", r, "m")
    P = design_pressure(depth_m, rho)
    ty = yield_thickness(P, r, material.yield_strength_pa)
    P_el = P / rules.knockdown  # k · P_cr(t) = P
    tb = buckling_thickness(P_el, r, material.youngs_modulus_pa, material.poisson_ratio)
    if rules.buckling == "long_tube":
        return torch.maximum(ty, tb)
    if length is None:
        raise InputError("length", "the finite_length buckling rule needs the vessel length (m)")
    L = _t(length)
    _check_positive("length", L, "m")
    t_wt = finite_length_buckling_thickness(P_el, r, L, material.youngs_modulus_pa, material.poisson_ratio)
    return _soft_max(ty, _soft_min(t_wt, tb))


def governing_criterion(depth_m: float, radius: float, material, rho: float = SEAWATER_DENSITY, *,
                        length: float | None = None, rules: HullRules | None = None) -> str:
    """'yield' or 'buckling': which criterion sets the wall thickness."""
    rules = _rules(rules)
    P = design_pressure(depth_m, rho)
    ty = yield_thickness(P, radius, material.yield_strength_pa)
    P_el = P / rules.knockdown
    tb = buckling_thickness(P_el, radius, material.youngs_modulus_pa, material.poisson_ratio)
    if rules.buckling == "finite_length":
        if length is None:
            raise InputError("length", "the finite_length buckling rule needs the vessel length (m)")
        tb = _soft_min(finite_length_buckling_thickness(P_el, radius, length, material.youngs_modulus_pa,
                                                                material.poisson_ratio), tb)
    return "yield" if float(ty) >= float(tb) else "buckling"


def end_cap_thickness(depth_m: Scalar, radius: Scalar, material, rho: float = SEAWATER_DENSITY) -> torch.Tensor:
    """Clamped flat circular plate, σ_max = 3 P a²/(4 t²): t = a (3P / 4σ_y)^(1/2)."""
    a = _t(radius)
    _check_positive("radius", a, "m")
    P = design_pressure(depth_m, rho)
    return a * torch.sqrt(3.0 * P / (4.0 * material.yield_strength_pa))


def hemispherical_cap_thickness(depth_m: Scalar, radius: Scalar, material, rho: float = SEAWATER_DENSITY,
                                knockdown: float = 0.14) -> torch.Tensor:
    """Hemispherical head of outer radius r: soft_max(membrane P r/(2σ_y), Zoelly buckling with knockdown k_s).

    Zoelly: k_s · 2E/√(3(1−ν²)) (t/r)² = P ⇒ t = r (P √(3(1−ν²)) / (2 E k_s))^(1/2)."""
    if not 0 < knockdown <= 1:
        raise InputError("hull.cap_knockdown", f"must be in (0, 1], got {knockdown!r}")
    r = _t(radius)
    _check_positive("radius", r, "m")
    P = design_pressure(depth_m, rho)
    t_membrane = P * r / (2.0 * material.yield_strength_pa)
    nu = material.poisson_ratio
    t_buckle = r * torch.sqrt(P * math.sqrt(3.0 * (1.0 - nu**2)) / (2.0 * material.youngs_modulus_pa * knockdown))
    return _soft_max(t_membrane, t_buckle)


def zoelly_pressure(thickness: Scalar, radius: Scalar, youngs_modulus: float, poisson: float) -> torch.Tensor:
    """Classical elastic buckling pressure of a complete sphere, 2E/√(3(1−ν²)) (t/r)²."""
    return 2.0 * youngs_modulus / math.sqrt(3.0 * (1.0 - poisson**2)) * (_t(thickness) / _t(radius)) ** 2


def pressure_hull_groups(kinds: list[str]) -> list[tuple[int, int]]:
    """Runs (first, last) of contiguous hull segments in the chain: one vessel each."""
    groups: list[tuple[int, int]] = []
    start = None
    for i, k in enumerate(list(kinds) + ["end"]):
        if k == "hull" and start is None:
            start = i
        elif k != "hull" and start is not None:
            groups.append((start, i - 1))
            start = None
    return groups
