"""Mesh export: exactly the vertices and faces the hydrodynamics integrates over,
in design coordinates (nose tip at the origin, hull towards −x)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
import trimesh

from core.errors import InputError

FORMATS = ("stl", "glb")


def hull_trimesh(vertices, faces) -> trimesh.Trimesh:
    """A trimesh of the hull, unprocessed (no merging or reordering)."""
    v = vertices.detach().cpu().numpy() if isinstance(vertices, torch.Tensor) else np.asarray(vertices)
    return trimesh.Trimesh(np.asarray(v, dtype=np.float64), np.asarray(faces, dtype=np.int64), process=False)


def mesh_bytes(vertices, faces, fmt: str) -> bytes:
    """Binary STL or GLB of the mesh."""
    fmt = fmt.lower().lstrip(".")
    if fmt not in FORMATS:
        raise InputError("format", f"must be one of {', '.join(FORMATS)}; got {fmt!r}")
    mesh = hull_trimesh(vertices, faces)
    if fmt == "stl":
        return trimesh.exchange.stl.export_stl(mesh)
    return trimesh.exchange.gltf.export_glb(trimesh.Scene(mesh))


def export_mesh(vertices, faces, path: str | Path) -> Path:
    """Write the mesh to `path`; the format follows the suffix (.stl or .glb)."""
    p = Path(path)
    data = mesh_bytes(vertices, faces, p.suffix or "<none>")
    p.write_bytes(data)
    return p
