"""Mass properties against closed forms and independent numerics."""
from __future__ import annotations

import math

import numpy as np
import pytest
import torch
import trimesh
from scipy.integrate import quad

from core.geometry.massprops import (
    Moments,
    cylinder_central,
    disc_central,
    lamb_k_factors,
    solid_moments,
    spheroid_added_mass,
    surface_moments,
)
from core.geometry.segments import canonical_segment_mesh

# Resolution for the 1 % closed-form checks: 64 points per ring, 8 rings.
P, RINGS = 64, 8


def scaled_cylinder(radius: float, length: float, offset=(0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    v, f = canonical_segment_mesh("hull", RINGS, P, closed=True)  # x ∈ [−1, 0], r = 1
    v = v * np.array([length, radius, radius]) + np.asarray(offset)
    return v, f


def test_cylinder_volume_centroid_inertia_within_1pct():
    r, L, c = 0.2, 1.3, np.array([0.4, -0.1, 0.25])
    v, f = scaled_cylinder(r, L, offset=c + [L / 2, 0, 0])  # centre at c
    mom = solid_moments(v, f)  # NumPy input
    V = math.pi * r**2 * L
    assert float(mom.m) == pytest.approx(V, rel=0.01)
    np.testing.assert_allclose(mom.centroid.numpy(), c, atol=1e-12)
    I = mom.inertia().numpy() / float(mom.m)  # per unit volume, about the centroid
    np.testing.assert_allclose(np.diag(I), [r**2 / 2, (3 * r**2 + L**2) / 12, (3 * r**2 + L**2) / 12], rtol=0.01)
    assert np.abs(I - np.diag(np.diag(I))).max() < 1e-12


def test_sphere_volume_centroid_inertia_within_1pct():
    R, c = 0.7, np.array([1.0, 2.0, -3.0])
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=R)  # 5120 faces
    mom = solid_moments(sphere.vertices + c, sphere.faces)
    assert float(mom.m) == pytest.approx(4 / 3 * math.pi * R**3, rel=0.01)
    np.testing.assert_allclose(mom.centroid.numpy(), c, atol=1e-10)
    I = mom.inertia().numpy()
    np.testing.assert_allclose(I, np.eye(3) * 0.4 * float(mom.m) * R**2, rtol=0.01, atol=1e-9)
    # the moments about the origin agree with trimesh's own mass properties
    mesh = trimesh.Trimesh(sphere.vertices + c, sphere.faces)
    np.testing.assert_allclose(I, mesh.moment_inertia, rtol=1e-9, atol=1e-12)


def test_myring_nose_volume_matches_the_profile_integral():
    a, R = 0.3, 0.1
    v, f = canonical_segment_mesh("nose", 200, 256, closed=True)
    v = v * np.array([a, R, R])
    exact = quad(lambda x: math.pi * R**2 * (1 - (1 - x / a) ** 2), 0, a)[0]  # n = 2
    assert float(solid_moments(v, f).m) == pytest.approx(exact, rel=0.002)


def test_thin_cylindrical_shell_area_and_inertia():
    r, L = 0.15, 0.8
    v, f = canonical_segment_mesh("hull", RINGS, P, closed=False)
    v = v * np.array([L, r, r])
    mom = surface_moments(v, f)
    A = 2 * math.pi * r * L
    assert float(mom.m) == pytest.approx(A, rel=0.01)
    I = np.diag(mom.inertia().numpy())
    np.testing.assert_allclose(I, [A * r**2, A * (r**2 / 2 + L**2 / 12), A * (r**2 / 2 + L**2 / 12)], rtol=0.01)


def _lump(mass: torch.Tensor, centre: torch.Tensor, central: tuple[torch.Tensor, ...]) -> Moments:
    """Moments about the origin of a part at `centre` with central (∫x², ∫y², ∫z²) dm."""
    S = torch.diag(torch.stack(central)) + mass * torch.outer(centre, centre)
    return Moments(mass, mass * centre, S)


def test_simple_solids_match_their_formulas():
    m, r, L = 3.0, 0.1, 0.5
    mt, rt, Lt = (torch.tensor(x, dtype=torch.float64) for x in (m, r, L))
    c = torch.tensor([-0.3, 0.0, 0.0], dtype=torch.float64)
    I = _lump(mt, c, cylinder_central(mt, rt, Lt)).inertia().numpy()
    np.testing.assert_allclose(np.diag(I), [m * r**2 / 2, m * (3 * r**2 + L**2) / 12, m * (3 * r**2 + L**2) / 12])
    # parallel axis about the origin
    I0 = _lump(mt, c, cylinder_central(mt, rt, Lt)).inertia(torch.zeros(3, dtype=torch.float64)).numpy()
    assert I0[1, 1] == pytest.approx(m * (3 * r**2 + L**2) / 12 + m * 0.09)
    Id = _lump(mt, c, disc_central(mt, rt)).inertia().numpy()
    np.testing.assert_allclose(np.diag(Id), [m * r**2 / 2, m * r**2 / 4, m * r**2 / 4])


# ---- Lamb's k-factors ---------------------------------------------------------

def lamb_by_quadrature(a: float, b: float) -> tuple[float, float, float]:
    """α0, β0 from their defining integrals (Lamb §373), then k1, k2, k'."""
    alpha0 = a * b * b * quad(lambda l: 1 / ((a * a + l) ** 1.5 * (b * b + l)), 0, np.inf, epsabs=0, epsrel=1e-12)[0]
    beta0 = a * b * b * quad(lambda l: 1 / ((a * a + l) ** 0.5 * (b * b + l) ** 2), 0, np.inf,
                             epsabs=0, epsrel=1e-12)[0]
    e2 = 1 - (b / a) ** 2
    k1 = alpha0 / (2 - alpha0)
    k2 = beta0 / (2 - beta0)
    kp = e2**2 * (beta0 - alpha0) / ((2 - e2) * (2 * e2 - (2 - e2) * (beta0 - alpha0)))
    return k1, k2, kp


@pytest.mark.parametrize("ratio", [1.05, 1.2, 1.5, 2.0, 4.0, 6.98, 10.0, 50.0])
def test_lamb_factors_match_quadrature(ratio):
    e = math.sqrt(1 - 1 / ratio**2)
    k = [float(x) for x in lamb_k_factors(e)]
    np.testing.assert_allclose(k, lamb_by_quadrature(ratio, 1.0), rtol=1e-6, atol=1e-9)


def test_lamb_factors_tabulated_and_limits():
    # Lamb, Hydrodynamics (6th ed.) §373, table of k1, k2, k' against a/b (3 decimals)
    table = {
        1.50: (0.305, 0.621, 0.094), 2.00: (0.209, 0.702, 0.240), 2.99: (0.122, 0.803, 0.465),
        3.99: (0.082, 0.860, 0.608), 6.01: (0.045, 0.918, 0.764), 9.97: (0.021, 0.960, 0.883),
    }
    for ratio, expected in table.items():
        got = [float(x) for x in lamb_k_factors(math.sqrt(1 - 1 / ratio**2))]
        assert got == pytest.approx(expected, abs=2.5e-3), ratio
    # sphere: k1 = k2 = 1/2, k' = 0
    assert [float(x) for x in lamb_k_factors(0.0)] == pytest.approx([0.5, 0.5, 0.0], abs=1e-15)
    # series and closed form agree across the switch at e = 0.5
    lo = [float(x) for x in lamb_k_factors(0.5 - 1e-9)]
    hi = [float(x) for x in lamb_k_factors(0.5 + 1e-9)]
    np.testing.assert_allclose(lo, hi, rtol=1e-7)


def test_spheroid_added_mass_matrix():
    L, D, rho = 1.6, 0.19, 1027.0
    M = spheroid_added_mass(L, D, rho).numpy()
    a, b = L / 2, D / 2
    k1, k2, kp = lamb_by_quadrature(a, b)
    m_f = 4 / 3 * math.pi * rho * a * b * b
    I_f = 4 / 15 * math.pi * rho * a * b * b * (a * a + b * b)
    np.testing.assert_allclose(np.diag(M), [k1 * m_f, k2 * m_f, k2 * m_f, 0, kp * I_f, kp * I_f], rtol=1e-6)
    assert np.count_nonzero(M - np.diag(np.diag(M))) == 0
    # gradients through the eccentricity, also near the sphere
    for LD in ((1.6, 0.19), (0.2, 0.19)):
        x = torch.tensor(LD, dtype=torch.float64, requires_grad=True)
        assert torch.autograd.gradcheck(lambda x: torch.diagonal(spheroid_added_mass(x[0], x[1])), (x,))
