"""What a topology's design problem is before any cell: its θ layout, hull template, rows and
the native evaluation's fixed parts (docs/model.md §Optimiser, "set-up").

`TopologyShape.build` derives it from the topology alone (no vehicle is assembled and no torch
object is built: the rows come from core.geometry.structure). It depends on the topology, the
catalog, the template's resolution and the hull rules, never on a cell's mass limit or depth, so
a `ShapeCache` keeps one per topology shape and every cell's `TopologyProblem` reuses it.
"""
from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numpy as np

from core.catalog import Catalog
from core.design.native import native_parts
from core.geometry.cage import HullTemplate, build_template
from core.geometry.segments import Resolution
from core.geometry.structure import Structure, structure
from core.geometry.topology import HullTopology
from core.grammar import Design, parameter_layout
from core.grammar.params import ParamSpec
from core.physics import HullRules
from core.sim.thruster import disk_area


@dataclass(frozen=True)
class TopologyShape:
    topology_hash: str
    topology: HullTopology
    layout: tuple[ParamSpec, ...]
    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    positive: np.ndarray  # entries θ requires > 0 (lengths, radii)
    template: HullTemplate
    structure: Structure
    rows_transit: np.ndarray  # θ index of each thruster row's thrust, per phase
    rows_survey: np.ndarray
    disk_areas: np.ndarray  # per row, m²
    rated_power_w: np.ndarray
    thruster_diameters: np.ndarray  # body diameters, m (every thruster is external)
    native: Any  # core.design.native.NativeParts, the extension's typed fixed parts

    @property
    def span(self) -> np.ndarray:
        return self.upper - self.lower

    @classmethod
    def build(cls, design: Design, catalog: Catalog, resolution: Resolution, rules: HullRules,
              topology: HullTopology | None = None) -> TopologyShape:
        topology = topology if topology is not None else design.topology()
        layout = tuple(parameter_layout(design, catalog))
        names = tuple(p.name for p in layout)
        index = {n: i for i, n in enumerate(names)}
        st = structure(topology, rules)
        template = build_template(topology, resolution)
        models = [catalog.thruster(m) for m in st.thruster_model]
        shape = cls(
            topology_hash=design.topology_hash(), topology=topology, layout=layout, names=names,
            lower=np.array([p.lower for p in layout]), upper=np.array([p.upper for p in layout]),
            positive=np.array([n.endswith(".length") or n.endswith(".radius") for n in names]),
            template=template, structure=st,
            rows_transit=np.array([index[f"{p}.thrust_transit"] for p in st.thruster_param], dtype=np.int64),
            rows_survey=np.array([index[f"{p}.thrust_survey"] for p in st.thruster_param], dtype=np.int64),
            disk_areas=np.array([disk_area(m.prop_diameter_m) for m in models], dtype=float),
            rated_power_w=np.array([m.max_power_w for m in models], dtype=float),
            thruster_diameters=np.array([m.body_diameter_m for m in models], dtype=float),
            native=None)
        object.__setattr__(shape, "native", native_parts(topology, catalog, template, index))
        return shape


class ShapeCache:
    """TopologyShapes by (topology, catalog, template resolution, hull rules), the least
    recently used dropped beyond `size`. The key is the HullTopology itself, node ids
    included: θ's names carry them, and two isomorphic graphs share a topology hash, not
    names. One per process is enough (a Ray worker keeps one for all its tasks); a problem
    built without one builds its shape afresh."""

    def __init__(self, size: int = 2048):
        self.size = size
        self._shapes: OrderedDict[tuple, TopologyShape] = OrderedDict()
        self._catalogs: dict[int, Catalog] = {}  # keeps each keyed catalog alive (its id is its key)
        self._lock = threading.Lock()  # a cancelled task's thread may still be building one
        self.hits = self.misses = 0

    def get(self, design: Design, catalog: Catalog, resolution: Resolution, rules: HullRules) -> TopologyShape:
        topology = design.topology()
        key = (topology, id(catalog), resolution, rules)
        with self._lock:
            shape = self._shapes.get(key)
            if shape is not None:
                self.hits += 1
                self._shapes.move_to_end(key)
                return shape
            self.misses += 1
        shape = TopologyShape.build(design, catalog, resolution, rules, topology)
        with self._lock:
            self._catalogs[id(catalog)] = catalog
            self._shapes[key] = shape
            if len(self._shapes) > self.size:
                self._shapes.popitem(last=False)
        return shape

    def __len__(self) -> int:
        return len(self._shapes)
