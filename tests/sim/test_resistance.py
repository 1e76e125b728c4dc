"""Engineering hull resistance (core/sim/resistance.py, kernel `resistance_terms`).

Closed forms (a disc facing the flow, a cylinder aligned with it), a per-face NumPy sum
written here, the hand-derived Jacobians against the torch reference's autograd and
central differences, gradcheck of the torch wrappers, and the legacy path unchanged.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import torch

from core.errors import InputError
from core.physics import ENGINEERING, PAPER, SEAWATER_KINEMATIC_VISCOSITY, Hydro
from core.sim import _native, reference
from core.sim.hydro import hydro_wrench
from core.sim.resistance import (
    appendage_wrench,
    hull_resistance_wrench,
    hull_surge_wrench,
    resistance_at_speed,
    resistance_coefficients,
    resistance_params,
    resistance_terms,
    unit_surge_terms,
)
from tests.sim.conftest import random_mesh, random_nu

RHO = 1027.0
ENG = ENGINEERING.hydro
# a wide blunt window (every face between 10° and 80° off the flow is in the smoothstep),
# so random meshes exercise w' in the Jacobian checks
WIDE = dataclasses.replace(ENG, blunt_full_deg=10.0, blunt_zero_deg=80.0)


def cylinder(length: float, radius: float, n: int, caps: bool = True):
    """Closed (or open) n-gon prism along x, nose face at x = 0, outward normals."""
    ang = 2 * np.pi * np.arange(n) / n
    ring = np.stack([np.cos(ang), np.sin(ang)], 1) * radius
    front = np.c_[np.zeros(n), ring]
    back = np.c_[np.full(n, -length), ring]
    verts = [front, back]
    faces = []
    j, jn = np.arange(n), (np.arange(n) + 1) % n
    faces.append(np.stack([j, n + j, n + jn], 1))
    faces.append(np.stack([j, n + jn, jn], 1))
    if caps:
        verts += [[[0.0, 0, 0]], [[-length, 0, 0]]]
        c0, c1 = 2 * n, 2 * n + 1
        faces.append(np.stack([np.full(n, c0), jn, j], 1))  # nose cap, normal +x
        faces.append(np.stack([np.full(n, c1), n + j, n + jn], 1))  # base cap, normal -x
    x = np.vstack(verts).astype(np.float64)
    f = np.vstack(faces).astype(np.int64)
    # orient outward: the signed volume must be positive
    a, b, c = x[f[:, 0]], x[f[:, 1]], x[f[:, 2]]
    if caps and np.einsum("ij,ij->i", a, np.cross(b, c)).sum() < 0:
        f = f[:, ::-1].copy()
    return x, f


def ittc(U, L, D):
    """C_F (1+k) by hand: ITTC 1957 and Hoerner's body-of-revolution form factor."""
    re = U * L / SEAWATER_KINEMATIC_VISCOSITY
    x = D / L
    return 0.075 / (math.log10(re) - 2) ** 2 * (1 + 1.5 * x**1.5 + 7 * x**3)


def per_face_numpy(x, faces, nu, cg, rho, hy):
    """The three terms [3, 6] written out here per face (independent of the kernel and reference)."""
    m0, m1 = math.cos(math.radians(hy.blunt_zero_deg)), math.cos(math.radians(hy.blunt_full_deg))
    eps = hy.resistance_v_eps
    out = np.zeros((3, 6))
    for tri in faces:
        a, b, c = x[tri]
        cr = np.cross(b - a, c - a)
        area, n = np.linalg.norm(cr) / 2, cr / np.linalg.norm(cr)
        r = (a + b + c) / 3 - cg
        u = -(nu[:3] + np.cross(nu[3:], r))
        ut = u - u.dot(n) * n
        forces = [0.5 * rho * area * math.sqrt(ut.dot(ut) + eps**2) * ut]
        cn = n.dot(u) / math.sqrt(u.dot(u) + eps**2)
        for sign in (-1.0, 1.0):
            s = min(max((sign * cn - m0) / (m1 - m0), 0.0), 1.0)
            forces.append(sign * 0.5 * rho * area * u.dot(u) * (3 * s * s - 2 * s**3) * n)
        for t, f in enumerate(forces):
            out[t, :3] += f
            out[t, 3:] += np.cross(r, f)
    return out


# ---- closed forms --------------------------------------------------------------------------

@pytest.mark.parametrize("U", [0.5, 2.5])
def test_flat_disc_facing_the_flow_gets_the_stated_pressure_coefficients(U):
    """A thin two-sided disc (normal +x) moving at U along +x: the front face's force is
    C_p,front ½ρAU², the rear face's |C_pb| ½ρAU², both along −x; no friction (u_t = 0)."""
    x, f = cylinder(1e-4, 0.1, 64)
    caps = f[-128:]  # the two caps only: a zero-thickness disc
    area = 0.5 * 64 * 0.1**2 * math.sin(2 * math.pi / 64)  # the 64-gon
    nu = np.array([U, 0, 0, 0, 0, 0.0])
    terms = resistance_terms(x, caps, nu, np.zeros(3), RHO, ENG).numpy()
    q = 0.5 * RHO * U**2
    assert terms[1, 0] == pytest.approx(-q * area, rel=1e-12)  # front: unit C_p on A
    assert terms[2, 0] == pytest.approx(-q * area, rel=1e-12)  # base: unit |C_pb| on A
    assert np.abs(terms[0]).max() < 1e-12  # no tangential flow, no friction
    w = hull_resistance_wrench(x, caps, nu, np.zeros(3), RHO, ENG, 1.0, 0.2).numpy()
    assert w[0] == pytest.approx(-(ENG.front_cp + ENG.base_cp) * q * area, rel=1e-12)
    assert ENG.front_cp == 0.8 and ENG.base_cp == 0.15
    assert np.abs(w[1:]).max() < 1e-9 * q * area
    # each face alone: the front face carries C_p,front, the rear face |C_pb|
    normals_x = np.cross(x[caps[:, 1]] - x[caps[:, 0]], x[caps[:, 2]] - x[caps[:, 0]])[:, 0]
    for side, cp in ((normals_x > 0, ENG.front_cp), (normals_x < 0, ENG.base_cp)):
        w = hull_resistance_wrench(x, caps[side], nu, np.zeros(3), RHO, ENG, 1.0, 0.2).numpy()
        assert w[0] == pytest.approx(-cp * q * area, rel=1e-12)


def test_aligned_cylinder_friction_is_half_rho_S_C_U2():
    """Closed cylinder aligned with the flow: side friction ½ρ S_side C U² with C = ITTC-57 ×
    Hoerner by hand, plus the flat caps' pressure (0.8 + 0.15) ½ρ A_cap U²; nothing else."""
    L, R, n, U = 1.6, 0.095, 48, 2.5
    x, f = cylinder(L, R, n)
    side = n * 2 * R * math.sin(math.pi / n) * L
    cap = 0.5 * n * R**2 * math.sin(2 * math.pi / n)
    nu = np.array([U, 0, 0, 0, 0, 0.0])
    cg = np.array([-L / 2, 0.0, 0.0])
    w = hull_resistance_wrench(x, f, nu, cg, RHO, ENG, L, 2 * R).numpy()
    q = 0.5 * RHO * U**2
    expected = q * side * ittc(U, L, 2 * R) + (0.8 + 0.15) * q * cap
    assert -w[0] == pytest.approx(expected, rel=1e-12)
    assert np.abs(w[1:]).max() < 1e-10 * expected
    terms = resistance_terms(x, f, nu, cg, RHO, ENG).numpy()
    assert -terms[0, 0] == pytest.approx(q * side, rel=1e-12)


def test_friction_follows_the_tangential_flow_only():
    """Side faces of an open cylinder in pure cross flow: u_t = u − (u·n)n, so the friction
    sums to ½ρ U² Σ A |sin θ| sin θ (−e_y)-weighted… checked against the NumPy per-face sum,
    and is zero along the axis."""
    x, f = cylinder(1.0, 0.1, 32, caps=False)
    nu = np.array([0.0, 1.2, 0.0, 0, 0, 0])
    terms = resistance_terms(x, f, nu, np.zeros(3), RHO, ENG).numpy()
    np.testing.assert_allclose(terms, per_face_numpy(x, f, nu, np.zeros(3), RHO, ENG), rtol=1e-12, atol=1e-12)
    assert abs(terms[0, 0]) < 1e-12 and terms[0, 1] < 0


def test_itttc_line_values():
    """C_F at Re = 1e6 and 1e7 by the formula (ITTC 1957): 0.075/16 and 0.075/25; form factor at D/L = 0.1."""
    c = resistance_coefficients(1e6 * SEAWATER_KINEMATIC_VISCOSITY, 1.0, 1e-9, ENG).numpy()
    assert c[0] == pytest.approx(0.075 / 16, rel=1e-9)
    c = resistance_coefficients(1e7 * SEAWATER_KINEMATIC_VISCOSITY, 1.0, 0.1, ENG).numpy()
    assert c[0] == pytest.approx(0.075 / 25 * (1 + 1.5 * 0.1**1.5 + 7e-3), rel=1e-12)
    assert list(c[1:]) == [0.8, 0.15]


# ---- kernel vs independent sums, reference, autograd, differences -------------------------------

@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("hy", [ENG, WIDE], ids=["engineering", "wide"])
def test_kernel_matches_numpy_and_reference(seed, hy):
    x, f = random_mesh(seed)
    nu, cg = random_nu(seed), np.array([0.1, -0.05, 0.2])
    k = _native.resistance_terms(x, f, nu, cg, RHO, resistance_params(hy))[0]
    scale = np.abs(k).max()
    np.testing.assert_allclose(k, per_face_numpy(x, f, nu, cg, RHO, hy), rtol=0, atol=1e-12 * scale)
    ref = reference.resistance_terms(torch.tensor(x), f, torch.tensor(nu), torch.tensor(cg), RHO,
                                     resistance_params(hy)).numpy()
    np.testing.assert_allclose(k, ref, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("seed", [0, 3])
@pytest.mark.parametrize("hy", [ENG, WIDE], ids=["engineering", "wide"])
def test_jacobians_match_reference_autograd(seed, hy):
    x, f = random_mesh(seed)
    nu, cg = random_nu(seed), np.array([0.1, -0.05, 0.2])
    _, j_nu, j_v, j_cg = _native.resistance_terms(x, f, nu, cg, RHO, resistance_params(hy))
    X, N, C = (torch.tensor(a, requires_grad=True) for a in (x, nu, cg))
    w = reference.resistance_terms(X, f, N, C, RHO, resistance_params(hy))
    for t in range(3):
        for i in range(6):
            gx, gn, gc = torch.autograd.grad(w[t, i], (X, N, C), retain_graph=True)
            sc = max(np.abs(j_v[t]).max(), np.abs(j_nu[t]).max(), 1.0)
            np.testing.assert_allclose(j_v[t, i], gx.numpy(), rtol=0, atol=1e-10 * sc)
            np.testing.assert_allclose(j_nu[t, i], gn.numpy(), rtol=0, atol=1e-10 * sc)
            np.testing.assert_allclose(j_cg[t, i], gc.numpy(), rtol=0, atol=1e-10 * sc)


def test_jacobians_match_central_differences():
    hy = WIDE
    x, f = random_mesh(5)
    nu, cg = random_nu(5), np.array([0.1, -0.05, 0.2])
    p = resistance_params(hy)
    _, j_nu, j_v, j_cg = _native.resistance_terms(x, f, nu, cg, RHO, p)
    h = 1e-6

    def val(xx, nn, cc):
        return _native.resistance_terms(xx, f, nn, cc, RHO, p)[0]

    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        fd = (val(x, nu + e, cg) - val(x, nu - e, cg)) / (2 * h)
        np.testing.assert_allclose(j_nu[:, :, k], fd, rtol=1e-6, atol=1e-6 * np.abs(j_nu).max())
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        fd = (val(x, nu, cg + e) - val(x, nu, cg - e)) / (2 * h)
        np.testing.assert_allclose(j_cg[:, :, k], fd, rtol=1e-6, atol=1e-6 * np.abs(j_cg).max())
    for vi in (0, 4, 9):
        for k in range(3):
            e = np.zeros_like(x)
            e[vi, k] = h
            fd = (val(x + e, nu, cg) - val(x - e, nu, cg)) / (2 * h)
            np.testing.assert_allclose(j_v[:, :, vi, k], fd, rtol=1e-6, atol=1e-6 * np.abs(j_v).max())


def test_gradcheck_terms_and_hull_wrench():
    x, f = random_mesh(7, n_vertices=8, n_faces=10)
    X = torch.tensor(x, requires_grad=True)
    N = torch.tensor(random_nu(7), requires_grad=True)
    C = torch.tensor([0.1, -0.05, 0.2], dtype=torch.float64, requires_grad=True)
    R = torch.tensor(RHO, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(lambda a, b, c, r: resistance_terms(a, f, b, c, r, WIDE), (X, N, C, R))
    Lt = torch.tensor(1.3, dtype=torch.float64, requires_grad=True)
    Dt = torch.tensor(0.2, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(
        lambda a, b, c, r, L, D: hull_resistance_wrench(a, f, b, c, r, WIDE, L, D), (X, N, C, R, Lt, Dt))


def test_gradcheck_appendage_wrench():
    N = torch.tensor(random_nu(2), requires_grad=True)
    C = torch.tensor([-0.8, 0.0, 0.02], dtype=torch.float64, requires_grad=True)
    P = torch.tensor([[-1.6, 0, 0], [-0.5, 0.12, 0.0]], dtype=torch.float64, requires_grad=True)
    D = torch.tensor([0.1, 0.14], dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(lambda n, c, p, d: appendage_wrench(n, c, p, d, RHO, 0.9), (N, C, P, D))


def test_appendage_point_drag_closed_form():
    """A T200 (0.100 m body) at 1.5 m/s surge: ½ρ C_D (π d²/4) U² along −x, its moment (p − cg) × F."""
    cg = np.array([-0.8, 0.0, 0.02])
    pos = np.array([[-0.5, 0.12, -0.1]])
    w = appendage_wrench(np.array([1.5, 0, 0, 0, 0, 0.0]), cg, pos, [0.1], RHO, ENG.appendage_cd).numpy()
    f = 0.5 * RHO * 0.9 * math.pi / 4 * 0.01 * 1.5**2
    np.testing.assert_allclose(w[:3], [-f, 0, 0], rtol=1e-10)
    np.testing.assert_allclose(w[3:], np.cross(pos[0] - cg, [-f, 0, 0]), rtol=1e-10, atol=1e-14)


# ---- trim scaling, copies, legacy path ---------------------------------------------------------

def test_surge_scaling_matches_the_direct_wrench(hull):
    """F(U) = U² Σ C_t(U) W_t(1 m/s): the trim's scaling reproduces the direct call."""
    unit = resistance_terms(hull.vertices, hull.faces, np.array([1.0, 0, 0, 0, 0, 0]), hull.cg, RHO, ENG)
    for U in (0.3, 1.7, 3.1):
        direct = hull_resistance_wrench(hull.vertices, hull.faces, np.array([U, 0, 0, 0, 0, 0.0]), hull.cg, RHO,
                                        ENG, hull.length, hull.diameter)
        scaled = resistance_at_speed(unit, torch.tensor(U, dtype=torch.float64),
                                     torch.tensor(hull.length, dtype=torch.float64),
                                     torch.tensor(hull.diameter, dtype=torch.float64), ENG)
        np.testing.assert_allclose(scaled.numpy(), direct.numpy(), rtol=1e-10, atol=1e-10 * abs(float(direct[0])))


def test_copies_match_single_and_carry_rows(hull):
    nu = np.array([1.0, 0, 0, 0, 0, 0])
    X = torch.tensor(hull.vertices).expand(3, -1, -1).clone().requires_grad_(True)
    C = torch.tensor(hull.cg).expand(3, -1).clone().requires_grad_(True)
    w = resistance_terms(X, hull.faces, nu, C, RHO, ENG)
    single = resistance_terms(hull.vertices, hull.faces, nu, hull.cg, RHO, ENG)
    np.testing.assert_array_equal(w[1].detach().numpy(), single.numpy())
    (g,) = torch.autograd.grad(w[1, 0, 0] + w[2, 0, 4], X)
    X1 = torch.tensor(hull.vertices, requires_grad=True)
    (g0,) = torch.autograd.grad(resistance_terms(X1, hull.faces, nu, hull.cg, RHO, ENG)[0, 0], X1)
    assert torch.all(g[0] == 0)
    np.testing.assert_allclose(g[1].numpy(), g0.numpy(), rtol=1e-12, atol=1e-15)
    with pytest.raises(InputError, match="identical"):
        resistance_terms(X + torch.rand_like(X), hull.faces, nu, C, RHO, ENG)


def test_paper_hydro_is_the_curves_wrench_unchanged(hull):
    """The paper preset has no engineering terms: hull_resistance_wrench is hydro_wrench, bit for bit."""
    nu = random_nu(1)
    a = hull_resistance_wrench(hull.vertices, hull.faces, nu, hull.cg, RHO, PAPER.hydro, 1.6, 0.19)
    b = hydro_wrench(hull.vertices, hull.faces, nu, hull.cg, RHO, PAPER.hydro.curves)
    assert torch.equal(a, b)


def test_streamlined_hull_pressure_share_is_small(hull):
    """On the REMUS-like Myring hull the blunt-face terms (rounded nose tip only) stay under 5 %
    of the drag: the form factor carries the streamlined body's pressure drag."""
    nu = np.array([2.5, 0, 0, 0, 0, 0.0])
    terms = resistance_terms(hull.vertices, hull.faces, nu, hull.cg, RHO, ENG)
    c = resistance_coefficients(2.5, hull.length, hull.diameter, ENG)
    parts = -(c[:, None] * terms)[:, 0]
    assert float(parts[1] + parts[2]) < 0.05 * float(parts.sum())
    assert float(parts[2]) == 0.0  # the pointed tail has no aft-facing blunt face


def test_bad_input_names_the_field():
    with pytest.raises(InputError, match="hydro.front_cp"):
        Hydro(front_cp=-1.0)
    with pytest.raises(InputError, match="hydro.blunt_zero_deg"):
        Hydro(blunt_full_deg=20.0, blunt_zero_deg=10.0)
    with pytest.raises(InputError, match="hydro.kinematic_viscosity_m2s"):
        Hydro(kinematic_viscosity_m2s=0.0)
    x, f = random_mesh(0)
    with pytest.raises(InputError, match="^params"):
        _ = _native  # the kernel validates its params too
        from core.sim.hydro import _native_call
        _native_call(_native.resistance_terms, x, f, np.zeros(6), np.zeros(3), RHO, np.array([1e-6, 0.9, 0.5]))
    with pytest.raises(InputError, match="diameters"):
        appendage_wrench(np.zeros(6), np.zeros(3), np.zeros((2, 3)), [0.1], RHO, 0.9)


def test_hull_surge_wrench_paper_is_todays_trim_bit_for_bit(hull):
    """Paper preset: U² × the unit curves wrench, exactly what core.sim.trim.trim_residual uses today."""
    from core.sim.trim import unit_surge_wrench

    X = torch.tensor(hull.vertices).expand(2, -1, -1).clone()
    C = torch.tensor(hull.cg).expand(2, -1).clone()
    unit = unit_surge_terms(X, hull.faces, C, RHO, PAPER.hydro)
    today = unit_surge_wrench(X, hull.faces, C, RHO, PAPER.hydro.curves)
    speed = torch.tensor([0.7, 1.9], dtype=torch.float64)
    got = hull_surge_wrench(unit, speed, torch.tensor([1.6, 1.6]), torch.tensor([0.19, 0.19]), PAPER.hydro)
    assert torch.equal(got, speed[:, None] ** 2 * today)


def test_hull_surge_wrench_engineering_matches_direct_calls(hull):
    """Engineering preset with one exposed thruster: the trim pieces reproduce the direct wrench
    (hull_resistance_wrench + appendage_wrench) at three speeds, gradients flowing to the copies."""
    pos = torch.tensor([[[-1.65, 0.0, 0.0]]], dtype=torch.float64).expand(2, 1, 3)
    X = torch.tensor(hull.vertices).expand(2, -1, -1).clone().requires_grad_(True)
    C = torch.tensor(hull.cg).expand(2, -1).clone()
    unit = unit_surge_terms(X, hull.faces, C, RHO, ENG, pos, [0.1])
    for U in (0.4, 1.5, 2.8):
        nu = np.array([U, 0, 0, 0, 0, 0.0])
        direct = (hull_resistance_wrench(hull.vertices, hull.faces, nu, hull.cg, RHO, ENG, 1.6, 0.19)
                  + appendage_wrench(nu, hull.cg, pos[0], [0.1], RHO, ENG.appendage_cd))
        f64 = dict(dtype=torch.float64)
        got = hull_surge_wrench(unit, torch.tensor([U, U], **f64), torch.tensor([1.6, 1.6], **f64),
                                torch.tensor([0.19, 0.19], **f64), ENG)
        np.testing.assert_allclose(got[1].detach().numpy(), direct.numpy(), rtol=1e-9, atol=1e-12)
    (g,) = torch.autograd.grad(got[1, 0], X)
    assert torch.all(g[0] == 0) and torch.any(g[1] != 0)


@pytest.mark.parametrize("hy", [ENG, PAPER.hydro, dataclasses.replace(ENG, per_triangle=True, form_factor="none")],
                         ids=["engineering", "paper", "mixed"])
def test_native_rollout_wrench_matches_torch(hull, hy):
    """`_native.engineering_wrench_value` (for the C++ rollout) equals hull_resistance_wrench +
    appendage_wrench at a general ν with two exposed thrusters."""
    from core.sim.resistance import resistance_array

    nu = random_nu(4)
    pos = np.array([[-1.65, 0.0, 0.0], [-0.4, 0.1, 0.05]])
    dia = np.array([0.1, 0.14])
    got = _native.engineering_wrench_value(hull.vertices, hull.faces, nu, hull.cg, RHO, hy.curves.as_array(),
                                           resistance_array(hy, 1.6, 0.19), pos, dia)
    want = hull_resistance_wrench(hull.vertices, hull.faces, nu, hull.cg, RHO, hy, 1.6, 0.19)
    if hy.appendage_cd > 0:
        want = want + appendage_wrench(nu, hull.cg, pos, dia, RHO, hy.appendage_cd)
    np.testing.assert_allclose(got, want.numpy(), rtol=1e-12, atol=1e-12 * np.abs(got).max())
    if hy is PAPER.hydro:  # the paper path is the legacy kernel, bit for bit
        assert np.array_equal(got, _native.hydro_wrench_value(hull.vertices, hull.faces, nu, hull.cg, RHO,
                                                              hy.curves.as_array()))
