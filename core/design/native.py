"""The native design evaluation: one C++ call per x gives every row of `TopologyProblem` and its
Jacobian (core/sim/native/design_eval.hpp; docs/model.md §Optimiser).

`native_model(problem, objective)` builds what is fixed for one topology and one task (the chain,
the mesh template, the rings, the packing order, the thruster rows, the physics preset and the
mission constants) as the extension's typed `_native.DesignModel`, checked once, that
`_native.DesignEvaluator` is built from, once per topology.
The torch model of core/design/topology_problem.py stays the reference: tests/design/test_native_eval.py
compares values and Jacobians on random topologies under both presets.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from core.catalog import Catalog
from core.geometry.cage import HullTemplate
from core.geometry.hull import SAFETY_FACTOR, design_pressure, pressure_hull_groups
from core.geometry.smooth import SMOOTH_REL
from core.geometry.topology import HullTopology
from core.mission.energy import WH_TO_J
from core.sim import _native, thruster
from core.sim.fins import ARM_FLOOR, fin_aspect_ratio, foil_form_factor, helmbold_lift_slope
from core.sim.resistance import RE_MIN, resistance_params, uses_resistance

KIND = {"nose": 0, "hull": 1, "tail": 2}
MAX_PARAMETERS = 128  # the extension's largest dual-number capacity
SOFTPLUS_BETA, SOFTPLUS_THRESHOLD = 1e4, 20.0  # core.geometry.vehicle's cap-radius softplus


class NativeProblem(Protocol):
    """What the model reads of a core.design.topology_problem.TopologyProblem (which builds its
    evaluator here, so this module names it by shape instead of importing it)."""

    task: Any  # its DesignTask: depth_m, mass_limit_kg, g, physics, constants
    catalog: Catalog
    topology: HullTopology
    template: HullTemplate
    names: list[str]
    index: dict[str, int]
    lower: np.ndarray
    span: np.ndarray
    positive: np.ndarray
    fit_names: tuple[str, ...]
    shape: Any  # its core.design.topology_shape.TopologyShape (rows, parts)
    equations: tuple[int, ...]
    survey_equations: tuple[int, ...]


@dataclass(frozen=True)
class NativeParts:
    """The DesignModel's parts that only the topology fixes (core.design.topology_shape keeps
    them with its shape): the chain, the mesh template, the rings, the packing, the thrusters."""

    kind: np.ndarray
    len_idx: np.ndarray
    rad_idx: np.ndarray
    groups: np.ndarray
    mesh: Any  # _native.MeshTemplate
    rings: Any  # _native.Rings
    items: list  # _native.PackItem, in packing order
    thrusters: list  # _native.ThrusterSpec


def native_parts(topo: HullTopology, cat: Catalog, tpl: HullTemplate, idx: dict[str, int]) -> NativeParts:
    """The topology's fixed parts of the `_native.DesignModel` (θ indices from `idx`)."""
    kinds = [s.kind for s in topo.segments]
    st = tpl.stations
    # packing order (core.geometry.vehicle.assemble): by segment; the bay first, then batteries as listed
    contents: dict[int, list] = {topo.bay.segment: [("bay", topo.bay)]}
    for b in topo.batteries:
        contents.setdefault(b.segment, []).append(("battery", b))
    items = []
    for s, entries in sorted(contents.items()):
        for kind, spec in entries:
            if kind == "bay":
                bay = cat.bay(spec.model)
                items.append(_native.PackItem(s, False, -1, idx[f"bay{spec.node_id}.pos"], length=bay.length_m,
                                              radius=0.5 * bay.diameter_m, mass=bay.mass_kg))
            else:
                bat = cat.battery(spec.model)
                items.append(_native.PackItem(s, True, idx[f"bat{spec.node_id}.length"], idx[f"bat{spec.node_id}.pos"],
                                              density=bat.density_kg_m3, fraction=bat.diameter_fraction,
                                              specific_energy=bat.specific_energy_wh_per_kg))

    thrusters = []
    for t in topo.thrusters:
        model = cat.thruster(t.model)
        mode = 0 if t.main else (2 if t.mirrored else 1)
        pos = 0 if t.main else idx[f"thr{t.node_id}.pos"]
        ang = 0 if t.main else idx[f"thr{t.node_id}.angle"]
        thrusters.append(_native.ThrusterSpec(mode, t.segment, pos, ang, model.mass_kg, model.volume_m3))
    return NativeParts(
        kind=np.array([KIND[k] for k in kinds]),
        len_idx=np.array([idx[f"seg{s.node_id}.length"] for s in topo.segments]),
        rad_idx=np.array([idx[f"iface{k}.radius"] for k in range(len(kinds) - 1)]),
        groups=np.array(pressure_hull_groups(kinds), dtype=np.int64).reshape(-1, 2),
        mesh=_native.MeshTemplate(tpl.local, tpl.vertex_element, tpl.faces),
        rings=_native.Rings(st.points_per_ring, st.u, st.rho, st.element, st.band_a, st.band_b,
                            st.membership.numpy().argmax(axis=1)),
        items=items, thrusters=thrusters)


def native_model(prob: NativeProblem, objective: dict[str, float]) -> Any:
    """The `_native.DesignModel` of a `TopologyProblem` (its typed parts are checked once, in
    design_bindings.cpp); `objective`: eq. (14)'s constants and the rows' scales (lambda, tau_s,
    objective_scale, bg_min_fraction: core.design.topology_problem's)."""
    task, cat, idx = prob.task, prob.catalog, prob.index
    phys, c = task.physics, task.constants
    parts = prob.shape.native
    material, fairing = cat.hull_material(None), cat.fairing_material()

    hydro, hull = phys.hydro, phys.hull
    return _native.DesignModel(
        lower=prob.lower, span=prob.span, positive=prob.positive.astype(np.int64),
        kind=parts.kind, len_idx=parts.len_idx, rad_idx=parts.rad_idx, groups=parts.groups,
        mesh=parts.mesh, rings=parts.rings,
        hull=_native.PressureHull(
            pressure=float(design_pressure(task.depth_m, c.rho, SAFETY_FACTOR)), density=material.density_kg_m3,
            yield_strength=material.yield_strength_pa, youngs=material.youngs_modulus_pa,
            poisson=material.poisson_ratio, fair_density=fairing.density_kg_m3, fair_thickness=fairing.thickness_m,
            finite_length=hull.buckling == "finite_length", hemi=hull.end_caps == "hemispherical",
            knockdown=hull.knockdown, cap_knockdown=hull.cap_knockdown),
        smoothing=_native.Smoothing(SMOOTH_REL, SOFTPLUS_BETA, SOFTPLUS_THRESHOLD),
        items=parts.items, thrusters=parts.thrusters,
        row_thrust_t=prob.shape.rows_transit, row_thrust_s=prob.shape.rows_survey,
        row_disk=prob.shape.disk_areas, row_body=prob.shape.thruster_diameters,
        row_pmax=prob.shape.rated_power_w,
        hydro=_native.HullWrench(
            per_triangle=hydro.per_triangle, resistance=uses_resistance(hydro), ittc=hydro.friction == "ittc57",
            hoerner=hydro.form_factor == "hoerner", prismatic_ref=hydro.prismatic_ref, taper_drag=hydro.taper_drag,
            taper_front_cd=hydro.taper_front_cd, taper_base_cd=hydro.taper_base_cd,
            tail_min_fineness=hydro.tail_min_fineness, curves=hydro.curves.as_array(),
            resist_params=resistance_params(hydro), nu_k=hydro.kinematic_viscosity_m2s, front_cp=hydro.front_cp,
            base_cp=hydro.base_cp, app_cd=hydro.appendage_cd, re_min=RE_MIN,
            drag_scale=float(getattr(task, "drag_scale", 1.0))),
        fins=_native.FinSizing(on=hydro.fins, margin=hydro.fin_margin, position=hydro.fin_position,
                          cla=float(helmbold_lift_slope(fin_aspect_ratio(hydro))),
                          panel_aspect=hydro.fin_panel_aspect, kf=foil_form_factor(hydro.fin_thickness),
                          arm_floor=ARM_FLOOR),
        mission=_native.Mission(rho=c.rho, g=task.g, transit_m=c.transit_distance_m, charge_s=c.charge_time_s,
                                eta=c.eta, core_w=c.core_power_w, sonar_w=c.sonar_power_w, swath=c.swath_m,
                                overlap=c.overlap, usable=c.usable_fraction, mass_limit=task.mass_limit_kg,
                                wh_to_j=WH_TO_J),
        propulsion=_native.Propulsion(
            thrust_speed=phys.propulsion.power == "thrust_speed",
            thrust_axial=phys.propulsion.power == "thrust_speed_axial", power_limit=phys.propulsion.rated_power,
            tau_abs=thruster.THRUST_SMOOTHING_N, sign_eps=thruster.SIGN_SMOOTHING_N,
            inflow_delta=thruster.INFLOW_SMOOTHING_MS, inflow_guard=thruster.INFLOW_GUARD_MS),
        v_transit_idx=idx["op.v_transit"], v_survey_idx=idx["op.v_survey"],
        eq_t=np.array(prob.equations, dtype=np.int64), eq_s=np.array(prob.survey_equations, dtype=np.int64),
        objective=_native.Objective(lam=objective["lambda"], tau_s=objective["tau_s"],
                                    scale=objective["objective_scale"], bg_min_fraction=objective["bg_min_fraction"]),
        n_fit=len(prob.fit_names),
    )


def native_evaluator(prob: NativeProblem, objective: dict[str, float]) -> Any:
    """The extension's evaluator for `prob`, or None where it does not apply (θ too long)."""
    if len(prob.names) > MAX_PARAMETERS:
        return None
    return _native.DesignEvaluator(native_model(prob, objective))


__all__ = ["MAX_PARAMETERS", "NativeParts", "NativeProblem", "native_evaluator", "native_model", "native_parts"]
