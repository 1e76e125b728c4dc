"""A starting θ for SLSQP near the mass limit (docs/model.md §Optimiser).

1. Scale the default vehicle's lengths and radii by s and fill each hull segment's
   free length with battery by a fraction f. Displaced volume does not depend on f
   and mass is affine in f, so the f of neutral buoyancy (m = ρV) is one division;
   s is then updated with m ∝ s³ until m ≈ 0.97 m_max.
2. Extra thrusters start nearly axial; SLSQP turns them if buoyancy needs it.
3. Speeds and thrusts come from a 1-D estimate: drag D(v) = D₁ v² (D₁ from one
   hydro call), thrust shared in proportion to each axial thruster's capacity, and
   the two speeds picked on a grid to maximise the sortie survey rate. The estimate's
   thruster power follows `power` (core.physics.Propulsion.power), as `sortie` does.
"""
from __future__ import annotations

import math

import numpy as np
import torch

from core.design.topology_problem import TopologyProblem
from core.mission.energy import WH_TO_J
from core.sim.thruster import check_power_model, thruster_power_model

TARGET_MASS_FRACTION = 0.97
FILL_MARGIN = 0.97  # share of the free length batteries may take
THRUST_MARGIN = 0.9  # share of the thrust capacity used by the estimate
START_ANGLE = 0.2  # rad, extra thrusters start nearly axial


def _clip(problem: TopologyProblem, theta: dict[str, float]) -> dict[str, float]:
    lo = dict(zip(problem.names, problem.lower))
    hi = dict(zip(problem.names, problem.upper))
    return {n: float(min(max(v, lo[n]), hi[n])) for n, v in theta.items()}


def _geometry(problem: TopologyProblem, base: dict[str, float], s: float, f: float) -> dict[str, float]:
    """Lengths and radii scaled by s; each segment's batteries fill f of its free length."""
    th = dict(base)
    for n in problem.names:
        if (n.startswith("seg") and n.endswith(".length")) or n.startswith("iface"):
            th[n] = base[n] * s
    th = _clip(problem, th)
    topo = problem.topology
    bats: dict[int, list[int]] = {}
    for b in topo.batteries:
        bats.setdefault(b.segment, []).append(b.node_id)
    if not bats:
        return th
    fit = problem.summary(th).fit
    for seg, ids in bats.items():
        key = f"seg{topo.segments[seg].node_id}.length"
        used = sum(th[f"bat{i}.length"] for i in ids)
        free = used - fit[key]  # free length for batteries = Σ l_bat + slack
        each = max(f * FILL_MARGIN * free / len(ids), 0.0)
        for i in ids:
            th[f"bat{i}.length"] = each
    return _clip(problem, th)


def _mass_volume(problem: TopologyProblem, th: dict[str, float]) -> tuple[float, float]:
    v = problem.summary(th)
    return v.mass, v.volume


def initial_theta(problem: TopologyProblem, power: str = "actuator_disk") -> dict[str, float]:
    """The starting θ; `power` is the thruster power model of the estimate."""
    check_power_model(power)
    task, c = problem.task, problem.task.constants
    base = problem.default_theta()
    target = TARGET_MASS_FRACTION * task.mass_limit_kg
    s = 1.0
    for it in range(5):
        m0, vol = _mass_volume(problem, _geometry(problem, base, s, 0.0))
        m1, _ = _mass_volume(problem, _geometry(problem, base, s, 1.0))
        k = m1 - m0  # mass is affine in the fill fraction; volume does not depend on it
        f_neutral = (c.rho * vol - m0) / k if k > 1e-12 else 0.0
        f_mass = (target - m0) / k if k > 1e-12 else 0.0
        f = float(np.clip(min(f_neutral, f_mass), 0.0, 1.0))
        m = m0 + k * f
        if it == 4 or abs(m / target - 1.0) < 0.01:
            break
        s *= (target / m) ** (1.0 / 3.0)
    th = _geometry(problem, base, s, f)
    return _operating_point(problem, th, power)


def _operating_point(problem: TopologyProblem, th: dict[str, float],
                     power: str = "actuator_disk") -> dict[str, float]:
    """Vertical thrust for the net weight; speeds and axial thrusts from a 1-D estimate."""
    c = problem.task.constants
    cat = problem.catalog
    topo = problem.topology
    extras = [t for t in topo.thrusters if not t.main]
    th = dict(th)
    axial = list(topo.thrusters)
    for t in extras:  # tilted a little: at exactly 0 the two phases' Fz rows coincide
        th[f"thr{t.node_id}.angle"] = START_ANGLE
    v = problem.summary(th)
    d1 = v.drag_1ms
    caps = np.array([cat.thruster(t.model).max_forward_n * (2 if t.mirrored else 1) for t in axial])
    areas = np.array([math.pi * cat.thruster(t.model).prop_diameter_m ** 2 / 4 for t in axial])
    share = caps / caps.sum()
    v_max = math.sqrt(THRUST_MARGIN * caps.sum() / max(d1, 1e-9))
    lo, hi = problem.lower[problem.index["op.v_survey"]], problem.upper[problem.index["op.v_survey"]]
    speeds = np.linspace(lo, float(np.clip(v_max, lo, hi)), 24)
    vt = torch.tensor(speeds, dtype=torch.float64)
    prop = torch.zeros_like(vt)
    n_rows = np.array([2 if t.mirrored else 1 for t in axial])
    for k in range(len(axial)):
        per_row = d1 * vt**2 * share[k] / n_rows[k]
        # every thruster is taken as axial here (d_x = 1, inflow = v)
        prop = prop + n_rows[k] * thruster_power_model(power, per_row, vt, 1.0, c.rho, float(areas[k]), c.eta)
    prop = prop.numpy()
    p_t = prop + c.core_power_w
    p_s = prop + c.core_power_w + c.sonar_power_w
    e = c.usable_fraction * float(v.battery_energy_wh) * WH_TO_J
    t_t = 2 * c.transit_distance_m / speeds  # [i] transit speed
    t_s = (e - p_t[:, None] * t_t[:, None]) / p_s[None, :]  # [i, j] survey speed j
    r = speeds[None, :] * c.swath_m * (1 - c.overlap)
    rate = np.where(t_s > 0, r * t_s / (t_t[:, None] + t_s + c.charge_time_s), -np.inf)
    i, j = np.unravel_index(int(np.argmax(rate)), rate.shape)
    if not np.isfinite(rate[i, j]):  # no positive survey time on the grid: go slow and long
        i = j = 0
    th["op.v_transit"], th["op.v_survey"] = float(speeds[i]), float(speeds[j])
    for k, t in enumerate(axial):
        for phase, sp in (("transit", speeds[i]), ("survey", speeds[j])):
            th[f"thr{t.node_id}.thrust_{phase}"] = float(d1 * sp**2 * share[k] / n_rows[k])
    return _clip(problem, th)
