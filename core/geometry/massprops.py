"""Mass properties: moments of meshes, shells and simple solids; added mass \
(docs/model.md §Geometry and mass properties).

Every distribution is reduced to its zeroth, first and second moments about the
design origin (m, ∫x dm, ∫x xᵀ dm); moments add, so the vehicle is the sum of
its parts and the inertia about the CG follows from the parallel-axis theorem.

- closed mesh (solid): divergence theorem, i.e. a sum over signed tetrahedra
  (origin, a, b, c): V = det[a b c]/6, ∫x dV = V (a+b+c)/4,
  ∫x xᵀ dV = V/20 (Σ vvᵀ + s sᵀ), s = a + b + c;
- surface (thin shell): per triangle of area A, ∫x dA = A s/3 and
  ∫x xᵀ dA = A/12 (Σ vvᵀ + s sᵀ);
- solid cylinder, thin disc: central second moments in closed form (a point mass has none).

Added mass: the equivalent prolate spheroid (semi-axes a = L/2, b = D/2) with
Lamb's k-factors, as in Fossen's REMUS model:
M_A = diag(k1 m_f, k2 m_f, k2 m_f, 0, k' I_f, k' I_f),
m_f = 4/3 π ρ a b², I_f = 4/15 π ρ a b² (a² + b²).

All functions take torch tensors or float64 NumPy arrays and return float64
torch tensors (differentiable). Leading batch dimensions broadcast: the
optimiser evaluates R identical copies at once to get R gradient rows from one
reverse pass (core.design.topology_problem).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from core.constants import SEAWATER_DENSITY
from core.errors import InputError

DTYPE = torch.float64
ArrayLike = np.ndarray | torch.Tensor | float


def _t(x: ArrayLike) -> torch.Tensor:
    return x.to(DTYPE) if isinstance(x, torch.Tensor) else torch.as_tensor(np.asarray(x, dtype=np.float64))


def _faces(faces) -> torch.Tensor:
    return torch.as_tensor(np.asarray(faces, dtype=np.int64))


@dataclass(frozen=True)
class Moments:
    """Moments about the origin of a mass (or volume, or area) distribution.

    Leading batch dimensions are allowed: m [...], first [..., 3], second [..., 3, 3].
    `second` is None where only the mass and the centroid are wanted (the optimiser's
    trim needs no inertia); operations then carry None along."""

    m: torch.Tensor  # [...]
    first: torch.Tensor  # [..., 3]  ∫ x dm
    second: torch.Tensor | None  # [..., 3, 3]  ∫ x xᵀ dm

    @property
    def centroid(self) -> torch.Tensor:
        return self.first / self.m[..., None]

    def inertia(self, about: torch.Tensor | None = None) -> torch.Tensor:
        """Inertia tensor about `about` (default: the centroid): I = tr(S) 1 − S,
        S = ∫ (x − c)(x − c)ᵀ dm (parallel-axis theorem)."""
        if self.second is None:
            raise ValueError("these moments were computed without their second moments")
        c = self.centroid if about is None else _t(about)
        fc = self.first[..., :, None] * c[..., None, :]
        S = self.second - fc - fc.transpose(-1, -2) + self.m[..., None, None] * (c[..., :, None] * c[..., None, :])
        tr = S.diagonal(dim1=-2, dim2=-1).sum(-1)
        return tr[..., None, None] * torch.eye(3, dtype=DTYPE) - S

    @staticmethod
    def zero() -> Moments:
        return Moments(torch.zeros((), dtype=DTYPE), torch.zeros(3, dtype=DTYPE), torch.zeros(3, 3, dtype=DTYPE))

    @staticmethod
    def stack(items: list[Moments]) -> Moments:
        """n distributions as one with a trailing item axis: m [..., n], first [..., n, 3]."""
        seconds = [i.second for i in items]
        second = None if any(x is None for x in seconds) else torch.stack(seconds, -3)
        return Moments(torch.stack([i.m for i in items], -1), torch.stack([i.first for i in items], -2), second)

    def take(self, idx: list[int]) -> Moments:
        """The items `idx` of a stacked distribution."""
        second = None if self.second is None else self.second[..., idx, :, :]
        return Moments(self.m[..., idx], self.first[..., idx, :], second)

    def weighted(self, k: ArrayLike) -> Moments:
        """Σ_i k_i · item_i of a stacked distribution (k [..., n] or a scalar)."""
        k = _t(k)
        second = None if self.second is None else (k[..., None, None] * self.second).sum(-3)
        return Moments((k * self.m).sum(-1), (k[..., None] * self.first).sum(-2), second)

    @staticmethod
    def sum(items: list[Moments]) -> Moments:
        """Σ of several distributions in three tensor ops (shapes broadcast)."""
        if not items:
            return Moments.zero()
        ms = torch.broadcast_tensors(*[i.m for i in items])
        fs = torch.broadcast_tensors(*[i.first for i in items])
        second = None
        if all(i.second is not None for i in items):
            second = torch.stack(torch.broadcast_tensors(*[i.second for i in items])).sum(0)
        return Moments(torch.stack(ms).sum(0), torch.stack(fs).sum(0), second)


def _corners(v: torch.Tensor, f: torch.Tensor) -> torch.Tensor:
    """[..., F, 3 (corner), 3 (xyz)] of the triangles f [F, 3] of vertices v [..., V, 3]."""
    return v[..., f, :]


def _second_moment(weights: torch.Tensor, tri: torch.Tensor, divisor: float) -> torch.Tensor:
    """Σ_faces w (Σ_k v_k v_kᵀ + s sᵀ) / divisor, s = Σ_k v_k (tri [..., F, 3, 3])."""
    pts = torch.cat([tri, tri.sum(-2, keepdim=True)], dim=-2)  # a, b, c, s
    return torch.einsum("...f,...fki,...fkj->...ij", weights, pts, pts) / divisor


def solid_moments(vertices: ArrayLike, faces) -> Moments:
    """Volume moments of a closed, outward-wound mesh (divergence theorem)."""
    tri = _corners(_t(vertices), _faces(faces))
    a, b, c = tri.unbind(-2)
    vol = (a * torch.linalg.cross(b, c, dim=-1)).sum(-1) / 6.0  # signed tetrahedra
    first = torch.einsum("...f,...fi->...i", vol, tri.sum(-2)) / 4.0
    return Moments(vol.sum(-1), first, _second_moment(vol, tri, 20.0))


def _areas(tri: torch.Tensor) -> torch.Tensor:
    a, b, c = tri.unbind(-2)
    return 0.5 * torch.linalg.vector_norm(torch.linalg.cross(b - a, c - a, dim=-1), dim=-1)


def surface_moments(vertices: ArrayLike, faces) -> Moments:
    """Area moments of a triangle surface (a thin shell of unit areal density)."""
    tri = _corners(_t(vertices), _faces(faces))
    area = _areas(tri)
    first = torch.einsum("...f,...fi->...i", area, tri.sum(-2)) / 3.0
    return Moments(area.sum(-1), first, _second_moment(area, tri, 12.0))


def cylinder_central(mass: torch.Tensor, radius: torch.Tensor, length: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """Central (∫x², ∫y², ∫z²) dm of a solid cylinder along x: (m l²/12, m r²/4, m r²/4)."""
    rr = mass * radius**2 / 4.0
    return mass * length**2 / 12.0, rr, rr


def disc_central(mass: torch.Tensor, radius: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """Central (∫x², ∫y², ∫z²) dm of a thin disc in the y–z plane: (0, m r²/4, m r²/4)."""
    rr = mass * radius**2 / 4.0
    return torch.zeros_like(rr), rr, rr


# ---- added mass -------------------------------------------------------------

def _series_A(e2: torch.Tensor, offset: int, terms: int = 40) -> torch.Tensor:
    """Σ_k e^{2k} / (2k + offset), k = 0..terms−1 (the k = 0 term kept apart: its power has no
    finite derivative at e² = 0)."""
    k = torch.arange(1, terms, dtype=DTYPE)
    return 1.0 / offset + (e2[..., None] ** k / (2 * k + offset)).sum(-1)


def lamb_k_factors(eccentricity: ArrayLike) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Lamb's added-mass factors (k1, k2, k') of a prolate spheroid of eccentricity e.

    α0 = 2(1−e²)/e³ (½ ln((1+e)/(1−e)) − e),  β0 = 1/e² − (1−e²)/(2e³) ln((1+e)/(1−e)),
    k1 = α0/(2−α0),  k2 = β0/(2−β0),
    k' = e⁴(β0−α0) / ((2−e²)(2e² − (2−e²)(β0−α0))).
    Written via A = (atanh e − e)/e³ (so α0 = 2(1−e²)A, β0 = 1 − (1−e²)A) and
    D = (β0−α0)/e², with power series for e ≤ 0.5 to stay exact near the sphere.
    """
    e = _t(eccentricity)
    if bool(torch.any((e.detach() < 0) | (e.detach() >= 1) | ~torch.isfinite(e.detach()))):
        raise InputError("eccentricity", "must be in [0, 1)")
    e2 = e * e
    small = e2 <= 0.25
    e2s = torch.where(small, e2, torch.zeros_like(e2))
    e_l = torch.where(small, torch.full_like(e, 0.9), e)
    A_series = _series_A(e2s, 3)
    A2_series = _series_A(e2s, 5)
    A_closed = (torch.atanh(e_l) - e_l) / e_l**3
    A2_closed = (A_closed - 1.0 / 3.0) / (e_l * e_l)
    A = torch.where(small, A_series, A_closed)
    A2 = torch.where(small, A2_series, A2_closed)
    alpha0 = 2.0 * (1.0 - e2) * A
    beta0 = 1.0 - (1.0 - e2) * A
    D = 3.0 * (A - A2)  # (β0 − α0)/e²
    k1 = alpha0 / (2.0 - alpha0)
    k2 = beta0 / (2.0 - beta0)
    kp = e2 * e2 * D / ((2.0 - e2) * (2.0 - (2.0 - e2) * D))
    return k1, k2, kp


def spheroid_added_mass(length: ArrayLike, diameter: ArrayLike, rho: float = SEAWATER_DENSITY) -> torch.Tensor:
    """M_A [6, 6] of the equivalent prolate spheroid a = L/2, b = D/2 (Fossen's REMUS model).

    A body no longer than it is wide (L ≤ D) takes the sphere's factors (e = 0)."""
    L, D = _t(length), _t(diameter)
    if not bool(torch.all(L.detach() > 0)) or not bool(torch.all(D.detach() > 0)):
        raise InputError("length/diameter", "must be > 0 m")
    a, b = 0.5 * L, 0.5 * D
    e2 = torch.clamp(1.0 - (b / a) ** 2, min=0.0)
    e = torch.sqrt(torch.where(e2 > 0, e2, torch.ones_like(e2))) * (e2 > 0)
    k1, k2, kp = lamb_k_factors(e)
    m_f = 4.0 / 3.0 * math.pi * rho * a * b**2
    I_f = 4.0 / 15.0 * math.pi * rho * a * b**2 * (a**2 + b**2)
    zero = torch.zeros_like(m_f)
    return torch.diag_embed(torch.stack([k1 * m_f, k2 * m_f, k2 * m_f, zero, kp * I_f, kp * I_f], dim=-1))
