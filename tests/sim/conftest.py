"""Shared meshes for the simulator tests."""
from __future__ import annotations

import numpy as np
import pytest

from core.sim.example_hull import remus_like_body, remus_like_hull


def random_mesh(seed: int, n_vertices: int = 14, n_faces: int = 20, scale: float = 0.5):
    """Random triangle soup (non-degenerate with probability 1) from a seed."""
    rng = np.random.default_rng(seed)
    vertices = rng.normal(size=(n_vertices, 3)) * scale
    faces = np.array([rng.choice(n_vertices, 3, replace=False) for _ in range(n_faces)], dtype=np.int64)
    return vertices, faces


def random_nu(seed: int, speed: float = 1.5, spin: float = 0.8) -> np.ndarray:
    rng = np.random.default_rng(seed + 1000)
    return np.concatenate([rng.normal(size=3) * speed, rng.normal(size=3) * spin])


@pytest.fixture(scope="session")
def hull():
    return remus_like_hull(n_along=30, n_around=24)


@pytest.fixture(scope="session")
def body():
    return remus_like_body(n_along=30, n_around=24)
