"""Pressure-hull wall thickness (docs/model.md §Pressure hull) against its defining equations."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from core.constants import G
from core.errors import InputError
from core.geometry.hull import (
    design_pressure,
    end_cap_thickness,
    governing_criterion,
    pressure_hull_groups,
    wall_thickness,
)


def test_1000m_aluminium_d300_is_9_to_20_mm_buckling_governs(catalog):
    al = catalog.hull_material("al6061_t6")
    t = float(wall_thickness(1000.0, 0.15, al))
    assert 0.009 <= t <= 0.020
    assert governing_criterion(1000.0, 0.15, al) == "buckling"
    # independent check of the defining equations at the returned t
    P = 1027.0 * 9.80665 * 1000.0 * 1.5
    p_cr = 2 * al.youngs_modulus_pa / (1 - al.poisson_ratio**2) * (t / 0.3) ** 3  # Bresse/Bryan
    assert p_cr == pytest.approx(P, rel=1e-12)
    assert P * 0.15 / t < al.yield_strength_pa  # hoop stress below yield: yield does not govern
    assert t == pytest.approx(0.01382, abs=5e-5)


def test_yield_governs_for_a_stiff_weak_material(catalog):
    al = catalog.hull_material("al6061_t6")
    weak = al.model_copy(update={"yield_strength_pa": 20e6})
    t = float(wall_thickness(1000.0, 0.15, weak))
    P = 1027.0 * G * 1000.0 * 1.5
    assert governing_criterion(1000.0, 0.15, weak) == "yield"
    assert t == pytest.approx(P * 0.15 / 20e6, rel=1e-12)


def test_thickness_increases_with_depth_and_radius(catalog):
    for name in ("al6061_t6", "ti6al4v"):
        m = catalog.hull_material(name)
        depths = np.linspace(10, 6000, 60)
        t = np.array([float(wall_thickness(d, 0.12, m)) for d in depths])
        assert np.all(np.diff(t) > 0)
        radii = np.linspace(0.05, 0.6, 30)
        t = np.array([float(wall_thickness(400.0, r, m)) for r in radii])
        assert np.all(np.diff(t) > 0)
    al, ti = catalog.hull_material("al6061_t6"), catalog.hull_material("ti6al4v")
    assert float(wall_thickness(1000, 0.15, ti)) < float(wall_thickness(1000, 0.15, al))


def test_end_cap_is_a_clamped_plate_at_yield(catalog):
    al = catalog.hull_material("al6061_t6")
    a = 0.14
    t = float(end_cap_thickness(800.0, a, al))
    P = float(design_pressure(800.0))
    assert 3 * P * a**2 / (4 * t**2) == pytest.approx(al.yield_strength_pa, rel=1e-12)  # Roark


def test_gradients_are_finite_and_match_fd(catalog):
    al = catalog.hull_material("al6061_t6")
    r = torch.tensor(0.13, dtype=torch.float64, requires_grad=True)
    d = torch.tensor(700.0, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(lambda r, d: wall_thickness(d, r, al), (r, d))
    assert torch.autograd.gradcheck(lambda r, d: end_cap_thickness(d, r, al), (r, d))


@pytest.mark.parametrize("depth", [0.0, -5.0, float("nan"), float("inf")])
def test_bad_depth_raises_input_error(catalog, depth):
    al = catalog.hull_material("al6061_t6")
    with pytest.raises(InputError, match=r"depth_m.*> 0"):
        wall_thickness(depth, 0.1, al)


def test_bad_radius_raises_input_error(catalog):
    with pytest.raises(InputError, match="radius"):
        wall_thickness(100.0, -0.1, catalog.hull_material())


def test_pressure_hull_groups():
    assert pressure_hull_groups(["nose", "hull", "hull", "tail"]) == [(1, 2)]
    assert pressure_hull_groups(["nose", "hull", "tail"]) == [(1, 1)]
    assert pressure_hull_groups(["nose", "hull", "tail", "hull"]) == [(1, 1), (3, 3)]
