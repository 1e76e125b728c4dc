"""Closed-form frusta moments against the mesh reference, and R identical copies against one."""
from __future__ import annotations

import numpy as np
import pytest
import torch
from geometry_fixtures import chain, remus_theta

from core.geometry.cage import build_template
from core.geometry.segments import Resolution
from core.geometry.vehicle import assemble
from core.grammar import sample_design
from core.grammar.params import parameter_layout
from core.physics import ENGINEERING, HullRules

FIELDS = ("mass", "cg", "volume", "cb", "inertia", "envelope_volume", "battery_energy_wh", "fit", "shell_mass")


def _random_theta(design, catalog, seed):
    rng = np.random.default_rng(seed)
    th = {}
    for p in parameter_layout(design, catalog):
        th[p.name] = p.default + rng.uniform(-0.2, 0.2) * (p.upper - p.lower) * 0.5
        th[p.name] = float(np.clip(th[p.name], p.lower, p.upper))
    return th


RULES = [HullRules(), ENGINEERING.hull, HullRules(buckling="finite_length", knockdown=0.7, end_caps="flat")]


@pytest.mark.parametrize("rules", RULES, ids=["legacy", "engineering", "finite_flat"])
@pytest.mark.parametrize("seed", [0, 3, 4])
@pytest.mark.parametrize("res", [Resolution(), Resolution(points_per_ring=5, nose_rings=3, hull_rings=1, tail_rings=2)])
def test_frusta_equal_the_mesh_moments(seed, res, rules, catalog):
    """Exact for the polygonal mesh, so equal to roundoff: relative 1e-12 (a coarse pentagonal mesh too),
    under every hull rule set."""
    design = sample_design(seed, catalog=catalog)
    topo = design.topology()
    tpl = build_template(topo, res)
    th = _random_theta(design, catalog, seed)
    a = assemble(topo, th, depth_m=600.0, catalog=catalog, template=tpl, mass_model="mesh", hull_rules=rules)
    b = assemble(topo, th, depth_m=600.0, catalog=catalog, template=tpl, mass_model="frusta", hull_rules=rules)
    for f in FIELDS:
        x, y = getattr(a, f), getattr(b, f)
        scale = max(float(x.abs().max()), 1e-12)
        assert float((x - y).abs().max()) <= 1e-12 * scale, f
    # and not trivially: a different resolution moves the mesh moments by far more than that
    c = assemble(topo, th, depth_m=600.0, catalog=catalog, mass_model="mesh")
    if res != Resolution():
        assert abs(float(c.envelope_volume) - float(b.envelope_volume)) > 1e-4 * float(c.envelope_volume)


@pytest.mark.parametrize("rules", RULES[:2], ids=["legacy", "engineering"])
def test_frusta_gradients_equal_the_mesh_gradients(catalog, rules):
    topo = chain(2, batteries=((1, 4), (2, 5)), bay_segment=2, extra_thrusters=((7, 1, True), (8, 2, False)))
    base = remus_theta()
    base.update({"bat5.length": 0.1, "bat5.pos": 0.3, "thr7.pos": 0.4, "thr7.angle": 0.9,
                 "thr8.pos": 0.6, "thr8.angle": -0.4, "iface1.radius": 0.11})
    grads = {}
    for model in ("mesh", "frusta"):
        th = {k: torch.tensor(v, dtype=torch.float64, requires_grad=True) for k, v in base.items()}
        v = assemble(topo, th, depth_m=300.0, catalog=catalog, mass_model=model, hull_rules=rules)
        out = v.mass + 10 * v.cg.sum() + 100 * v.volume + 10 * v.cb.sum() + v.inertia.sum()
        g = torch.autograd.grad(out, list(th.values()), allow_unused=True)  # angles move no mass
        grads[model] = np.array([0.0 if x is None else float(x) for x in g])
    assert np.count_nonzero(grads["mesh"]) >= 10
    np.testing.assert_allclose(grads["frusta"], grads["mesh"], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("rules", RULES[:2], ids=["legacy", "engineering"])
def test_copies_give_the_same_vehicle_in_every_row(catalog, rules):
    design = sample_design(4, catalog=catalog)
    topo = design.topology()
    th = _random_theta(design, catalog, 1)
    one = assemble(topo, th, depth_m=600.0, catalog=catalog, mass_model="frusta", hull_rules=rules)
    R = 5
    batch = {k: torch.full((R,), v, dtype=torch.float64) for k, v in th.items()}
    many = assemble(topo, batch, depth_m=600.0, catalog=catalog, mass_model="frusta", hull_rules=rules)
    for f in FIELDS + ("thruster_pos", "thruster_dir", "vertices", "added_mass"):
        x, y = getattr(one, f), getattr(many, f)
        assert y.shape == (R, *x.shape), f
        np.testing.assert_allclose(y.numpy(), np.broadcast_to(x.numpy(), y.shape), rtol=1e-13, atol=1e-15, err_msg=f)
