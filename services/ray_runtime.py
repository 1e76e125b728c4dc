"""Connecting to Ray: a new local instance (embedded) or an existing cluster."""
from __future__ import annotations

import os
from typing import Any

import ray

from .settings import Settings


def ensure_ray(settings: Settings) -> None:
    """Initialise Ray once per process (no-op if already initialised)."""
    if ray.is_initialized():
        return
    os.environ.setdefault("RAY_AUTH_MODE", "disabled")
    address = settings.effective_ray_address
    if address is None:
        # "local" always starts a fresh instance, never joins another user's cluster.
        ray.init(
            address="local",
            num_cpus=settings.ray_num_cpus,
            include_dashboard=False,
            log_to_driver=False,
            configure_logging=False,
        )
    else:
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
    except Exception as exc:  # noqa: BLE001 - reported by /healthz
        return {"ok": False, "cpus": 0, "address": None, "error": f"{type(exc).__name__}: {exc}"}
