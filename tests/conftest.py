"""Shared fixtures. Ray is started lazily: only tests that ask for `ray_cluster` pay for it,
and the whole session shares ONE local instance (2 CPUs, no dashboard)."""
from __future__ import annotations

import os

import pytest

os.environ.setdefault("RAY_AUTH_MODE", "disabled")


@pytest.fixture(scope="session")
def ray_cluster():
    """A local Ray instance for this test session; yields `ray`."""
    import ray

    if not ray.is_initialized():
        ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False,
                 configure_logging=False)
    yield ray
    ray.shutdown()
