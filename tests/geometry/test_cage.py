"""Deformation cages: trilinear weights, corner motion, Jacobians, a watertight assembled hull."""
from __future__ import annotations

import numpy as np
import pytest
import torch
import trimesh
from geometry_fixtures import chain, remus_theta, remus_topology

from core.errors import InputError
from core.geometry.cage import (
    build_template,
    cage_corners,
    hull_vertices,
    trilinear_weights,
    unit_cage_corners,
)
from core.geometry.segments import Resolution, canonical_segment_mesh


def random_local(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(0, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)])


def test_identity_corners_leave_points_unchanged():
    for kind in ("nose", "hull", "tail"):
        verts, _ = canonical_segment_mesh(kind, 6, 16)
        local = verts * np.array([-1.0, 1.0, 1.0])  # back to (u, η, ζ)
        W = trilinear_weights(local)
        np.testing.assert_allclose(W @ unit_cage_corners(), verts, atol=1e-14)
    local = random_local(500, 1)
    np.testing.assert_allclose(trilinear_weights(local) @ unit_cage_corners(), local * [-1, 1, 1], atol=1e-14)


def test_weight_rows_sum_to_one_and_are_nonnegative():
    W = trilinear_weights(random_local(1000, 2))
    np.testing.assert_allclose(W.sum(1), 1.0, atol=1e-14)
    assert (W >= 0).all()
    template = build_template(remus_topology())
    Wg = template.weights.numpy()
    np.testing.assert_allclose(Wg.sum(1), 1.0, atol=1e-14)
    # each vertex is moved by exactly one element's 8 corners
    owners = [(np.flatnonzero(row) // 8) for row in Wg]
    assert all(len(set(o)) == 1 for o in owners)


def test_moving_one_corner_moves_only_points_with_nonzero_weight():
    topo = remus_topology()
    template = build_template(topo)
    corners = cage_corners(topo, remus_theta())
    base = template.vertices(corners)
    delta = torch.tensor([0.013, -0.021, 0.007], dtype=torch.float64)
    for s in range(corners.shape[0]):
        for k in (0, 3, 5, 7):
            moved = corners.clone()
            moved[s, k] += delta
            diff = template.vertices(moved) - base
            w = template.weights[:, 8 * s + k]
            changed = diff.abs().sum(1) > 0
            assert torch.equal(changed, w != 0)
            torch.testing.assert_close(diff, w[:, None] * delta, rtol=0, atol=1e-15)


def test_points_jacobian_matches_finite_differences():
    topo = chain(2, extra_thrusters=())
    template = build_template(topo, Resolution(points_per_ring=10, nose_rings=3, hull_rings=2, tail_rings=3))
    th0 = remus_theta()
    th0.update({"iface0.radius": 0.09, "iface1.radius": 0.12, "iface2.radius": 0.1, "seg2.length": 0.42})
    names = [k for k in th0 if k.startswith(("seg", "iface"))]
    x0 = torch.tensor([th0[k] for k in names], dtype=torch.float64)

    def f(x):
        th = dict(th0)
        th.update({k: x[i] for i, k in enumerate(names)})
        return hull_vertices(template, th)

    J = torch.autograd.functional.jacobian(f, x0)  # [V, 3, n]
    h = 1e-6
    for i in range(len(names)):
        e = torch.zeros_like(x0)
        e[i] = h
        fd = (f(x0 + e) - f(x0 - e)) / (2 * h)
        torch.testing.assert_close(J[..., i], fd, rtol=1e-7, atol=1e-9)
    # lengths move x only; radii move y, z only
    for i, k in enumerate(names):
        if k.endswith(".length"):
            assert J[:, 1:, i].abs().max() == 0 and J[:, 0, i].abs().max() > 0
        else:
            assert J[:, 0, i].abs().max() == 0 and J[:, 1:, i].abs().max() > 0


def _check_closed(verts: np.ndarray, faces: np.ndarray) -> trimesh.Trimesh:
    mesh = trimesh.Trimesh(verts, faces, process=False)
    assert mesh.is_watertight
    assert mesh.is_winding_consistent
    assert mesh.volume > 0  # outward normals
    # shared interface rings: no duplicated vertices to merge
    merged = trimesh.Trimesh(verts, faces, process=True)
    assert len(merged.vertices) == len(verts)
    return mesh


def test_remus_hull_is_one_closed_outward_surface():
    template = build_template(remus_topology())
    verts = hull_vertices(template, remus_theta()).numpy()
    mesh = _check_closed(verts, template.faces)
    assert 1000 <= len(template.faces) <= 2000  # default resolution
    np.testing.assert_allclose(mesh.bounds, [[-1.6, -0.095, -0.095], [0.0, 0.095, 0.095]], atol=1e-12)


@pytest.mark.parametrize("n_hulls", [1, 2, 3, 4])
def test_tapered_hulls_stay_watertight(n_hulls):
    rng = np.random.default_rng(n_hulls)
    topo = chain(n_hulls)
    template = build_template(topo)
    for _ in range(5):
        th = {f"seg{s.node_id}.length": rng.uniform(0.1, 1.5) for s in topo.segments}
        th.update({f"iface{k}.radius": rng.uniform(0.05, 0.6) for k in range(n_hulls + 1)})
        _check_closed(hull_vertices(template, th).numpy(), template.faces)


def test_closed_pressure_hull_is_a_frustum_chain():
    """The hull segments closed at their interfaces: volume = Σ frustum volumes (polygonal)."""
    topo = chain(2)
    p = 64
    template = build_template(topo, Resolution(points_per_ring=p))
    th = remus_theta()
    th.update({"iface0.radius": 0.1, "iface1.radius": 0.15, "iface2.radius": 0.12})
    corners = cage_corners(topo, th)
    stacked = torch.cat([template.vertices(corners), template.axis_points(corners)]).numpy()
    mesh = trimesh.Trimesh(stacked, template.closed_faces(1, 2), process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent
    k = p / (2 * np.pi) * np.sin(2 * np.pi / p)  # regular p-gon area / circle area

    def frustum(L, r1, r2):
        return np.pi * L * (r1 * r1 + r1 * r2 + r2 * r2) / 3.0

    expected = k * (frustum(0.5, 0.1, 0.15) + frustum(0.35, 0.15, 0.12))
    assert mesh.volume == pytest.approx(expected, rel=1e-10)


def test_bad_theta_raises_input_error():
    topo = remus_topology()
    th = remus_theta()
    th["seg1.length"] = -0.2
    with pytest.raises(InputError, match=r"seg1\.length.*> 0"):
        cage_corners(topo, th)
    th = remus_theta()
    th["iface1.radius"] = float("nan")
    with pytest.raises(InputError, match=r"iface1\.radius"):
        cage_corners(topo, th)
    th = remus_theta()
    del th["seg3.length"]
    with pytest.raises(InputError, match=r"seg3\.length.*missing"):
        cage_corners(topo, th)
    with pytest.raises(InputError, match="points_per_ring"):
        Resolution(points_per_ring=2)
