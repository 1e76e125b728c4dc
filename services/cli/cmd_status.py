"""`auvfleet status ID`: a mission's state and per-design progress."""
from __future__ import annotations

from ._client import add_mission_view, status_table


def register(subparsers) -> None:
    add_mission_view(subparsers, "status", "state and per-design progress of a mission", "", status_table)
