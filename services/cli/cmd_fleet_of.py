"""`auvfleet fleet-of ID`: the fleet of a finished mission, its time and Table II."""
from __future__ import annotations

from ._client import add_mission_view, fleet_text


def register(subparsers) -> None:
    add_mission_view(subparsers, "fleet-of", "the optimal fleet of a finished mission", "/fleet", fleet_text)
