"""The static shape of a design: which segments, in which order, holding what.

This is the hand-off between the grammar (which derives it from a design graph)
and the geometry (which turns it plus θ into a mesh and mass properties).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

SegmentKind = Literal["nose", "hull", "tail"]


@dataclass(frozen=True)
class SegmentSpec:
    """One element of the hull chain (nose first, tail last)."""

    node_id: int
    kind: SegmentKind


@dataclass(frozen=True)
class BatterySpec:
    """A battery module inside hull segment `segment` (index into segments)."""

    node_id: int
    segment: int
    model: str


@dataclass(frozen=True)
class BaySpec:
    """The electronics + sonar bay inside hull segment `segment`."""

    node_id: int
    segment: int
    model: str


@dataclass(frozen=True)
class ThrusterSpec:
    """A thruster on segment `segment`.

    main: the aft thruster at the tail end, thrusting along +x, no pos/angle params.
    mirrored: a pair at ±y sharing one pos, angle and thrust per phase.
    """

    node_id: int
    segment: int
    model: str
    main: bool
    mirrored: bool


@dataclass(frozen=True)
class HullTopology:
    segments: tuple[SegmentSpec, ...]
    batteries: tuple[BatterySpec, ...]
    bay: BaySpec
    thrusters: tuple[ThrusterSpec, ...]

    @property
    def n_hulls(self) -> int:
        return sum(1 for s in self.segments if s.kind == "hull")
