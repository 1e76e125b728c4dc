"""The assembled vehicle: mass balance, packing, thrusters, REMUS figures, gradients, sampled topologies."""
from __future__ import annotations

import math

import numpy as np
import pytest
import torch
import trimesh
from geometry_fixtures import chain, remus_theta, remus_topology

from core.errors import InputError
from core.geometry.cage import build_template
from core.geometry.hull import end_cap_thickness, wall_thickness
from core.geometry.segments import Resolution
from core.geometry.vehicle import assemble
from core.grammar import sample_design


def test_remus_like_dimensions_and_displacement(catalog):
    v = assemble(remus_topology(), remus_theta(), depth_m=100.0, catalog=catalog)
    assert float(v.length) == pytest.approx(1.60)
    assert float(v.max_diameter) == pytest.approx(0.19)
    # envelope of nose + 0.85 m cylinder + tail: ellipsoidal nose 2/3, parabolic tail 8/15 of a cylinder
    r = 0.095
    expected = math.pi * r * r * (0.85 + 2 / 3 * 0.20 + 8 / 15 * 0.55)  # 36.2 L for the smooth body
    k = 24 / (2 * math.pi) * math.sin(2 * math.pi / 24)  # 24-gon cross-sections at the default resolution
    assert float(v.envelope_volume) == pytest.approx(k * expected, rel=0.005)  # mesh: 35.7 L
    # dry displacement: pressure hull (0.85 m cylinder) + fairing material + thruster
    dry = math.pi * r * r * 0.85
    assert float(v.volume) == pytest.approx(dry, rel=0.08)
    assert float(v.volume) < float(v.envelope_volume)


def test_prestero_hull_envelope_near_31_litres(catalog):
    """Prestero (2001) REMUS: L 1.33 m, D 0.191 m, ~31 L. Ours with the same L, D and
    Prestero's nose length 0.19 m and mid-body 0.655 m."""
    th = remus_theta()
    th.update({"seg0.length": 0.19, "seg1.length": 0.40, "seg2.length": 0.255, "seg3.length": 0.485,
               "iface0.radius": 0.0955, "iface1.radius": 0.0955, "iface2.radius": 0.0955, "bat4.length": 0.3})
    v = assemble(remus_topology(), th, depth_m=100.0, catalog=catalog)
    assert float(v.length) == pytest.approx(1.33)
    assert 0.028 <= float(v.envelope_volume) <= 0.034  # ours ≈ 29.7 L


def test_mass_balance_and_part_sums(catalog):
    topo = chain(2, batteries=((1, 4), (2, 5)), bay_segment=2, extra_thrusters=((7, 1, True), (8, 2, False)))
    th = remus_theta()
    th.update({"bat5.length": 0.1, "bat5.pos": 0.3, "thr7.pos": 0.4, "thr7.angle": 0.9,
               "thr8.pos": 0.6, "thr8.angle": -0.4, "iface1.radius": 0.11})
    v = assemble(topo, th, depth_m=300.0, catalog=catalog)
    parts = {k: float(x) for k, x in v.part_masses.items()}
    assert float(v.mass) == pytest.approx(sum(parts.values()))
    assert float(v.shell_mass) == pytest.approx(parts["shell"] + parts["end_caps"])
    t200 = catalog.thruster("t200")
    assert parts["thrusters"] == pytest.approx(4 * t200.mass_kg)  # main + pair + single
    assert parts["bay"] == pytest.approx(catalog.bay().mass_kg)
    bat = catalog.battery()
    assert float(v.battery_energy_wh) == pytest.approx(float(v.battery_mass) * bat.specific_energy_wh_per_kg)
    # the CG from placements and shells computed independently
    total, first = 0.0, np.zeros(3)
    for pl in v.placements:
        if pl.kind == "end_cap":
            continue
        m = {"battery": None, "bay": catalog.bay().mass_kg, "thruster": t200.mass_kg}[pl.kind]
        if m is None:
            m = bat.density_kg_m3 * math.pi * float(pl.radius) ** 2 * float(pl.length)
        total += m
        first += m * pl.centre.numpy()
    assert total + parts["shell"] + parts["end_caps"] + parts["fairings"] == pytest.approx(float(v.mass))
    # inertia is symmetric positive definite, with the roll axis the smallest
    I = v.inertia.numpy()
    np.testing.assert_allclose(I, I.T, atol=1e-14)
    eig = np.linalg.eigvalsh(I)
    assert eig.min() > 0 and I[0, 0] < I[1, 1]


def test_shell_mass_of_a_cylinder(catalog):
    topo = chain(1, batteries=((1, 4),), bay_segment=1)
    th = {"seg0.length": 0.3, "seg1.length": 1.2, "seg2.length": 0.4, "iface0.radius": 0.15, "iface1.radius": 0.15,
          "bat4.length": 0.3, "bat4.pos": 0.5, "bay50.pos": 0.5}
    v = assemble(topo, th, depth_m=1000.0, catalog=catalog)
    al = catalog.hull_material()
    t = float(wall_thickness(1000.0, 0.15, al))
    assert float(v.wall_thickness[0]) == pytest.approx(t)
    assert float(v.part_masses["shell"]) == pytest.approx(al.density_kg_m3 * 2 * math.pi * 0.15 * 1.2 * t, rel=0.01)
    a = 0.15 - t
    tc = float(end_cap_thickness(1000.0, a, al))
    assert float(v.part_masses["end_caps"]) == pytest.approx(2 * al.density_kg_m3 * math.pi * a * a * tc)


def test_deeper_rating_means_a_heavier_hull_and_smaller_batteries(catalog):
    masses, batteries = [], []
    for d in (100, 400, 1000, 2000):
        v = assemble(remus_topology(), remus_theta(), depth_m=d, catalog=catalog)
        masses.append(float(v.shell_mass))
        batteries.append(float(v.battery_mass))
    assert np.all(np.diff(masses) > 0) and np.all(np.diff(batteries) < 0)


def test_packing_and_fit(catalog):
    topo = chain(1, batteries=((1, 4), (1, 5)), bay_segment=1)
    th = {"seg0.length": 0.2, "seg1.length": 1.5, "seg2.length": 0.4, "iface0.radius": 0.2, "iface1.radius": 0.2,
          "bat4.length": 0.2, "bat4.pos": 0.0, "bat5.length": 0.25, "bat5.pos": 1.0, "bay50.pos": 0.0}
    v = assemble(topo, th, depth_m=200.0, catalog=catalog)
    caps = {pl.node_id: pl for pl in v.placements if pl.kind == "end_cap"}
    tc = float(next(iter(caps.values())).length)
    place = {pl.node_id: pl for pl in v.placements if pl.kind in ("battery", "bay")}
    L_avail = 1.5 - 2 * tc
    lb = catalog.bay().length_m
    slack = L_avail - (lb + 0.2 + 0.25)
    x0 = -0.2 - tc
    # canonical order: bay first, then the batteries as listed
    assert float(place[50].centre[0]) == pytest.approx(x0 - lb / 2)
    assert float(place[4].centre[0]) == pytest.approx(x0 - lb - 0.1)
    assert float(place[5].centre[0]) == pytest.approx(x0 - lb - 0.2 - (0.125 + slack))
    t = float(v.wall_thickness[0])
    assert float(place[4].radius) == pytest.approx(catalog.battery().diameter_fraction * (0.2 - t))
    # batteries and the bay rest on the bottom of the bore (z down): centre z = r_inner − r
    for pl in place.values():
        assert float(pl.centre[1]) == 0.0
        assert float(pl.centre[2]) == pytest.approx((0.2 - t) - float(pl.radius), rel=1e-12)
    assert float(v.cg[2]) > float(v.cb[2]) > -1e-12  # CG below the CB; the CB on the axis (no extra thrusters)
    fit = dict(zip(v.fit_names, v.fit.tolist()))
    assert fit["seg1.length"] == pytest.approx(-slack)
    assert fit["bay50.diameter"] == pytest.approx(catalog.bay().diameter_m - 2 * (0.2 - t))
    assert all(x <= 0 for x in fit.values())
    # too long a battery, too thin a hull: both show up as positive entries
    th2 = dict(th, **{"bat5.length": 0.9, "iface1.radius": 0.055})
    fit2 = dict(zip(*[(v2 := assemble(topo, th2, depth_m=200.0, catalog=catalog)).fit_names, v2.fit.tolist()]))
    assert fit2["seg1.length"] > 0 and fit2["bay50.diameter"] > 0


def test_thruster_positions_and_directions(catalog):
    topo = chain(2, extra_thrusters=((7, 1, True), (8, 2, False)))
    th = remus_theta()
    th.update({"iface1.radius": 0.12, "thr7.pos": 0.25, "thr7.angle": math.pi / 2, "thr8.pos": 1.0, "thr8.angle": 0.3})
    v = assemble(topo, th, depth_m=100.0, catalog=catalog)
    assert v.thruster_param == ("thr90", "thr7", "thr7", "thr8")
    P, D = v.thruster_pos.numpy(), v.thruster_dir.numpy()
    np.testing.assert_allclose(P[0], [-1.6, 0, 0])
    np.testing.assert_allclose(D[0], [1, 0, 0])
    x7, r7 = -0.2 - 0.25 * 0.5, 0.095 + 0.25 * (0.12 - 0.095)
    np.testing.assert_allclose(P[1], [x7, r7, 0], atol=1e-15)
    np.testing.assert_allclose(P[2], [x7, -r7, 0], atol=1e-15)
    np.testing.assert_allclose(D[1], [0, 0, -1], atol=1e-15)  # a = π/2 thrusts up (−z)
    np.testing.assert_allclose(P[3], [-1.05, 0, -0.095], atol=1e-15)  # on top of the hull at the segment's end
    np.testing.assert_allclose(D[3], [math.cos(0.3), 0, -math.sin(0.3)])
    # a thruster displaces its catalog volume
    bare = assemble(remus_topology(), remus_theta(), depth_m=100.0, catalog=catalog)
    extra = float(v.volume) - float(bare.volume)
    shell_change = float(v.envelope_volume) - float(bare.envelope_volume)
    assert extra > 3 * catalog.thruster("t200").volume_m3 and shell_change > 0


def _vector_fn(topo, th0, names, catalog, template):
    def f(x):
        th = dict(th0)
        th.update({k: x[i] for i, k in enumerate(names)})
        v = assemble(topo, th, depth_m=500.0, catalog=catalog, template=template)
        return torch.cat([v.mass[None], v.cg, v.volume[None], v.cb, torch.diagonal(v.inertia), v.fit])
    return f


def test_gradcheck_mass_cg_volume_cb(catalog):
    topo = chain(2, batteries=((1, 4), (2, 5)), bay_segment=2, extra_thrusters=((7, 1, True), (8, 2, False)))
    template = build_template(topo, Resolution(points_per_ring=8, nose_rings=3, hull_rings=2, tail_rings=3))
    th0 = remus_theta()
    th0.update({"iface0.radius": 0.09, "iface1.radius": 0.12, "iface2.radius": 0.10, "bat5.length": 0.1,
                "bat5.pos": 0.3, "thr7.pos": 0.4, "thr7.angle": 0.9, "thr8.pos": 0.6, "thr8.angle": -0.4})
    names = sorted(th0)
    x = torch.tensor([th0[k] for k in names], dtype=torch.float64, requires_grad=True)
    fn = _vector_fn(topo, th0, names, catalog, template)
    assert torch.autograd.gradcheck(fn, (x,), eps=1e-6, atol=1e-6, rtol=1e-5)


def test_sampled_topologies_assemble_watertight(catalog):
    hashes = set()
    for seed in range(40):
        d = sample_design(seed, catalog)
        hashes.add(d.topology_hash())
        v = assemble(d, d.theta, depth_m=800.0, catalog=catalog)
        mesh = trimesh.Trimesh(v.vertices.numpy(), v.faces, process=False)
        assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0, seed
        assert abs(mesh.volume - float(v.envelope_volume)) < 1e-12
        values = torch.cat([v.mass[None], v.cg, v.volume[None], v.cb,
                            v.inertia.flatten(), v.added_mass.flatten(), v.fit])
        assert bool(torch.isfinite(values).all()), seed
        assert len(v.thruster_param) == sum(2 if t.mirrored else 1 for t in d.topology().thrusters)
    assert len(hashes) >= 15


def test_template_is_reused_and_checked(catalog):
    topo = remus_topology()
    template = build_template(topo)
    a = assemble(topo, remus_theta(), depth_m=100.0, catalog=catalog, template=template)
    b = assemble(topo, remus_theta(), depth_m=100.0, catalog=catalog)
    torch.testing.assert_close(a.vertices, b.vertices, rtol=0, atol=0)
    with pytest.raises(InputError, match="template"):
        assemble(chain(3), remus_theta(), depth_m=100.0, catalog=catalog, template=template)


@pytest.mark.parametrize(
    "change, depth, pattern",
    [
        ({"seg2.length": -0.1}, 100.0, r"seg2\.length.*> 0"),
        ({"bat4.length": 0.0}, 100.0, r"bat4\.length.*> 0"),
        ({"iface0.radius": float("inf")}, 100.0, r"iface0\.radius.*finite"),
        ({}, 0.0, r"depth_m.*> 0"),
        ({}, -50.0, r"depth_m.*> 0"),
        ({}, float("nan"), r"depth_m"),
    ],
)
def test_bad_input_gives_input_error_not_nan(catalog, change, depth, pattern):
    th = dict(remus_theta(), **change)
    with pytest.raises(InputError, match=pattern):
        assemble(remus_topology(), th, depth_m=depth, catalog=catalog)
