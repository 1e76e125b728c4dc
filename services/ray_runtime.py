"""Connecting to Ray: a new local instance (embedded) or an existing cluster.

The embedded instance is closed to the network and to other local users:
- every port of it (GCS, raylet, object/node manager, agents, workers) listens on
  127.0.0.1 only. Ray binds loopback when the node's IP is loopback, which it is in
  its single-machine mode (RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0);
- Ray token authentication is on, with a new random token for each instance
  (RAY_AUTH_TOKEN in the environment that Ray's own processes inherit; never on disk),
  so other local users cannot connect a driver to it either.
"""
from __future__ import annotations

import os
import secrets
from typing import Any

import ray

from .settings import Settings, is_loopback

LOOPBACK = "127.0.0.1"


def start_local_ray(num_cpus: int | None) -> None:
    """Start a fresh local Ray instance bound to loopback, with token authentication."""
    from ray._private import ray_constants
    from ray._raylet import AuthenticationTokenLoader, Config

    # Inherited by the GCS, the raylet, the agents and the workers Ray spawns.
    os.environ["RAY_AUTH_MODE"] = "token"
    os.environ["RAY_AUTH_TOKEN"] = secrets.token_hex(32)  # a new one for each instance
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    # This process read both settings when it imported Ray: re-read them (Ray does the
    # same when it turns token mode on by itself).
    Config.initialize("")
    AuthenticationTokenLoader.instance().reset_cache()
    single_machine = ray_constants.ENABLE_RAY_CLUSTER
    ray_constants.ENABLE_RAY_CLUSTER = False  # else ray.init maps 127.0.0.1 to a network IP
    try:
        # "local" always starts a fresh instance, never joins another user's cluster.
        ray.init(
            address="local",
            num_cpus=num_cpus,
            _node_ip_address=LOOPBACK,
            include_dashboard=False,
            log_to_driver=False,
            configure_logging=False,
        )
    finally:
        ray_constants.ENABLE_RAY_CLUSTER = single_machine
    gcs = ray.get_runtime_context().gcs_address or ""
    if not is_loopback(gcs.rsplit(":", 1)[0]):
        ray.shutdown()
        raise RuntimeError(f"the embedded Ray bound {gcs!r}, not loopback: refusing to run")


def ensure_ray(settings: Settings) -> None:
    """Initialise Ray once per process (no-op if already initialised)."""
    if ray.is_initialized():
        return
    address = settings.effective_ray_address
    if address is None:
        start_local_ray(settings.ray_num_cpus)
    else:
        # A cluster: its RAY_AUTH_MODE / RAY_AUTH_TOKEN come from the environment.
        ray.init(address=address, log_to_driver=False, configure_logging=False)


def shutdown_ray(settings: Settings) -> None:
    """Stop the local instance this process started (a cluster is left running)."""
    if ray.is_initialized() and settings.effective_ray_address is None:
        ray.shutdown()


def ray_status() -> dict[str, Any]:
    """{"ok", "cpus", "address"} of the connected cluster (ok=False if not connected)."""
    if not ray.is_initialized():
        return {"ok": False, "cpus": 0, "address": None, "error": "Ray is not initialised"}
    try:
        resources = ray.cluster_resources()
        context = ray.get_runtime_context()
        return {
            "ok": True,
            "cpus": int(resources.get("CPU", 0)),
            "address": getattr(context, "gcs_address", None),
            "error": None,
        }
    except Exception as exc:
        return {"ok": False, "cpus": 0, "address": None, "error": f"{type(exc).__name__}: {exc}"}
