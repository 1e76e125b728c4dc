"""One topology's continuous design problem (paper eq. 14, docs/model.md §Mission and objective).

Variables: θ of the topology (core.grammar.params layout), optimised as
x = (θ − lower) / (upper − lower) ∈ [0, 1].

    minimise   −a_sortie / t_sortie + λ exp(−t_survey / τ)          eq. (14)
    subject to trim in transit and in survey (equalities, dimensionless)
               t_survey ≥ 0,  m ≤ m_max,  components fit,
               BG = z_CG − z_CB ≥ BG_MIN (inequalities)

BG_MIN = 0.5 % of the maximum diameter: the CG at least that far below the CB
(z down) gives roll and pitch a static restoring moment W·BG (metacentric
stability); without it a hull whose components all sit on the axis, with
thrusters on top, is statically unstable in roll.

Units: the objective is in m²/s; λ = 1e3 m²/s and τ = 1 h, so the penalty is
1000 m²/s at t_survey = 0 and below 0.05 m²/s once t_survey > 10 h.
NLopt sees the objective divided by OBJECTIVE_SCALE and constraints scaled to O(1):
trims as forces / W and moments / (W L); t_survey in hours; mass as (m − m_max)/m_max;
fit and BG in metres.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from core import validate
from core.catalog import Catalog, load_catalog
from core.constants import MAX_DEPTH_M
from core.design.native import native_evaluator
from core.design.slsqp import Evaluation
from core.design.topology_shape import ShapeCache, TopologyShape
from core.errors import InputError
from core.geometry.cage import CheckedTheta
from core.geometry.segments import Resolution
from core.geometry.vehicle import Vehicle, assemble
from core.grammar import Design
from core.mission.energy import MissionConstants, Sortie, propulsion_rows, sortie
from core.physics import PAPER, Physics, physics_preset
from core.physics.curves import DragCurves
from core.sim.body import RigidBody
from core.sim.fins import fin_area, fin_station, fin_surge_drag
from core.sim.resistance import hull_surge_wrench, resistance_length, taper_drag_area, unit_surge_terms
from core.sim.trim import EQUATION_NAMES, trim_residual

Tensor = torch.Tensor
DTYPE = torch.float64

LAMBDA = 1e3  # m²/s, eq. (14)
TAU_S = 3600.0  # s, the penalty's time scale
OBJECTIVE_SCALE = 100.0  # m²/s seen by NLopt as 1
TRIM_TOL = 1e-6  # dimensionless trim residual
MASS_TOL = 1e-6  # relative
FIT_TOL = 1e-6  # m
SURVEY_TOL = 0.0  # h
POWER_TOL = 1e-6  # relative to the thruster's rated power
BG_MIN_FRACTION = 0.005  # BG ≥ 0.5 % of the maximum diameter
EVALUATORS = ("native", "torch")
DRIVERS = ("native", "python")
# what the native evaluation needs of the constants above (core.design.native)
NATIVE_OBJECTIVE = {"lambda": LAMBDA, "tau_s": TAU_S, "objective_scale": OBJECTIVE_SCALE,
                    "bg_min_fraction": BG_MIN_FRACTION}

# The optimiser's mass properties: closed-form frusta, equal to the mesh reference to
# roundoff (tests/geometry/test_frusta.py); metrics and rigid bodies use the mesh.
MASS_MODEL = "frusta"

# ~500 triangles for a one-hull design; the topology's template is built once.
OPTIMISATION_MESH = Resolution(points_per_ring=12, nose_rings=6, hull_rings=2, tail_rings=6)


def metacentric_bg(v: Vehicle) -> Tensor:
    """BG = z_CG − z_CB (m, z down): > 0 when the CG is below the CB."""
    return v.cg[..., 2] - v.cb[..., 2]


def objective(s: Sortie) -> Tensor:
    """eq. (14): −a_sortie/t_sortie + λ exp(−t_survey/τ), in m²/s, for t_survey ≥ 0.

    Where t_survey < 0 (infeasible anyway) both terms continue as their tangent
    lines at t_survey = 0 (C¹), so the penalty cannot overflow and t_sortie
    cannot reach 0 while SLSQP passes through that region."""
    pos = torch.clamp(s.t_survey, min=0.0)
    neg = torch.clamp(s.t_survey, max=0.0)
    base = s.t_sortie - s.t_survey  # t_transit + t_charge
    rate = s.r_survey * (pos / (base + pos) + neg / base)
    penalty = LAMBDA * (torch.exp(-pos / TAU_S) - neg / TAU_S)
    return -rate + penalty


@dataclass(frozen=True)
class DesignTask:
    """What is fixed for one library design: the mission, the mass limit, the depth rating."""

    mass_limit_kg: float
    depth_m: float
    constants: MissionConstants = field(default_factory=MissionConstants)
    physics: Physics = PAPER
    catalog: Catalog | None = None
    resolution: Resolution = OPTIMISATION_MESH
    # "native": the C++ evaluation (core.design.native, the optimiser's default);
    # "torch": the reference model below (debugging, benchmarks). Same values and Jacobians.
    evaluator: str = "native"
    # "native": with the native evaluator, the SLSQP loop runs in C++ (core.design.slsqp.minimize_native);
    # "python": the reference driver core.design.slsqp.minimize. They stop at the same point.
    driver: str = "native"
    # Every hull and appendage force × this: an uncertain input of the sensitivity study
    # (core.planning.uncertain); 1 everywhere else.
    drag_scale: float = 1.0
    # The topology shapes its problems share (core.design.topology_shape); None: each builds its own.
    shapes: ShapeCache | None = field(default=None, compare=False, repr=False)

    @property
    def curves(self) -> DragCurves:
        return self.physics.hydro.curves

    @property
    def g(self) -> float:
        return self.physics.g

    def __post_init__(self) -> None:
        validate.positive("mass_limit_kg", self.mass_limit_kg, unit="kg")
        validate.positive("depth_m", self.depth_m, MAX_DEPTH_M, unit="m")
        if not isinstance(self.physics, Physics):
            raise InputError("physics", "must be a core.physics.Physics preset")
        validate.one_of("evaluator", self.evaluator, EVALUATORS)
        validate.one_of("driver", self.driver, DRIVERS)
        validate.number("drag_scale", self.drag_scale, 0, 10, lo_open=True)
        if self.catalog is None:
            object.__setattr__(self, "catalog", load_catalog())

    @classmethod
    def from_mission(cls, mission: Any, mass_limit_kg: float, depth_m: float, *,
                     catalog: Catalog | None = None, resolution: Resolution = OPTIMISATION_MESH,
                     physics: Physics | None = None, evaluator: str = "native",
                     shapes: ShapeCache | None = None) -> DesignTask:
        """The mission's physics preset, unless `physics` overrides it (the ablation study)."""
        chosen = physics if physics is not None else physics_preset(getattr(mission, "physics", "paper"))
        return cls(mass_limit_kg, depth_m, MissionConstants.from_mission(mission), chosen, catalog,
                   resolution=resolution, evaluator=evaluator, shapes=shapes)


@dataclass(frozen=True)
class Outputs:
    """Everything computed at one θ (torch, attached to the graph when differentiating)."""

    vehicle: Vehicle
    sortie: Sortie
    objective: Tensor  # m²/s
    trim_transit: Tensor  # [6]
    trim_survey: Tensor  # [6]
    unit_wrench: Tensor  # [6] hull wrench at 1 m/s
    thrust_transit: Tensor  # [T] per thruster row
    thrust_survey: Tensor
    row_powers: Tensor  # [2T] W per thruster row, transit then survey


@dataclass(frozen=True)
class VehicleSummary:
    """What the starting point (core.design.initial) needs of the vehicle at one θ."""

    mass: float  # kg
    volume: float  # displaced, m³
    battery_energy_wh: float
    drag_1ms: float  # hull + appendage drag in straight surge at 1 m/s (N)
    fit: dict[str, float]  # ≤ 0 when satisfied (m)


class TopologyProblem:
    """θ ↔ x, the forward model and the NLopt-ready evaluation for one topology."""

    def __init__(self, design: Design, task: DesignTask, shapes: ShapeCache | None = None):
        self.design = design
        self.task = task
        self.catalog = task.catalog
        # what no cell changes: layout, template, rows, native parts (core.design.topology_shape)
        key = (self.catalog, task.resolution, task.physics.hull)
        shapes = shapes if shapes is not None else task.shapes
        self.shape = shapes.get(design, *key) if shapes is not None else TopologyShape.build(design, *key)
        sh = self.shape
        self.topology = sh.topology
        self.layout = list(sh.layout)
        self.names = list(sh.names)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.lower, self.upper, self.span, self.positive = sh.lower, sh.upper, sh.span, sh.positive
        self.template = sh.template
        self.rows = sh.structure.thruster_param
        self.power_limit = task.physics.propulsion.rated_power  # eq. (M47) rows, engineering
        self.equations = sh.structure.equations
        # With only the main thruster (on the axis, along x) nothing but Fx depends on the
        # phase: the hull is axisymmetric, so F_hydro(v) has no Fz or My, and the survey
        # copies of the other equations would repeat the transit ones (rank-deficient).
        extras = any(not t.main for t in self.topology.thrusters)
        self.survey_equations = self.equations if extras else (0,)
        self.fit_names = sh.structure.fit_names
        self.n_eq = len(self.equations) + len(self.survey_equations)
        self.tail_names = ["tail.fineness"] if task.physics.hydro.tail_min_fineness > 0 else []
        self.power_names = ([f"power.{p}.{phase} <= max" for phase in ("transit", "survey") for p in self.rows]
                            if self.power_limit else [])
        self.n_ineq = 3 + len(self.fit_names) + len(self.tail_names) + len(self.power_names)
        self.eq_tol = np.full(self.n_eq, TRIM_TOL)
        self.ineq_tol = np.array([SURVEY_TOL, MASS_TOL, FIT_TOL] + [FIT_TOL] * len(self.fit_names)
                                 + [FIT_TOL] * len(self.tail_names) + [POWER_TOL] * len(self.power_names))
        # the C++ evaluation of the same rows (core.design.native), built once per topology
        self.native = native_evaluator(self, NATIVE_OBJECTIVE) if task.evaluator == "native" else None

    # the rows as the torch model indexes them (built on first use: the native path needs none)
    @functools.cached_property
    def rows_transit(self) -> Tensor:
        return torch.from_numpy(self.shape.rows_transit)

    @functools.cached_property
    def rows_survey(self) -> Tensor:
        return torch.from_numpy(self.shape.rows_survey)

    @functools.cached_property
    def disk_areas(self) -> Tensor:
        return torch.tensor(self.shape.disk_areas, dtype=DTYPE)

    @functools.cached_property
    def rated_power_w(self) -> Tensor:
        return torch.tensor(self.shape.rated_power_w, dtype=DTYPE)

    @functools.cached_property
    def thruster_diameters(self) -> Tensor:
        return torch.tensor(self.shape.thruster_diameters, dtype=DTYPE)

    # ---- parameters ----------------------------------------------------------
    def default_theta(self) -> dict[str, float]:
        return {p.name: p.default for p in self.layout}

    def to_x(self, theta: dict[str, float]) -> np.ndarray:
        return np.array([(theta[n] - lo) / s for n, lo, s in zip(self.names, self.lower, self.span)])

    def to_theta(self, x: np.ndarray) -> dict[str, float]:
        th = self.lower + np.asarray(x, dtype=float) * self.span
        return {n: float(v) for n, v in zip(self.names, th)}

    def constraint_names(self) -> tuple[list[str], list[str]]:
        eq = ([f"trim_transit.{EQUATION_NAMES[k]}" for k in self.equations]
              + [f"trim_survey.{EQUATION_NAMES[k]}" for k in self.survey_equations])
        return eq, ["t_survey >= 0", "mass <= m_max", "bg >= bg_min", *self.fit_names, *self.tail_names,
                    *self.power_names]

    # ---- forward model -------------------------------------------------------
    def vehicle(self, theta: dict[str, Any], full: bool = True, mass_model: str = "mesh") -> Vehicle:
        t = self.task
        return assemble(self.topology, theta, depth_m=t.depth_m, catalog=self.catalog, rho=t.constants.rho,
                        template=self.template, full=full, mass_model=mass_model, hull_rules=t.physics.hull)

    def _model(self, theta_vec: Tensor) -> tuple:
        """Vehicle, unit wrench and both trims at θ [..., n] (a leading batch of copies allowed)."""
        t, c = self.task, self.task.constants
        theta = CheckedTheta(zip(self.names, theta_vec.unbind(-1)))  # one autograd node for all entries
        v = self.vehicle(theta, full=False, mass_model=MASS_MODEL)
        unit, length_r = self._surge_terms(v)
        vt, vs = theta["op.v_transit"], theta["op.v_survey"]

        area = self.fin_area(v)

        def hull(speed: Any) -> Tensor:  # the hull + appendage (+ fin) wrench in straight surge (docs/model.md)
            return t.drag_scale * self._surge(unit, speed, length_r, v, area)

        w1 = hull(1.0)
        th_t, th_s = theta_vec[..., self.rows_transit], theta_vec[..., self.rows_survey]
        common = (w1, v.mass, v.volume, v.cg, v.cb, v.thruster_pos, v.thruster_dir, v.length, c.rho, t.g)
        return (v, w1, vt, vs, th_t, th_s, trim_residual(vt, th_t, *common, hull_wrench=hull(vt)),
                trim_residual(vs, th_s, *common, hull_wrench=hull(vs)))

    def fin_area(self, v: Vehicle) -> Tensor | None:
        """One fin pair's planform S (m², eq. M49) at the vehicle's geometry and CG; None without fins."""
        hydro = self.task.physics.hydro
        if not hydro.fins:
            return None
        x_fin = fin_station(v.element_lengths, hydro)
        return fin_area(v.length, v.diameter_smooth, v.cg[..., 0], x_fin, self.task.constants.rho, hydro)

    def _surge(self, unit: Tensor, speed: Any, length_r: Tensor, v: Vehicle, area: Tensor | None) -> Tensor:
        """hull_surge_wrench plus the fins' drag on the axis (eq. M50)."""
        hydro = self.task.physics.hydro
        w = hull_surge_wrench(unit, speed, length_r, v.diameter_smooth, hydro)
        if area is None:
            return w
        # f_x = −drag at (x_fin, 0, 0): moment (p_fin − cg) × (f_x, 0, 0) = (0, −cg_z f_x, cg_y f_x)
        fx = -fin_surge_drag(speed, area, self.task.constants.rho, hydro)
        zero = torch.zeros_like(fx)
        return w + torch.stack([fx, zero, zero, zero, -v.cg[..., 2] * fx, v.cg[..., 1] * fx], -1)

    def _surge_terms(self, v: Vehicle) -> tuple[Tensor, Tensor]:
        """unit_surge_terms (with the tapers' separated drag, eq. M46) and the resistance length L_R (eq. M45)."""
        hydro, rho = self.task.physics.hydro, self.task.constants.rho
        cda = (taper_drag_area(v.element_kinds, v.element_lengths, v.element_r_front, v.element_r_back, hydro)
               if hydro.taper_drag else None)
        unit = unit_surge_terms(v.vertices, v.faces, v.cg, rho, hydro, v.thruster_pos, self.thruster_diameters,
                                taper_cda=cda)
        return unit, resistance_length(v.length, v.envelope_volume, v.diameter_smooth, hydro)

    def _mission(self, energy_wh: Tensor, vt: Tensor, vs: Tensor, th_t: Tensor, th_s: Tensor,
                 axial: Tensor) -> tuple[Sortie, Tensor]:
        s = sortie(energy_wh, vt, vs, th_t, th_s, axial, self.disk_areas, self.task.constants,
                   power=self.task.physics.propulsion.power)
        return s, objective(s)

    def outputs(self, theta_vec: Tensor) -> Outputs:
        """The model at θ given as one float64 vector in layout order."""
        v, w1, vt, vs, th_t, th_s, res_t, res_s = self._model(theta_vec)
        s, obj = self._mission(v.battery_energy_wh, vt, vs, th_t, th_s, v.thruster_dir[:, 0])
        powers = self.row_powers(vt, vs, th_t, th_s, v.thruster_dir[:, 0])
        return Outputs(v, s, obj, res_t, res_s, w1, th_t, th_s, powers)

    def row_powers(self, vt: Tensor, vs: Tensor, th_t: Tensor, th_s: Tensor, axial: Tensor) -> Tensor:
        """[..., 2T] electrical power of each thruster row (W), transit rows then survey rows."""
        c, power = self.task.constants, self.task.physics.propulsion.power
        thrusts = torch.cat([th_t, th_s], -1)
        vt_, vs_ = vt[..., None] * torch.ones_like(th_t), vs[..., None] * torch.ones_like(th_s)
        inflows = torch.cat([vt_ * axial, vs_ * axial], -1)
        return propulsion_rows(thrusts, inflows, torch.cat([self.disk_areas, self.disk_areas], -1), c, power,
                               torch.cat([vt_, vs_], -1))

    def _rows(self, obj: Tensor, t_survey: Tensor, v: Vehicle, res_t: Tensor, res_s: Tensor,
              powers: Tensor | None = None) -> Tensor:
        t = self.task
        parts = [
            (-t_survey / 3600.0)[..., None],
            ((v.mass - t.mass_limit_kg) / t.mass_limit_kg)[..., None],
            (BG_MIN_FRACTION * v.diameter_smooth - metacentric_bg(v))[..., None],
            v.fit,
        ]
        if self.tail_names:  # eq. (M46b): l_tail ≥ k · D_tail (m)
            k = t.physics.hydro.tail_min_fineness
            parts.append((2.0 * k * v.element_r_back[..., -1] - v.element_lengths[..., -1])[..., None])
        if self.power_limit:  # eq. (M47): (P_i − P_max,i)/P_max,i ≤ 0
            rated = torch.cat([self.rated_power_w, self.rated_power_w], -1)
            parts.append((powers - rated) / rated)
        ineq = torch.cat(parts, dim=-1)
        return torch.cat([(obj / OBJECTIVE_SCALE)[..., None], res_t[..., list(self.equations)],
                          res_s[..., list(self.survey_equations)], ineq], dim=-1)

    def scaled(self, o: Outputs) -> Tensor:
        """[objective, equalities..., inequalities...] as NLopt sees them."""
        return self._rows(o.objective, o.sortie.t_survey, o.vehicle, o.trim_transit, o.trim_survey, o.row_powers)

    def _theta_of(self, x: np.ndarray) -> np.ndarray:
        """θ in layout order, validated once (the model then skips per-entry checks)."""
        x = np.asarray(x, dtype=float)
        if x.shape != self.lower.shape:
            raise InputError("x", f"must be {self.lower.size} numbers")
        return self._checked(self.lower + x * self.span)

    def _checked(self, th: np.ndarray) -> np.ndarray:
        if not np.all(np.isfinite(th)):
            k = int(np.flatnonzero(~np.isfinite(th))[0])
            raise InputError(self.names[k], f"must be finite, got {th[k]}")
        if np.any(th[self.positive] <= 0.0):
            bad = self.names[int(np.flatnonzero(self.positive & (th <= 0.0))[0])]
            raise InputError(bad, "must be > 0 (allowed range (0, inf) m)")
        return th

    def jacobian(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rows y(x) (objective, equalities, inequalities; `scaled`) and dy/dx [rows, n] from ONE
        reverse pass: the model runs on R = rows identical copies of x, and the sum of the
        diagonal y_i(copy i) is differentiated, so copy i's gradient is row i.

        The mission model (a small graph) is differentiated on its own and spliced in as
        its value plus its linearisation in the batched inputs (same value, same gradient)."""
        self._theta_of(x)
        R, n = 1 + self.n_eq + self.n_ineq, x.size
        xb = torch.tensor(x, dtype=DTYPE).expand(R, n).clone().requires_grad_(True)
        theta = torch.from_numpy(self.lower) + xb * torch.from_numpy(self.span)
        v, _, vt, vs, th_t, th_s, res_t, res_s = self._model(theta)
        T = th_t.shape[-1]
        u = torch.cat([v.battery_energy_wh[:, None], vt[:, None], vs[:, None], th_t, th_s, v.thruster_dir[..., 0]], -1)
        # two copies of the mission inputs: copy 0 differentiates the objective, copy 1 t_survey
        leaf = u[0].detach().expand(2, u.shape[-1]).clone().requires_grad_(True)
        e, a, b, ct, cs, ax = torch.split(leaf, [1, 1, 1, T, T, T], dim=-1)
        s, obj = self._mission(e[:, 0], a[:, 0], b[:, 0], ct, cs, ax)
        (jac_u,) = torch.autograd.grad(obj[0] + s.t_survey[1], leaf)
        lin = (u - u.detach()) @ jac_u.T  # [R, 2]: zero, with the mission model's gradient
        powers = self.row_powers(vt, vs, th_t, th_s, v.thruster_dir[..., 0]) if self.power_limit else None
        y = self._rows(obj[0].detach() + lin[:, 0], s.t_survey[0].detach() + lin[:, 1], v, res_t, res_s, powers)
        yv = y[0].detach().numpy().copy()
        if not np.all(np.isfinite(yv)):
            return yv, np.full((R, n), np.nan)
        (g,) = torch.autograd.grad(y.diagonal().sum(), xb)
        return yv, g.numpy()

    def evaluate(self, x: np.ndarray, need_grad: bool) -> Evaluation:
        """One forward at x; with need_grad, the full Jacobian: one native call (the default), or
        the torch model's reverse pass (`jacobian`) with `task.evaluator == "torch"`."""
        if self.native is not None:
            return self._native_evaluate(x, need_grad)
        if need_grad:
            yv, jac = self.jacobian(np.asarray(x, dtype=float))
            m = 1 + self.n_eq
            return Evaluation(float(yv[0]), yv[1:m], yv[m:], jac[0], jac[1:m], jac[m:])
        with torch.inference_mode():  # values only: a little faster than no_grad
            y = self.scaled(self.outputs(torch.from_numpy(self._theta_of(x))))
        yv = y.numpy()
        return Evaluation(float(yv[0]), yv[1:1 + self.n_eq].copy(), yv[1 + self.n_eq:].copy())

    def _native_call(self, method: Any, *args: Any) -> Any:
        try:
            return method(*args)
        except ValueError as exc:  # "theta[k]: <message>" or "x: <message>"
            where, _, msg = str(exc).partition(": ")
            if where.startswith("theta["):
                raise InputError(self.names[int(where[6:-1])], msg) from None
            raise InputError(where, msg) from None

    def _native_evaluate(self, x: np.ndarray, need_grad: bool) -> Evaluation:
        y, jac = self._native_call(self.native.evaluate, x, need_grad)
        m = 1 + self.n_eq
        if jac is None:
            return Evaluation(float(y[0]), y[1:m], y[m:])
        return Evaluation(float(y[0]), y[1:m], y[m:], jac[0], jac[1:m], jac[m:])

    def summary(self, theta: dict[str, float]) -> VehicleSummary:
        """Mass, volume, energy, 1 m/s drag and fit at θ: one native call, or the torch model."""
        if self.native is not None:
            a = self._native_call(self.native.vehicle_summary, self.to_x(theta))
            return VehicleSummary(float(a[0]), float(a[1]), float(a[2]), float(a[3]),
                                  dict(zip(self.fit_names, (float(f) for f in a[4:]))))
        with torch.no_grad():
            v = self.vehicle(theta, full=False, mass_model=MASS_MODEL)
            unit, length_r = self._surge_terms(v)
            drag = -self.task.drag_scale * float(self._surge(unit, 1.0, length_r, v, self.fin_area(v))[0])
        return VehicleSummary(float(v.mass), float(v.volume), float(v.battery_energy_wh), drag,
                              dict(zip(v.fit_names, (float(f) for f in v.fit))))

    # ---- reports -------------------------------------------------------------
    def evaluate_theta(self, theta: dict[str, float]) -> Outputs:
        with torch.no_grad():
            th = self._checked(np.array([float(theta[n]) for n in self.names]))
            return self.outputs(torch.from_numpy(th))

    def metrics(self, theta: dict[str, float]) -> dict[str, float]:
        o = self.evaluate_theta(theta)
        v, s = o.vehicle, o.sortie.as_floats()
        rho = self.task.constants.rho
        return {
            "mass_kg": float(v.mass),
            "displaced_mass_kg": float(v.volume) * rho,
            "net_buoyancy_n": (float(v.volume) * rho - float(v.mass)) * self.task.g,
            "battery_energy_wh": float(v.battery_energy_wh),
            "battery_mass_kg": float(v.battery_mass),
            "shell_mass_kg": float(v.shell_mass),
            "length_m": float(v.length),
            "max_diameter_m": float(v.max_diameter),
            "wall_thickness_m": [float(t) for t in v.wall_thickness],
            "cg": [float(a) for a in v.cg],
            "cb": [float(a) for a in v.cb],
            "bg_m": float(metacentric_bg(v)),
            "v_transit": theta["op.v_transit"],
            "v_survey": theta["op.v_survey"],
            "drag_at_1ms_n": -float(o.unit_wrench[0]),
            "p_transit_w": s["p_transit"],
            "p_survey_w": s["p_survey"],
            "e_usable_j": s["e_usable"],
            "t_transit_s": s["t_transit"],
            "t_survey_s": s["t_survey"],
            "t_sortie_s": s["t_sortie"],
            "r_survey_m2s": s["r_survey"],
            "a_sortie_m2": s["a_sortie"],
            "sortie_rate_m2s": s["a_sortie"] / s["t_sortie"],
            "objective_m2s": float(o.objective),
            "trim_residual_transit": [float(a) for a in o.trim_transit],
            "trim_residual_survey": [float(a) for a in o.trim_survey],
            "fit": dict(zip(v.fit_names, (float(a) for a in v.fit))),
            "thrust_transit_n": [float(a) for a in o.thrust_transit],
            "thrust_survey_n": [float(a) for a in o.thrust_survey],
            "mesh_triangles": int(v.faces.shape[0]),
            "mesh_resolution": dict(vars(self.task.resolution)),  # metrics hold on this mesh
        }

    def rigid_body(self, theta: dict[str, float]) -> RigidBody:
        with torch.no_grad():
            v = self.vehicle(theta)
        return RigidBody.from_vehicle(v, rho=self.task.constants.rho, g=self.task.g, hydro=self.task.physics.hydro,
                                      thruster_diameters=self.thruster_diameters)

    def thrust_rows(self, theta: dict[str, float], phase: str) -> np.ndarray:
        return np.array([theta[f"{p}.thrust_{phase}"] for p in self.rows])
