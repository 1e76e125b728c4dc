"""Hull-sizing rules of core.physics.HullRules: finite-length buckling with a knockdown,
hemispherical end caps, and the legacy rule unchanged (docs/model.md §Hull)."""
from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from geometry_fixtures import chain, remus_theta

from core.errors import InputError
from core.geometry.hull import (
    buckling_thickness,
    design_pressure,
    end_cap_thickness,
    finite_length_buckling_thickness,
    governing_criterion,
    hemispherical_cap_thickness,
    wall_thickness,
    windenburg_trilling_pressure,
    zoelly_pressure,
)
from core.geometry.vehicle import assemble
from core.physics import ENGINEERING, PAPER, HullRules

FINITE = HullRules(buckling="finite_length", knockdown=1.0)
P_1000 = 1027.0 * 9.80665 * 1000.0 * 1.5  # design pressure at 1000 m, by hand


def _hand_wt_thickness(P: float, D: float, L: float, E: float, nu: float) -> float:
    """Windenburg–Trilling solved for t by bisection on P_cr(t) − P, plain floats (independent of the Newton)."""
    def p_cr(t: float) -> float:
        return 2.42 * E * (t / D) ** 2.5 / ((1 - nu**2) ** 0.75 * (L / D - 0.45 * (t / D) ** 0.5))
    lo, hi = 1e-9 * D, 0.25 * D
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if p_cr(mid) < P else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("length, thinner", [(1.0, 0.1885), (0.5, 0.3897)])
def test_audit_figures_d300_aluminium_at_1000m(catalog, length, thinner):
    """The audit: 0.3 m diameter × 1 m (0.5 m) at 1000 m, finite-length wall ≈ 18 % (38 %) thinner."""
    al = catalog.hull_material("al6061_t6")
    E, nu = al.youngs_modulus_pa, al.poisson_ratio
    t_long = float(wall_thickness(1000.0, 0.15, al))
    t_fin = float(wall_thickness(1000.0, 0.15, al, length=length, rules=FINITE))
    t_hand_long = 0.3 * (P_1000 * (1 - nu**2) / (2 * E)) ** (1 / 3)  # Bresse/Bryan
    t_hand_wt = _hand_wt_thickness(P_1000, 0.3, length, E, nu)
    assert t_long == pytest.approx(t_hand_long, rel=1e-12)
    assert t_fin == pytest.approx(t_hand_wt, rel=1e-4)  # soft max/min add < 1e-4 this far from a tie
    assert 1 - t_fin / t_long == pytest.approx(thinner, abs=1e-3)
    assert P_1000 * 0.15 / t_fin < al.yield_strength_pa  # buckling still governs
    assert governing_criterion(1000.0, 0.15, al, length=length, rules=FINITE) == "buckling"


@pytest.mark.parametrize("r, L, depth, k", [(0.15, 1.0, 1000, 1.0), (0.1, 0.3, 200, 0.8), (0.5, 3.0, 3000, 0.6),
                                            (0.05, 20.0, 50, 0.8), (0.3, 0.05, 6000, 1.0)])
def test_windenburg_trilling_root_reproduces_the_pressure(catalog, r, L, depth, k):
    """k · P_WT(t) = P at the returned t, to 1e-10 (direct re-derivation), across short and long tubes."""
    ti = catalog.hull_material("ti6al4v")
    P = float(design_pressure(depth))
    t = finite_length_buckling_thickness(P / k, r, L, ti.youngs_modulus_pa, ti.poisson_ratio)
    assert k * float(windenburg_trilling_pressure(t, r, L, ti.youngs_modulus_pa, ti.poisson_ratio)) == \
        pytest.approx(P, rel=1e-10)
    D = 2 * r  # and the formula itself, written out by hand
    td = float(t) / D
    by_hand = 2.42 * ti.youngs_modulus_pa * td**2.5 / ((1 - ti.poisson_ratio**2) ** 0.75 * (L / D - 0.45 * td**0.5))
    assert k * by_hand == pytest.approx(P, rel=1e-10)


def test_long_vessel_limit_is_the_long_tube_wall(catalog):
    """Past the critical length the wall is the long-tube wall (with the same knockdown), exactly in the limit;
    it grows with L and never exceeds the long tube."""
    al = catalog.hull_material("al6061_t6")
    rules = HullRules(buckling="finite_length", knockdown=0.8)
    long_rules = HullRules(buckling="long_tube", knockdown=0.8)
    t_long = float(wall_thickness(600.0, 0.15, al, rules=long_rules))
    assert t_long == pytest.approx(float(buckling_thickness(design_pressure(600.0) / 0.8, 0.15, al.youngs_modulus_pa,
                                                            al.poisson_ratio)), rel=1e-15)
    t_far = float(wall_thickness(600.0, 0.15, al, length=1e4, rules=rules))
    assert t_long <= t_far <= t_long * (1 + 1e-6)  # ε²/2|Δ| of the soft max with the (thinner) yield wall
    Ls = np.geomspace(0.05, 200.0, 200)
    t = np.array([float(wall_thickness(600.0, 0.15, al, length=L, rules=rules)) for L in Ls])
    assert np.all(np.diff(t) > 0)
    assert np.all(t <= t_long * (1 + 1e-6))  # never thicker than the long tube (to the yield soft max)
    # the crossover sits at the critical length where W–T meets Bresse: L_c ≈ 1.18 D (D/t)^½ (ν = 0.33)
    t_c = t_long
    Lc = 0.3 * (1.21 * (1 - al.poisson_ratio**2) ** 0.25 * (0.3 / t_c) ** 0.5 + 0.45 * (t_c / 0.3) ** 0.5)
    below = float(wall_thickness(600.0, 0.15, al, length=0.5 * Lc, rules=rules))
    above = float(wall_thickness(600.0, 0.15, al, length=2.0 * Lc, rules=rules))
    assert below < 0.99 * t_long and above == pytest.approx(t_long, rel=1e-5)


def test_yield_governs_short_wide_vessels(catalog):
    """A short, wide vessel at 1000 m and a very short one: the hoop-stress wall governs (to the 0.1 % smoothing)."""
    al = catalog.hull_material("al6061_t6")
    for r, L in ((0.5, 0.5), (0.15, 0.05)):
        t = float(wall_thickness(1000.0, r, al, length=L, rules=FINITE))
        t_yield = P_1000 * r / al.yield_strength_pa
        assert t_yield <= t <= t_yield * (1 + 1e-3)
        assert governing_criterion(1000.0, r, al, length=L, rules=FINITE) == "yield"
    # the long tube would have been buckling-governed and thicker at r = 0.15
    assert float(wall_thickness(1000.0, 0.15, al)) > 1.5 * float(wall_thickness(1000.0, 0.15, al, length=0.05,
                                                                                 rules=FINITE))


def test_knockdown_thickens_the_buckling_wall(catalog):
    al = catalog.hull_material("al6061_t6")
    t1 = float(wall_thickness(1000.0, 0.15, al, length=1.0, rules=FINITE))
    t08 = float(wall_thickness(1000.0, 0.15, al, length=1.0, rules=HullRules(buckling="finite_length", knockdown=0.8)))
    assert 0.8 * float(windenburg_trilling_pressure(t08, 0.15, 1.0, al.youngs_modulus_pa, al.poisson_ratio)) == \
        pytest.approx(P_1000, rel=1e-4)
    assert t08 / t1 == pytest.approx(0.8 ** -0.4, rel=2e-3)  # t ∝ P^0.4 when the 0.45 term is small


def test_hemispherical_cap_thickness_membrane_and_zoelly(catalog):
    al = catalog.hull_material("al6061_t6")
    r, E, nu = 0.15, al.youngs_modulus_pa, al.poisson_ratio
    # k_s = 1: membrane governs, t = P r / (2 σ_y)
    t = float(hemispherical_cap_thickness(1000.0, r, al, knockdown=1.0))
    assert t == pytest.approx(P_1000 * r / (2 * al.yield_strength_pa), rel=1e-5)
    assert t >= P_1000 * r / (2 * al.yield_strength_pa)
    # k_s = 0.14 (SP-8032): Zoelly governs, k_s · 2E/√(3(1−ν²)) (t/r)² = P
    t = float(hemispherical_cap_thickness(1000.0, r, al, knockdown=0.14))
    assert 0.14 * float(zoelly_pressure(t, r, E, nu)) == pytest.approx(P_1000, rel=1e-4)
    assert 0.14 * 2 * E / math.sqrt(3 * (1 - nu**2)) * (t / r) ** 2 >= P_1000 * (1 - 1e-12)


def _vehicle(catalog, rules, theta=None, **kw):
    topo = chain(2, batteries=((1, 4),), bay_segment=2)
    return assemble(topo, theta or remus_theta(), depth_m=1000.0, catalog=catalog, hull_rules=rules, **kw)


@pytest.mark.parametrize("mass_model", ["mesh", "frusta"])
def test_hemispherical_caps_mass_volume_and_fit_in_assemble(catalog, mass_model):
    """Two domes of the vessel's outer radius: mass ρ(2/3)π(r³ − (r−t)³) each, sealed volume (2/3)π r³ each,
    no segment length taken, one fit row per dome (r ≤ nose length, √2 r ≤ tail length)."""
    al = catalog.hull_material()
    th = remus_theta()
    r = th["iface0.radius"]
    rules = HullRules(buckling="long_tube", end_caps="hemispherical", cap_knockdown=0.25)
    flat = _vehicle(catalog, HullRules(), mass_model=mass_model)
    hemi = _vehicle(catalog, rules, mass_model=mass_model)
    t = float(hemispherical_cap_thickness(1000.0, r, al, knockdown=0.25))
    one = al.density_kg_m3 * 2 / 3 * math.pi * (r**3 - (r - t) ** 3)
    assert float(hemi.part_masses["end_caps"]) == pytest.approx(2 * one, rel=1e-12)
    thin = al.density_kg_m3 * 2 * math.pi * r**2 * t  # thin-shell 2π r² t ρ, within t/r
    assert abs(one / thin - 1) < t / r
    assert float(hemi.volume - flat.volume) == pytest.approx(2 * 2 / 3 * math.pi * r**3, rel=1e-12)
    assert float(hemi.part_masses["shell"]) == float(flat.part_masses["shell"])  # same long-tube walls
    # the flat caps take their thickness from the segments; the domes take none
    i1, i2 = flat.fit_names.index("seg1.length"), flat.fit_names.index("seg2.length")
    tf = float(end_cap_thickness(1000.0, r - float(flat.wall_thickness[0]), al))
    assert float(flat.fit[i1] - hemi.fit[i1]) == pytest.approx(tf, rel=1e-9)
    assert float(flat.fit[i2] - hemi.fit[i2]) == pytest.approx(tf, rel=1e-9)
    assert hemi.fit_names[-2:] == ("seg1.cap_front", "seg2.cap_back")
    assert float(hemi.fit[-2]) == pytest.approx(r - th["seg0.length"], rel=1e-12)
    assert float(hemi.fit[-1]) == pytest.approx(math.sqrt(2) * r - th["seg3.length"], rel=1e-12)
    assert len(flat.fit) == len(hemi.fit) - 2
    # flat / hemispherical cap mass (the audit: ~2.7×)
    ratio = float(flat.part_masses["end_caps"] / hemi.part_masses["end_caps"])
    a = r - float(flat.wall_thickness[0])
    assert ratio == pytest.approx(math.pi * a**2 * tf / (2 / 3 * math.pi * (r**3 - (r - t) ** 3)), rel=1e-12)
    assert 2.5 < ratio < 3.2
    # buoyancy centre: the domes sit symmetric about the vessel only if it is; check the first moment instead
    x_front = 0.0 - th["seg0.length"]
    x_back = x_front - th["seg1.length"] - th["seg2.length"]
    vd = 2 / 3 * math.pi * r**3
    first = float(hemi.volume * hemi.cb[0] - flat.volume * flat.cb[0])
    assert first == pytest.approx(vd * (x_front + 3 * r / 8) + vd * (x_back - 3 * r / 8), rel=1e-10)


def test_engineering_rules_in_assemble_use_the_vessel_length(catalog):
    """Each hull segment of a run is sized for the run's length + a third of each head's depth."""
    al = catalog.hull_material()
    th = remus_theta()
    v = _vehicle(catalog, ENGINEERING.hull)
    r = th["iface0.radius"]
    L = th["seg1.length"] + th["seg2.length"] + 2 * r / 3
    want = float(wall_thickness(1000.0, r, al, length=L, rules=ENGINEERING.hull))
    np.testing.assert_allclose(v.wall_thickness.numpy(), [want, want], rtol=1e-12)
    # this slender vessel (L/D ≈ 4.8) is near the long-tube regime, where the knockdown 0.8 thickens the wall
    assert want > float(_vehicle(catalog, PAPER.hull).wall_thickness[0])
    assert want != float(wall_thickness(1000.0, r, al, length=L - 2 * r / 3, rules=ENGINEERING.hull))


def test_default_rules_are_todays_rules_bit_for_bit(catalog):
    al = catalog.hull_material()
    r = torch.tensor([0.05, 0.15, 0.4], dtype=torch.float64)
    for depth in (10.0, 600.0, 6000.0):
        P = 1027.0 * 9.80665 * depth * 1.5
        old = torch.maximum(P * r / al.yield_strength_pa,
                            2.0 * r * (P * (1.0 - al.poisson_ratio**2) / (2.0 * al.youngs_modulus_pa)) ** (1.0 / 3.0))
        assert torch.equal(wall_thickness(depth, r, al), old)
        assert torch.equal(wall_thickness(depth, r, al, rules=PAPER.hull), old)
    a = _vehicle(catalog, HullRules())
    b = assemble(chain(2, batteries=((1, 4),), bay_segment=2), remus_theta(), depth_m=1000.0, catalog=catalog)
    for f in ("mass", "cg", "volume", "cb", "inertia", "fit", "shell_mass", "wall_thickness"):
        assert torch.equal(getattr(a, f), getattr(b, f)), f


def test_gradcheck_through_the_new_thickness_functions(catalog):
    al = catalog.hull_material("al6061_t6")
    E, nu = al.youngs_modulus_pa, al.poisson_ratio
    P = torch.tensor(1.2e7, dtype=torch.float64, requires_grad=True)
    r = torch.tensor([0.13, 0.3], dtype=torch.float64, requires_grad=True)
    L = torch.tensor([0.7, 5.0], dtype=torch.float64, requires_grad=True)
    d = torch.tensor(700.0, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(lambda P, r, L: finite_length_buckling_thickness(P, r, L, E, nu), (P, r, L))
    rules = HullRules(buckling="finite_length", knockdown=0.8)
    assert torch.autograd.gradcheck(lambda d, r, L: wall_thickness(d, r, al, length=L, rules=rules), (d, r, L))
    assert torch.autograd.gradcheck(lambda d, r: hemispherical_cap_thickness(d, r, al, knockdown=0.14), (d, r))
    # through the W–T ↔ long-tube crossover at L_c: no kink, dt/dL runs continuously from the W–T slope to 0
    t_long = float(wall_thickness(1000.0, 0.15, al, rules=HullRules(knockdown=0.8)))
    Lc = 0.3 * (1.21 * (1 - nu**2) ** 0.25 * (0.3 / t_long) ** 0.5 + 0.45 * (t_long / 0.3) ** 0.5)
    Ls = torch.linspace(Lc - 0.05, Lc + 0.05, 2001, dtype=torch.float64, requires_grad=True)
    t = wall_thickness(1000.0, 0.15, al, length=Ls, rules=rules)
    (g,) = torch.autograd.grad(t.sum(), Ls)
    assert torch.all(g >= 0) and float(g[0]) > 100 * float(g[-1])
    assert float((g[1:] - g[:-1]).abs().max()) < 0.02 * float(g.max())


@pytest.mark.parametrize("mass_model", ["mesh", "frusta"])
def test_gradcheck_assemble_mass_in_theta_under_engineering_rules(catalog, mass_model):
    topo = chain(2, batteries=((1, 4),), bay_segment=2)
    base = remus_theta()
    names = ["seg1.length", "seg2.length", "iface0.radius", "iface1.radius", "iface2.radius"]

    def mass(*xs):
        th = dict(base)
        th.update(dict(zip(names, xs)))
        v = assemble(topo, th, depth_m=1000.0, catalog=catalog, hull_rules=ENGINEERING.hull, full=False,
                     mass_model=mass_model)
        return torch.stack([v.mass, v.volume, v.shell_mass, v.fit[-1]])

    xs = tuple(torch.tensor(base[n], dtype=torch.float64, requires_grad=True) for n in names)
    assert torch.autograd.gradcheck(mass, xs)
    out = mass(*xs)
    g = torch.autograd.grad(out[2], xs)
    assert all(float(x) > 0 for x in g)  # longer and wider vessels need more wall


def test_bad_rules_raise_input_error(catalog):
    al = catalog.hull_material()
    with pytest.raises(InputError, match="length"):
        wall_thickness(100.0, 0.1, al, rules=FINITE)
    with pytest.raises(InputError, match="length"):
        wall_thickness(100.0, 0.1, al, length=-1.0, rules=FINITE)
    for kw, field in (({"knockdown": 0.0}, "hull.knockdown"), ({"knockdown": 1.5}, "hull.knockdown"),
                      ({"cap_knockdown": -0.1}, "hull.cap_knockdown"), ({"buckling": "short"}, "hull.buckling"),
                      ({"end_caps": "torispherical"}, "hull.end_caps")):
        with pytest.raises(InputError, match=field.replace(".", r"\.")):
            HullRules(**kw)
    with pytest.raises(InputError, match="hull_rules"):
        _vehicle(catalog, "engineering")


def test_dome_moments_and_placements(catalog):
    """The solid-hemisphere moments behind the dome's mass and buoyancy, against a numerical integral, and
    each dome's shell centroid (3/8)(r⁴ − r_i⁴)/(r³ − r_i³) outward of its vessel face."""
    from core.geometry.vehicle import _hemisphere

    a = 0.17
    # midpoint rule in (ρ, ξ) over the half-disc, revolved: dV = 2π ρ dρ dξ
    n = 1200
    xi = (np.arange(n) + 0.5) / n * a
    rho = (np.arange(n) + 0.5) / n * a
    X, R = np.meshgrid(xi, rho, indexing="ij")
    inside = (X**2 + R**2) <= a**2
    dV = 2 * np.pi * R * (a / n) ** 2 * inside
    V, fx, sx = (float(v) for v in _hemisphere(torch.tensor(a, dtype=torch.float64)))
    assert V == pytest.approx(dV.sum(), rel=2e-3)
    assert fx == pytest.approx((X * dV).sum(), rel=2e-3)
    assert sx == pytest.approx((X**2 * dV).sum(), rel=2e-3)
    assert sx == pytest.approx((0.5 * R**2 * dV).sum(), rel=2e-3)  # ∫y² dV = ½ ∫ρ² dV
    th = remus_theta()
    r = th["iface0.radius"]
    v = _vehicle(catalog, HullRules(end_caps="hemispherical", cap_knockdown=0.25))
    caps = [p for p in v.placements if p.kind == "end_cap"]
    t = float(hemispherical_cap_thickness(1000.0, r, catalog.hull_material(), knockdown=0.25))
    ri = r - t
    off = 3 / 8 * (r**4 - ri**4) / (r**3 - ri**3)
    x_front = -th["seg0.length"]
    x_back = x_front - th["seg1.length"] - th["seg2.length"]
    assert [float(p.centre[0]) for p in caps] == pytest.approx([x_front + off, x_back - off], rel=1e-12)
    assert [float(p.radius) for p in caps] == pytest.approx([r, r], rel=1e-15)
