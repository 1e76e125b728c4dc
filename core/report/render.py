"""Pictures of a design, as the paper's Fig. 3: translucent hull, batteries yellow,
thrusters red, the electronics + sonar bay blue (end caps grey).

Two panels: a 3D view and a side elevation (x–z, z down drawn downwards).
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon, Rectangle
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from core.geometry.vehicle import Vehicle, assemble

COLOURS = {"battery": "#f2c500", "bay": "#2f6fd6", "thruster": "#d62f2f", "end_cap": "#808080"}
HULL_COLOUR = "#7fa7c9"


def _np(x) -> np.ndarray:
    return x.detach().cpu().numpy() if hasattr(x, "detach") else np.asarray(x)


def _cylinder(centre: np.ndarray, axis: np.ndarray, radius: float, length: float, n: int = 20):
    """Vertex grid (2, n, 3) of a cylinder's side along `axis`."""
    axis = axis / np.linalg.norm(axis)
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    phi = np.linspace(0, 2 * np.pi, n)
    ring = radius * (np.outer(np.cos(phi), e1) + np.outer(np.sin(phi), e2))
    ends = [centre - 0.5 * length * axis, centre + 0.5 * length * axis]
    return np.stack([e + ring for e in ends])


def _draw_3d(ax, vehicle: Vehicle) -> None:
    V = _np(vehicle.vertices)
    # drawn with z up (design z points down)
    flip = np.array([1.0, 1.0, -1.0])
    tris = (V * flip)[vehicle.faces]
    ax.add_collection3d(
        Poly3DCollection(tris, facecolor=HULL_COLOUR, edgecolor=(0.3, 0.4, 0.5, 0.15), linewidths=0.2, alpha=0.18)
    )
    for pl in vehicle.placements:
        c = _np(pl.centre) * flip
        if pl.kind == "thruster":
            axis = _np(pl.direction) * flip
        else:
            axis = np.array([1.0, 0.0, 0.0])
        g = _cylinder(c, axis, float(pl.radius), max(float(pl.length), 1e-3))
        ax.plot_surface(g[..., 0], g[..., 1], g[..., 2], color=COLOURS[pl.kind], shade=True, alpha=0.95, linewidth=0)
    pts = [V * flip] + [_np(pl.centre)[None] * flip for pl in vehicle.placements]
    allp = np.concatenate(pts)
    lo, hi = allp.min(0), allp.max(0)
    R = max(float(np.abs(allp[:, 1:]).max()), 1e-3) * 1.25
    lo[1:], hi[1:] = -R, R
    pad = 0.05 * float(hi[0] - lo[0])
    lo[0], hi[0] = lo[0] - pad, hi[0] + pad
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(hi - lo), zoom=1.15)
    ax.set_proj_type("ortho")
    ax.view_init(elev=20, azim=-65)
    ax.set_yticks([])
    ax.set_zticks([])


def draw_side(ax, vehicle: Vehicle, *, legend: bool = True, labels: bool = True) -> None:
    """Side elevation (x–z) of a vehicle on a matplotlib axis."""
    V = _np(vehicle.vertices)
    # silhouette: the outline of the surface of revolution in the x–z plane
    r = np.hypot(V[:, 1], V[:, 2])
    xr = np.round(V[:, 0], 9)
    prof_x = np.unique(xr)[::-1]  # stations from the nose tip aft
    prof_r = np.array([r[xr == k].max() for k in prof_x])
    outline = np.concatenate([np.column_stack([prof_x, prof_r]), np.column_stack([prof_x[::-1], -prof_r[::-1]])])
    ax.add_patch(Polygon(outline, closed=True, facecolor=HULL_COLOUR, edgecolor="#3a5a78", alpha=0.25))
    for pl in vehicle.placements:
        c = _np(pl.centre)
        rad, L = float(pl.radius), float(pl.length)
        if pl.kind == "thruster":
            d = _np(pl.direction)
            # a red bar along the thrust direction, in the x–(−z) plane
            u = np.array([d[0], -d[2]])
            n = np.array([-u[1], u[0]])
            p0 = np.array([c[0], -c[2]])
            corners = [p0 - 0.5 * L * u - rad * n, p0 + 0.5 * L * u - rad * n,
                       p0 + 0.5 * L * u + rad * n, p0 - 0.5 * L * u + rad * n]
            ax.add_patch(Polygon(corners, closed=True, facecolor=COLOURS["thruster"], edgecolor="#333333",
                                 linewidth=0.6, alpha=0.9))
            ax.annotate("", xy=p0 + 0.9 * L * u, xytext=p0, arrowprops=dict(arrowstyle="->", color="#801010"))
        else:
            ax.add_patch(Rectangle((c[0] - 0.5 * L, -c[2] - rad), L, 2 * rad, facecolor=COLOURS[pl.kind],
                                   edgecolor="#333333", linewidth=0.6, alpha=0.9))
    ax.plot([_np(vehicle.cg)[0]], [-_np(vehicle.cg)[2]], "k+", ms=10, label="CG")
    ax.plot([_np(vehicle.cb)[0]], [-_np(vehicle.cb)[2]], "o", mfc="none", mec="k", ms=7, label="CB")
    ax.set_aspect("equal")
    ax.autoscale_view()
    lo, hi = V.min(0), V.max(0)
    pad = 0.08 * float(hi[0] - lo[0])
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    R = float(np.abs(V[:, 1:]).max())
    ax.set_ylim(-1.6 * R - pad, 1.6 * R + pad)
    if labels:
        ax.set_xlabel("x (m), nose at 0")
        ax.set_ylabel("−z (m)")
    if legend:
        ax.legend(loc="upper right", fontsize=7)


def render_vehicle(vehicle: Vehicle, path: str | Path, title: str | None = None, *, dpi: int = 120) -> Path:
    """Draw an assembled vehicle to `path` (PNG, or any format matplotlib knows by suffix)."""
    fig = plt.figure(figsize=(9, 6))
    grid = fig.add_gridspec(2, 1, height_ratios=(0.9, 1))
    ax3 = fig.add_subplot(grid[0], projection="3d")
    _draw_3d(ax3, vehicle)
    ax2 = fig.add_subplot(grid[1])
    draw_side(ax2, vehicle)
    summary = (
        f"L {float(vehicle.length):.2f} m, D {float(vehicle.max_diameter):.3f} m, "
        f"mass {float(vehicle.mass):.1f} kg, displaced {1000 * float(vehicle.volume):.1f} L, "
        f"battery {float(vehicle.battery_energy_wh) / 1000:.2f} kWh"
    )
    fig.suptitle((title + "\n" if title else "") + summary, fontsize=10)
    fig.tight_layout()
    p = Path(path)
    fig.savefig(p, dpi=dpi)
    plt.close(fig)
    return p


def render_design(design, path: str | Path, title: str | None = None, *, depth_m: float = 100.0,
                  catalog=None, resolution=None) -> Path:
    """Draw a grammar Design (its θ, or the default θ when it has none) at depth rating `depth_m`."""
    if design.theta is None:
        design = design.with_default_theta()
    cat = catalog if catalog is not None else design.catalog
    vehicle = assemble(design, design.theta, depth_m=depth_m, catalog=cat, resolution=resolution)
    return render_vehicle(vehicle, path, title if title is not None else design.explain())
