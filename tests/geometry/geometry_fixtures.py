"""Hand-written topologies and θ shared by the geometry tests."""
from __future__ import annotations

from core.geometry.topology import BatterySpec, BaySpec, HullTopology, SegmentSpec, ThrusterSpec


def chain(n_hulls: int, *, batteries=((1, 4),), bay_segment: int = 1, extra_thrusters=()) -> HullTopology:
    """nose (node 0), hulls (nodes 1..H), tail (node H+1); other nodes numbered after."""
    segs = [SegmentSpec(0, "nose")] + [SegmentSpec(i, "hull") for i in range(1, n_hulls + 1)]
    segs.append(SegmentSpec(n_hulls + 1, "tail"))
    bats = tuple(BatterySpec(nid, seg, "li_ion") for seg, nid in batteries)
    thr = [ThrusterSpec(90, n_hulls + 1, "t200", True, False)]
    thr += [ThrusterSpec(nid, seg, "t200", False, mirrored) for nid, seg, mirrored in extra_thrusters]
    return HullTopology(tuple(segs), bats, BaySpec(50, bay_segment, "electronics_sonar"), tuple(thr))


def remus_topology() -> HullTopology:
    """REMUS-100-like: nose, 2 hulls (batteries | bay), tail, main thruster."""
    return chain(2, batteries=((1, 4),), bay_segment=2)


def remus_theta() -> dict[str, float]:
    return {
        "seg0.length": 0.20, "seg1.length": 0.50, "seg2.length": 0.35, "seg3.length": 0.55,
        "iface0.radius": 0.095, "iface1.radius": 0.095, "iface2.radius": 0.095,
        "bat4.length": 0.40, "bat4.pos": 0.5, "bay50.pos": 0.5,
    }
