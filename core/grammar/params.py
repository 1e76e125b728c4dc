"""The layout of θ for a topology: names, bounds, scales, defaults (docs/internals.md)."""
from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from core.catalog import Catalog
from core.errors import InputError
from core.geometry.topology import HullTopology


class Designed(Protocol):
    """What the layout reads of a design: a core.grammar.Design (which imports this module)."""

    @property
    def catalog(self) -> Catalog: ...

    def topology(self) -> HullTopology: ...


@dataclass(frozen=True)
class ParamSpec:
    """One θ entry: optimisation works on (value / scale) within [lower, upper]."""

    name: str
    lower: float
    upper: float
    scale: float
    default: float
    unit: str

    def range_text(self) -> str:
        return f"[{self.lower:g}, {self.upper:g}] {self.unit}".rstrip()


# Bounds (docs/internals.md, θ table).
FAIRING_LENGTH = (0.1, 1.5)
HULL_LENGTH = (0.1, 3.0)
RADIUS = (0.05, 0.6)
BATTERY_LENGTH = (0.05, 3.0)
SPEED = (0.2, 3.0)

# A REMUS-100-like starting vehicle: D 0.2 m, nose 0.25 m, tail 0.45 m.
DEFAULT_RADIUS = 0.10
DEFAULT_NOSE, DEFAULT_TAIL = 0.25, 0.45
DEFAULT_V_TRANSIT, DEFAULT_V_SURVEY = 1.5, 1.0
DEFAULT_MAIN_THRUST = {"transit": 10.0, "survey": 5.0}  # N, about the drag at these speeds


def parameter_layout(design: Designed, catalog: Catalog | None = None) -> list[ParamSpec]:
    """θ entries in a fixed order: chain lengths, interface radii, batteries, bay,
    extra-thruster placement, speeds, thrusts. Deterministic for a topology."""
    cat = catalog if catalog is not None else design.catalog
    topo = design.topology()
    bay_model = cat.bay(topo.bay.model)
    specs: list[ParamSpec] = []

    n_bat = {k: 0 for k in range(len(topo.segments))}
    for b in topo.batteries:
        n_bat[b.segment] += 1

    def free_length(k: int) -> float:
        # Room for batteries: they fill about half of it by default.
        return max(0.5, 0.4 * n_bat[k])

    for k, seg in enumerate(topo.segments):
        if seg.kind == "hull":
            length = free_length(k) + (bay_model.length_m if topo.bay.segment == k else 0.0)
            lo, hi = HULL_LENGTH
        else:
            length = DEFAULT_NOSE if seg.kind == "nose" else DEFAULT_TAIL
            lo, hi = FAIRING_LENGTH
        specs.append(ParamSpec(f"seg{seg.node_id}.length", lo, hi, 0.5, min(length, hi), "m"))
    for i in range(topo.n_hulls + 1):
        # wide enough for the bay (plus a wall) by default
        radius = max(DEFAULT_RADIUS, 0.5 * bay_model.diameter_m + 0.03)
        specs.append(ParamSpec(f"iface{i}.radius", *RADIUS, 0.1, radius, "m"))
    for b in topo.batteries:
        each = 0.5 * free_length(b.segment) / n_bat[b.segment]
        specs.append(ParamSpec(f"bat{b.node_id}.length", *BATTERY_LENGTH, 0.5, each, "m"))
        specs.append(ParamSpec(f"bat{b.node_id}.pos", 0.0, 1.0, 1.0, 0.5, ""))
    specs.append(ParamSpec(f"bay{topo.bay.node_id}.pos", 0.0, 1.0, 1.0, 0.5, ""))
    extras = [t for t in topo.thrusters if not t.main]
    for t in extras:
        specs.append(ParamSpec(f"thr{t.node_id}.pos", 0.0, 1.0, 1.0, 0.5, ""))
        specs.append(ParamSpec(f"thr{t.node_id}.angle", -math.pi / 2, math.pi / 2, 1.0, 0.0, "rad"))
    specs.append(ParamSpec("op.v_transit", *SPEED, 1.0, DEFAULT_V_TRANSIT, "m/s"))
    specs.append(ParamSpec("op.v_survey", *SPEED, 1.0, DEFAULT_V_SURVEY, "m/s"))
    for t in topo.thrusters:
        model = cat.thruster(t.model)
        for phase in ("transit", "survey"):
            default = DEFAULT_MAIN_THRUST[phase] if t.main else 0.0
            specs.append(
                ParamSpec(
                    f"thr{t.node_id}.thrust_{phase}",
                    -model.max_reverse_n,
                    model.max_forward_n,
                    model.max_forward_n,
                    min(default, model.max_forward_n),
                    "N",
                )
            )
    return specs


def default_theta(design: Designed, catalog: Catalog | None = None) -> dict[str, float]:
    """The layout's defaults: a sensible starting vehicle."""
    return {p.name: p.default for p in parameter_layout(design, catalog)}


def validate_theta(
    design: Designed, theta: Mapping[str, Any], catalog: Catalog | None = None
) -> dict[str, float]:
    """θ as floats in layout order; InputError naming the parameter and its range."""
    if not isinstance(theta, Mapping):
        raise InputError("theta", "must be a mapping of parameter name to number")
    layout = parameter_layout(design, catalog)
    names = {p.name for p in layout}
    for name in theta:
        if name not in names:
            raise InputError(str(name), "unknown parameter for this topology; "
                             f"expected: {', '.join(p.name for p in layout)}")
    out: dict[str, float] = {}
    for p in layout:
        if p.name not in theta:
            raise InputError(p.name, f"missing; give a value in {p.range_text()}")
        v = theta[p.name]
        if isinstance(v, bool):
            raise InputError(p.name, f"must be a number in {p.range_text()}, not a boolean")
        try:
            x = float(v) if isinstance(v, numbers.Real) or hasattr(v, "__float__") else None
        except (TypeError, ValueError, RuntimeError):
            x = None
        if x is None:
            raise InputError(p.name, f"must be a number in {p.range_text()}, got {v!r}")
        if not math.isfinite(x) or not p.lower <= x <= p.upper:
            raise InputError(p.name, f"{x!r} is outside {p.range_text()}")
        out[p.name] = x
    return out
