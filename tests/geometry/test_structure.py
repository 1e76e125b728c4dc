"""core.geometry.structure (the rows a topology's vehicle has, from the topology alone) against
the rows `assemble` builds next to their values, and the set-up that uses it
(core.design.topology_shape): one shape per topology, shared by every cell, and no vehicle
assembled on the native path."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from core.design.topology_problem import OPTIMISATION_MESH, DesignTask, TopologyProblem
from core.design.topology_shape import ShapeCache
from core.errors import InputError
from core.geometry import vehicle as vehicle_module
from core.geometry.cage import build_template
from core.geometry.structure import structure
from core.geometry.topology import ThrusterSpec
from core.geometry.vehicle import assemble
from core.grammar import sample_design
from core.physics import physics_preset
from core.sim.trim import trim_equations

PRESETS = ("paper", "engineering")  # flat caps and a long tube; hemispherical heads and finite length


@pytest.mark.parametrize("preset", PRESETS)
def test_structure_names_the_rows_assemble_builds(catalog, preset):
    rules = physics_preset(preset).hull
    domes = 0
    for seed in range(80):
        design = sample_design(seed, catalog=catalog)
        topo = design.topology()
        v = assemble(topo, dict(design.theta), depth_m=400.0, catalog=catalog, full=False, hull_rules=rules,
                     template=build_template(topo, OPTIMISATION_MESH))
        st = structure(topo, rules)
        assert st.thruster_param == v.thruster_param
        assert st.thruster_model == v.thruster_model
        assert st.fit_names == v.fit_names and len(st.fit_names) == v.fit.shape[-1]
        assert st.equations == trim_equations(v.thruster_pos.numpy(), v.thruster_dir.numpy())
        domes += sum(".cap_" in n for n in st.fit_names)
    assert (domes > 0) == (rules.end_caps == "hemispherical")


def test_misplaced_parts_raise_what_assemble_raises(catalog):
    design = sample_design(0, catalog=catalog)
    topo = design.topology()
    rules = physics_preset("paper").hull
    extra = next(t for t in topo.thrusters if not t.main)
    nose = next(i for i, s in enumerate(topo.segments) if s.kind == "nose")
    bad = dataclasses.replace(topo, thrusters=tuple(
        dataclasses.replace(t, segment=nose) if t is extra else t for t in topo.thrusters))
    assert isinstance(extra, ThrusterSpec)
    with pytest.raises(InputError) as a:
        assemble(bad, dict(design.theta), depth_m=400.0, catalog=catalog, full=False, hull_rules=rules)
    with pytest.raises(InputError) as b:
        structure(bad, rules)
    assert str(a.value) == str(b.value)


def test_one_shape_per_topology_shared_by_every_cell(catalog):
    shapes = ShapeCache()
    designs = [sample_design(seed, catalog=catalog) for seed in range(6)]
    cells = [(150.0, 100.0), (500.0, 600.0), (300.0, 2000.0)]
    x_of = {}
    for mass, depth in cells:
        task = DesignTask(mass, depth, catalog=catalog, physics=physics_preset("engineering"))
        for d in designs:
            cached = TopologyProblem(d, task, shapes)
            fresh = TopologyProblem(d, task)
            x = x_of.setdefault(d.topology_hash(), cached.to_x(dict(d.theta)))
            a, b = cached.evaluate(x, True), fresh.evaluate(x, True)
            np.testing.assert_array_equal(np.r_[a.f, a.eq, a.ineq], np.r_[b.f, b.eq, b.ineq])
            np.testing.assert_array_equal(np.vstack([a.df, a.deq, a.dineq]), np.vstack([b.df, b.deq, b.dineq]))
    assert len(shapes) == len({d.topology() for d in designs})
    assert shapes.misses == len(shapes) and shapes.hits == len(cells) * len(designs) - len(shapes)
    # a different template (resolution) or hull rules is a different shape
    other = DesignTask(500.0, 600.0, catalog=catalog, physics=physics_preset("paper"))
    TopologyProblem(designs[0], other, shapes)
    assert shapes.misses == len(designs) + 1


def test_the_native_set_up_assembles_no_vehicle(catalog, monkeypatch):
    """TopologyProblem on the native path, and SLSQP on it, never call the torch vehicle."""
    from core.design.continuous import optimize_topology

    def refuse(*args, **kwargs):
        raise AssertionError("assemble called on the native path")

    monkeypatch.setattr(vehicle_module, "assemble", refuse)
    monkeypatch.setattr(TopologyProblem, "vehicle", refuse)
    task = DesignTask(500.0, 600.0, catalog=catalog, physics=physics_preset("paper"))
    design = sample_design(2, catalog=catalog)
    prob = TopologyProblem(design, task)
    res = optimize_topology(design, task, problem=prob, metrics=False)
    assert res.success and res.metrics == {}
    assert "rows_transit" not in vars(prob)  # the torch index tensors were never built
