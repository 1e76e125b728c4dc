"""Drag and lift coefficient curves of the per-triangle hull model (paper eqs. 8–9).

Both curves are cubic Bernstein polynomials of the normalised angle of attack
φ̂ = φ/(π/2) ∈ [−1, 1] (DESIGN.md §5):

    C_d(φ̂) = Σ_k cd_k·C(3,k)·|φ̂|^k (1−|φ̂|)^(3−k)      eq. (8)
    C_l(φ̂) = Σ_k cl_k·C(3,k)·φ̂^k (1−φ̂)^(3−k)          eq. (9)

A `DragCurves` also carries the two smoothing constants of the model:
``v_eps`` (m/s), the guard |v_rel|_ε = sqrt(|v_rel|² + ε²) used in d = v_rel/|v_rel|_ε,
and ``clamp`` δ, which maps n·d to (1−δ)·n·d before the arcsine so that
dφ̂/d(n·d) stays finite (≤ (2/π)/sqrt(2δ)).

Presets:
- ``paper``: eqs. (8)–(9) exactly, cd = (0.05, 0.05, 1.85, 2.05),
  cl = (−0.8, −0.5, 0.1, 2.5). On the REMUS-100-like Myring hull
  (`core.sim.example_hull.remus_like_hull`, L 1.6 m, D 0.19 m) at 2.5 m/s in
  ρ = 1027 kg/m³ it gives about 316 N of drag (60×48 stations; 313 N at 30×24,
  316.5 N at 120×96), 8.3× Fossen's 38 N. (The issue quotes ~13× for a REMUS-sized
  hull; a blunter nose or tail than Myring's gives more.)
- ``calibrated``: the paper's curves times one factor s. The wrench is linear in
  the coefficients (φ̂ does not depend on them), so s = 38 N / D_paper solves the
  fit in closed form, D_paper being the paper preset's drag on that hull at
  2.5 m/s (`fit_calibration_scale` recomputes it; tests check it stays within 1 %).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.errors import InputError

CURVES_LEN = 10

# Closed-form fit of the calibrated preset: 38 N / D_paper (see fit_calibration_scale).
CALIBRATED_SCALE = 0.12031


@dataclass(frozen=True)
class DragCurves:
    """Bernstein coefficients of C_d and C_l plus the model's two smoothing constants."""

    cd: tuple[float, float, float, float]
    cl: tuple[float, float, float, float]
    v_eps: float = 1e-6
    clamp: float = 1e-6
    name: str = "custom"

    def __post_init__(self) -> None:
        if len(self.cd) != 4 or len(self.cl) != 4:
            raise InputError("curves", "cd and cl need 4 Bernstein coefficients each")
        if not np.all(np.isfinite(np.r_[self.cd, self.cl])):
            raise InputError("curves", "coefficients must be finite")
        if not (np.isfinite(self.v_eps) and self.v_eps > 0):
            raise InputError("curves.v_eps", "must be > 0 (m/s)")
        if not (0 < self.clamp < 1):
            raise InputError("curves.clamp", "must be in (0, 1)")

    def as_array(self) -> np.ndarray:
        """The `curves` argument of the extension: cd[4], cl[4], v_eps, clamp."""
        return np.array([*self.cd, *self.cl, self.v_eps, self.clamp], dtype=np.float64)

    def scaled(self, s: float, name: str = "custom") -> DragCurves:
        """Both curves times s (the wrench scales by s)."""
        return DragCurves(tuple(s * c for c in self.cd), tuple(s * c for c in self.cl),
                          self.v_eps, self.clamp, name)

    def c_d(self, phi_hat: float) -> float:
        """C_d(φ̂), eq. (8)."""
        return _bernstein3(self.cd, abs(phi_hat))

    def c_l(self, phi_hat: float) -> float:
        """C_l(φ̂), eq. (9)."""
        return _bernstein3(self.cl, phi_hat)


def _bernstein3(b: tuple[float, ...], t: float) -> float:
    s = 1.0 - t
    return b[0] * s**3 + 3 * b[1] * t * s**2 + 3 * b[2] * t**2 * s + b[3] * t**3


PAPER = DragCurves(cd=(0.05, 0.05, 1.85, 2.05), cl=(-0.8, -0.5, 0.1, 2.5), name="paper")
CALIBRATED = PAPER.scaled(CALIBRATED_SCALE, name="calibrated")
PRESETS: dict[str, DragCurves] = {"paper": PAPER, "calibrated": CALIBRATED}


def drag_model_curves(name: str = "paper") -> DragCurves:
    """The preset named `name` (a mission's optional `drag_model`: paper | calibrated)."""
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise InputError("drag_model", f"must be one of {sorted(PRESETS)}, got {name!r}") from None


def fit_calibration_scale(target_drag_n: float = 38.0, speed: float = 2.5, rho: float = 1027.0) -> float:
    """s such that the paper curves times s give `target_drag_n` on the REMUS-like hull.

    Closed form: drag is linear in the coefficients, so s = target / D_paper.
    """
    from core.sim import _native
    from core.sim.example_hull import remus_like_hull

    hull = remus_like_hull()
    nu = np.array([speed, 0, 0, 0, 0, 0], dtype=np.float64)
    w = _native.hydro_wrench_value(hull.vertices, hull.faces, nu, hull.cg, rho, PAPER.as_array())
    return target_drag_n / -w[0]
