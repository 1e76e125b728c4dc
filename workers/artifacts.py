"""The picture (PNG) of a best design, made in the worker (its meshes: core.design.record_vehicle)."""
from __future__ import annotations

import tempfile
from pathlib import Path

from core.design.record_vehicle import RecordedVehicle
from core.report.render import render_vehicle


def render_png(vehicle: RecordedVehicle, survey_rate_m2s: float) -> bytes:
    """A Fig. 3-style picture with the survey rate and the depth rating in the title."""
    title = f"{vehicle.design.explain()}\n{survey_rate_m2s:.3f} m²/s at {vehicle.depth_m:g} m"
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "design.png"
        render_vehicle(vehicle.vehicle, path, title)
        return path.read_bytes()
