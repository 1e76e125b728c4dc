"""What a topology's vehicle rows are, from the topology alone: no geometry, no torch.

`assemble` (core.geometry.vehicle) builds the same names next to the values they name;
this is what the optimiser's set-up needs of them before any θ exists (the thruster rows of
the trim, the fit rows' names, the trim equations that can be non-zero), so the native path
builds no vehicle to learn them (tests/geometry/test_structure.py checks both agree).
"""
from __future__ import annotations

from dataclasses import dataclass

from core.errors import InputError
from core.geometry.hull import pressure_hull_groups
from core.geometry.topology import HullTopology
from core.physics import HullRules

DOME_FIT_KINDS = ("nose", "tail")  # the fairings a hemispherical head sits in (vehicle.DOME_FIT)
SYMMETRIC_EQUATIONS = (0, 2, 4)  # Fx, Fz, My (core.sim.trim)


@dataclass(frozen=True)
class Structure:
    thruster_param: tuple[str, ...]  # θ prefix per thruster row (a mirrored pair is two rows)
    thruster_model: tuple[str, ...]  # catalog model per row
    fit_names: tuple[str, ...]  # walls, then packing (bay diameter, segment length), then domes
    equations: tuple[int, ...]  # the trim equations that can be non-zero


def structure(topo: HullTopology, rules: HullRules) -> Structure:
    """The rows of `assemble(topo, ...)`, in its order; the same InputErrors for misplaced parts."""
    kinds = [s.kind for s in topo.segments]
    S = len(kinds)
    node = [s.node_id for s in topo.segments]
    walls = [f"seg{node[s]}.wall" for s in range(S) if kinds[s] == "hull"]
    domes = []
    if rules.end_caps == "hemispherical":
        for first, last in pressure_hull_groups(kinds):
            for s, sign in ((first, -1), (last, +1)):
                n = s + sign  # the fairing the dome sits in
                if 0 <= n < S and kinds[n] in DOME_FIT_KINDS:
                    domes.append(f"seg{node[s]}.cap_{'front' if sign < 0 else 'back'}")
    # packing: per segment, the bay first, then the batteries as listed
    contents: dict[int, list] = {topo.bay.segment: [("bay", topo.bay)]}
    for b in topo.batteries:
        contents.setdefault(b.segment, []).append(("battery", b))
    packing = []
    for s, items in sorted(contents.items()):
        if not (0 <= s < S) or kinds[s] != "hull":
            raise InputError(f"topology.segment[{s}]", "batteries and the bay must sit in a hull segment")
        packing += [f"bay{spec.node_id}.diameter" for kind, spec in items if kind == "bay"]
        packing.append(f"seg{node[s]}.length")
    params, models = [], []
    for th in topo.thrusters:
        if not th.main and (not (0 <= th.segment < S) or kinds[th.segment] != "hull"):
            raise InputError(f"thr{th.node_id}.segment", "non-main thrusters mount on hull segments")
        rows = 2 if (not th.main and th.mirrored) else 1
        params += [f"thr{th.node_id}"] * rows
        models += [th.model] * rows
    # Every mount the grammar has is symmetric in y: the main thruster on the axis, a single
    # one on top (y = 0, its direction in the x–z plane), a mirrored pair at ±y with one
    # direction; so Fy, Mx and Mz vanish (core.sim.trim.trim_equations).
    return Structure(tuple(params), tuple(models), tuple(walls + packing + domes), SYMMETRIC_EQUATIONS)
