"""The vehicle a design record describes, assembled as its metrics were measured.

A design record (core.design.records.DesignRecord) holds the grammar design and θ; its
vehicle is assembled (core.geometry.vehicle.assemble) at the record's depth rating (its
candidate's), on the mesh its metrics hold on (`metrics.mesh_resolution`) and with the hull
rules of its physics preset. Every mesh of a stored design is made here (`RecordedVehicle.mesh`):
the worker's, which the service serves (GET /v1/designs/{id}/mesh), and `auvfleet export`'s,
so the two are the same bytes.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from core.design.records import DesignRecord
from core.geometry.export import mesh_bytes
from core.geometry.segments import Resolution
from core.geometry.vehicle import Vehicle, assemble
from core.grammar import Design
from core.physics import PAPER, HullRules


@dataclass(frozen=True)
class RecordedVehicle:
    """What a design's vehicle is assembled from; `vehicle` assembles it (once)."""

    design: Design  # with θ
    depth_m: float  # the depth rating the hull walls are sized for
    resolution: Resolution | None = None  # None: the default mesh
    hull_rules: HullRules = PAPER.hull

    @classmethod
    def of(cls, record: DesignRecord, depth_m: float | None = None) -> RecordedVehicle:
        """The record's vehicle at its depth rating (or at `depth_m`)."""
        return cls(record.to_design(), record.candidate.depth_m if depth_m is None else depth_m,
                   record.mesh_resolution, record.hull_rules)

    @cached_property
    def vehicle(self) -> Vehicle:
        return assemble(self.design, self.design.theta, depth_m=self.depth_m, catalog=self.design.catalog,
                        resolution=self.resolution, hull_rules=self.hull_rules)

    def mesh(self, fmt: str) -> bytes:
        """The hull mesh the hydrodynamics integrates over, as binary STL or GLB (design coordinates)."""
        return mesh_bytes(self.vehicle.vertices, self.vehicle.faces, fmt)
