"""Deformation cages (paper §II; docs/model.md §Grammar and cages).

Each chain element (nose, hull segments, tail) sits in an axis-aligned cage of
8 corners. Corner k = 4·i_u + 2·i_y + i_z (i ∈ {0, 1}); the unit cage has
corners (x, y, z) = (−i_u, 2 i_y − 1, 2 i_z − 1). A canonical point with unit-cage
coordinates (u, η, ζ) is the trilinear interpolation of the corners:

    p = Σ_k W_k(u, η, ζ) c_k,   W_k = [u or 1−u]·[(1+η)/2 or (1−η)/2]·[(1+ζ)/2 or (1−ζ)/2]

so points = W @ corners and ∂points/∂corners = W. Deformed corners depend on θ:
front corners at x_front with half-width r_front, back corners at x_front − L with
half-width r_back (for nose and tail both are the interface radius).

The whole hull is one surface of revolution whose interface rings are shared by
the two elements they join, so it is watertight for every θ.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import torch

from core.errors import InputError
from core.geometry.frusta import Stations, hull_stations
from core.geometry.segments import Resolution, band_faces, disc_faces, profile, ring_points, ring_stations
from core.geometry.topology import HullTopology

Scalar = float | torch.Tensor
Theta = Mapping[str, Scalar]
DTYPE = torch.float64


def trilinear_weights(local: np.ndarray) -> np.ndarray:
    """W [N, 8] for unit-cage coordinates (u, η, ζ) [N, 3]; rows sum to 1."""
    local = np.asarray(local, dtype=np.float64)
    u = local[:, 0]
    p = 0.5 * (1.0 + local[:, 1])
    q = 0.5 * (1.0 + local[:, 2])
    fu = (1.0 - u, u)
    fy = (1.0 - p, p)
    fz = (1.0 - q, q)
    w = np.empty((local.shape[0], 8))
    for iu in (0, 1):
        for iy in (0, 1):
            for iz in (0, 1):
                w[:, 4 * iu + 2 * iy + iz] = fu[iu] * fy[iy] * fz[iz]
    return w


def unit_cage_corners() -> np.ndarray:
    """Identity corners [8, 3]: W @ unit_cage_corners() maps (u, η, ζ) to (−u, η, ζ)."""
    c = np.empty((8, 3))
    for iu in (0, 1):
        for iy in (0, 1):
            for iz in (0, 1):
                c[4 * iu + 2 * iy + iz] = (-iu, 2 * iy - 1, 2 * iz - 1)
    return c


_CAGE_SIGNS = torch.as_tensor(unit_cage_corners()[:, 1:], dtype=DTYPE)  # [8, 2] ±1 of (y, z)
_CAGE_BACK = torch.as_tensor(-unit_cage_corners()[:, 0], dtype=DTYPE)  # [8] 1 for the back corners


def segment_corners(x_front: Scalar, length: Scalar, r_front: Scalar, r_back: Scalar) -> torch.Tensor:
    """Deformed cage corners [..., 8, 3] of one element (torch, differentiable); inputs
    with a trailing element axis [..., S] give [..., S, 8, 3]."""
    xf, L, rf, rb = (torch.as_tensor(v, dtype=DTYPE) for v in (x_front, length, r_front, r_back))
    back = _CAGE_BACK
    x = xf[..., None] - back * L[..., None]
    r = rf[..., None] + back * (rb - rf)[..., None]
    return torch.cat([x[..., None], r[..., None] * _CAGE_SIGNS], dim=-1)


class CheckedTheta(dict):
    """θ whose entries the caller has validated (finite; lengths and radii > 0, e.g. by
    bounds with positive lower limits): `theta_value` returns them without re-checking."""


def theta_value(theta: Theta, name: str, *, positive: bool = False) -> torch.Tensor:
    """θ[name] as a float64 tensor (keeps autograd); missing, non-finite or (if
    `positive`) non-positive values raise InputError naming the entry.

    A value is a scalar, or a 1-D batch of R copies (core.design.topology_problem uses R
    identical copies to get R gradient rows from one reverse pass)."""
    if name not in theta:
        raise InputError(name, "missing from θ")
    v = theta[name]
    if isinstance(theta, CheckedTheta):
        return v
    t = v.to(DTYPE) if isinstance(v, torch.Tensor) else torch.as_tensor(float(v), dtype=DTYPE)
    if t.ndim > 1:
        raise InputError(name, f"must be a scalar, got shape {tuple(t.shape)}")
    d = t.detach()
    if not bool(torch.isfinite(d).all()):
        raise InputError(name, f"must be finite, got {d.flatten()[0].item()}")
    if positive and not bool((d > 0.0).all()):
        raise InputError(name, f"must be > 0 (allowed range (0, inf) m), got {d.min().item():g}")
    return t


def element_lengths(topology: HullTopology, theta: Theta) -> list[torch.Tensor]:
    return [theta_value(theta, f"seg{s.node_id}.length", positive=True) for s in topology.segments]


def interface_radii(topology: HullTopology, theta: Theta) -> list[torch.Tensor]:
    """iface0..ifaceH: outer radius between chain elements k and k+1."""
    return [theta_value(theta, f"iface{k}.radius", positive=True) for k in range(len(topology.segments) - 1)]


def element_end_radii(topology: HullTopology, theta: Theta) -> list[tuple[torch.Tensor, torch.Tensor]]:
    """(front, back) cage half-width of each element: nose and tail use their interface radius."""
    radii = interface_radii(topology, theta)
    out = []
    for i, seg in enumerate(topology.segments):
        if seg.kind == "nose":
            out.append((radii[i], radii[i]))
        elif seg.kind == "tail":
            out.append((radii[i - 1], radii[i - 1]))
        else:
            out.append((radii[i - 1], radii[i]))
    return out


def element_fronts(lengths: list[torch.Tensor]) -> list[torch.Tensor]:
    """x of each element's front face: the nose tip is at 0, the hull runs towards −x."""
    fronts = [torch.zeros_like(lengths[0])]
    for L in lengths[:-1]:
        fronts.append(fronts[-1] - L)
    return fronts


def cage_corners(topology: HullTopology, theta: Theta) -> torch.Tensor:
    """All cage corners [..., S, 8, 3] as functions of θ."""
    _check_chain(topology)
    lengths = element_lengths(topology, theta)
    fronts = element_fronts(lengths)
    ends = element_end_radii(topology, theta)
    return segment_corners(torch.stack(fronts, -1), torch.stack(lengths, -1),
                           torch.stack([e[0] for e in ends], -1), torch.stack([e[1] for e in ends], -1))


def _check_chain(topology: HullTopology) -> None:
    kinds = [s.kind for s in topology.segments]
    if len(kinds) < 3 or kinds[0] != "nose" or kinds[-1] != "tail" or any(k != "hull" for k in kinds[1:-1]):
        raise InputError("topology.segments", f"must be nose, 1+ hull, tail; got {kinds}")


@dataclass(frozen=True)
class HullTemplate:
    """Everything about the hull mesh that depends on the topology only.

    Build it once per topology (`build_template`) and keep it; `vertices(corners)`
    is then a single matrix product.
    """

    topology: HullTopology
    resolution: Resolution
    faces: np.ndarray  # [F, 3] int64, outward winding
    local: np.ndarray  # [V, 3] unit-cage coordinates (u, η, ζ) of each vertex
    vertex_element: np.ndarray  # [V] chain element whose cage moves the vertex
    face_element: np.ndarray  # [F] chain element whose surface holds the face
    weights: torch.Tensor  # [V, 8 S] global W: vertices = weights @ corners.reshape(8 S, 3)
    axis_weights: torch.Tensor  # [S + 1, 8 S] axis points at x_front of each element and at the tail end
    interface_rings: tuple[int, ...]  # first vertex of the ring at interface k = 0..S−2
    points_per_ring: int
    element_weights: tuple[np.ndarray, ...] = field(repr=False)  # per element [V_s, 8]
    stations: Stations | None = field(default=None, repr=False)  # rings per element (closed-form moments)

    @property
    def n_elements(self) -> int:
        return len(self.topology.segments)

    def vertices(self, corners: torch.Tensor) -> torch.Tensor:
        return self.weights @ corners.reshape(*corners.shape[:-3], -1, 3)

    def axis_points(self, corners: torch.Tensor) -> torch.Tensor:
        return self.axis_weights @ corners.reshape(*corners.shape[:-3], -1, 3)

    def closed_faces(self, first: int, last: int) -> np.ndarray:
        """Faces of elements first..last closed by planar discs at their ends, indexing
        the stacked array [vertices; axis points] (axis point k at row V + k)."""
        if not (0 < first <= last < self.n_elements - 1):
            raise InputError("closed_faces", "only runs of hull segments have open ends to close")
        keep = (self.face_element >= first) & (self.face_element <= last)
        V = self.local.shape[0]
        p = self.points_per_ring
        front = disc_faces(self.interface_rings[first - 1], V + first, p, "front")
        back = disc_faces(self.interface_rings[last], V + last + 1, p, "back")
        return np.concatenate([self.faces[keep], front, back])


def build_template(topology: HullTopology, resolution: Resolution | None = None) -> HullTemplate:
    """Stations, faces and trilinear weights of the whole hull (one surface of revolution)."""
    _check_chain(topology)
    res = resolution or Resolution()
    p = res.points_per_ring
    S = len(topology.segments)
    locals_: list[np.ndarray] = [np.zeros((1, 3))]  # nose tip pole, element 0 at u = 0
    elements: list[np.ndarray] = [np.zeros(1, dtype=np.int64)]
    ring_index: list[int] = [-1]  # pole at vertex 0
    station_element: list[int] = [0]
    interface_rings: list[int] = []
    n = 1
    for s, seg in enumerate(topology.segments):
        us = ring_stations(seg.kind, res.rings(seg.kind))
        rhos = profile(seg.kind, us)
        for u, r in zip(us, rhos):
            locals_.append(ring_points(float(u), float(r), p))
            elements.append(np.full(p, s, dtype=np.int64))
            ring_index.append(n)
            station_element.append(s)
            n += p
        if seg.kind != "tail":
            interface_rings.append(ring_index[-1])  # the ring at u = 1 is the interface
    locals_.append(np.array([[1.0, 0.0, 0.0]]))  # tail closing pole
    elements.append(np.full(1, S - 1, dtype=np.int64))
    ring_index.append(-(n + 1))
    station_element.append(S - 1)
    local = np.concatenate(locals_)
    vertex_element = np.concatenate(elements)
    faces = band_faces(ring_index, p)
    # a band belongs to the element owning its back station
    per_band = [station_element[i + 1] for i in range(len(ring_index) - 1)]
    face_element = np.concatenate(
        [np.full(p if (a < 0 or b < 0) else 2 * p, e, dtype=np.int64)
         for a, b, e in zip(ring_index[:-1], ring_index[1:], per_band)]
    )
    w_local = trilinear_weights(local)
    W = np.zeros((local.shape[0], 8 * S))
    for s in range(S):
        rows = vertex_element == s
        W[np.ix_(rows, np.arange(8 * s, 8 * s + 8))] = w_local[rows]
    axis = np.zeros((S + 1, 8 * S))
    for s in range(S):
        axis[s, 8 * s : 8 * s + 8] = trilinear_weights(np.zeros((1, 3)))[0]
    axis[S, 8 * (S - 1) : 8 * S] = trilinear_weights(np.array([[1.0, 0.0, 0.0]]))[0]
    return HullTemplate(
        topology=topology,
        resolution=res,
        faces=faces,
        local=local,
        vertex_element=vertex_element,
        face_element=face_element,
        weights=torch.as_tensor(W, dtype=DTYPE),
        axis_weights=torch.as_tensor(axis, dtype=DTYPE),
        interface_rings=tuple(interface_rings),
        points_per_ring=p,
        element_weights=tuple(w_local[vertex_element == s] for s in range(S)),
        stations=hull_stations([seg.kind for seg in topology.segments],
                               [res.rings(seg.kind) for seg in topology.segments], p),
    )


def hull_vertices(template: HullTemplate, theta: Theta) -> torch.Tensor:
    """Deformed hull vertices [V, 3] in design coordinates."""
    return template.vertices(cage_corners(template.topology, theta))
