"""The mission model against hand-worked numbers, and its gradients."""
from __future__ import annotations

import math

import pytest
import torch

from core.errors import InputError
from core.mission.energy import WH_TO_J, MissionConstants, Sortie, propulsion_rows, sortie

T = lambda *v: torch.tensor(v if len(v) > 1 else v[0], dtype=torch.float64)  # noqa: E731


def _hand_power(thrust, u, rho, area, eta):
    v_i = (-u + math.sqrt(u * u + 2 * thrust / (rho * area))) / 2  # actuator disk
    return thrust * (u + v_i) / eta


def test_sortie_matches_hand_computation(mission):
    c = MissionConstants.from_mission(mission)
    assert c.transit_distance_m == 100e3 and c.charge_time_s == 24 * 3600 and c.eta == 0.5
    area = math.pi * 0.038**2
    # two rows: an axial thruster and a vertical one (no inflow)
    s = sortie(T(20000.0), T(0.5), T(0.4), T(12.0, 5.0), T(9.0, 5.0), T(1.0, 0.0), T(area, area), c)
    p_t = _hand_power(12.0, 0.5, 1027, area, 0.5) + _hand_power(5.0, 0.0, 1027, area, 0.5) + 8.0
    p_s = _hand_power(9.0, 0.4, 1027, area, 0.5) + _hand_power(5.0, 0.0, 1027, area, 0.5) + 78.0
    t_t = 2 * 100e3 / 0.5
    e = 0.8 * 20000 * 3600
    t_s = (e - p_t * t_t) / p_s
    r = 0.4 * 400 * 0.5
    assert float(s.t_transit) == pytest.approx(t_t, rel=1e-12)
    assert float(s.p_transit) == pytest.approx(p_t, rel=1e-6)
    assert float(s.p_survey) == pytest.approx(p_s, rel=1e-6)
    assert float(s.e_usable) == pytest.approx(e, rel=1e-12)
    assert float(s.t_survey) == pytest.approx(t_s, rel=1e-6)
    assert float(s.r_survey) == pytest.approx(r, rel=1e-12)
    assert float(s.a_sortie) == pytest.approx(r * t_s, rel=1e-6)
    assert float(s.t_sortie) == pytest.approx(t_t + t_s + 24 * 3600, rel=1e-6)


def test_sortie_is_differentiable():
    c = MissionConstants()
    area = torch.tensor([math.pi * 0.038**2, math.pi * 0.0575**2], dtype=torch.float64)

    def f(e, vt, vs, tt, ts):
        s = sortie(e, vt, vs, tt, ts, torch.tensor([1.0, 0.3], dtype=torch.float64), area, c)
        return torch.stack([s.t_survey / 3600, s.a_sortie / s.t_sortie, s.p_transit, s.p_survey])

    args = [T(30000.0), T(0.6), T(0.5), T(14.0, 3.0), T(10.0, 2.5)]
    for a in args:
        a.requires_grad_(True)
    assert torch.autograd.gradcheck(f, args, eps=1e-6, atol=1e-6, rtol=1e-5)


def test_bad_constants_name_the_field():
    with pytest.raises(InputError, match="eta"):
        MissionConstants(eta=1.5)
    with pytest.raises(InputError, match="overlap"):
        MissionConstants(overlap=float("nan"))


# ---- power models (core.physics.Propulsion.power) ------------------------------------

def _old_thruster_power(thrust, inflow, rho, area, eta):
    """A verbatim copy of core.sim.thruster.thruster_power before the power models."""
    tau, delta = 0.5, 0.01
    t = torch.as_tensor(thrust, dtype=torch.float64)
    u = torch.as_tensor(inflow, dtype=torch.float64)
    a = torch.abs(t)
    t_abs = torch.where(a < tau, 2 * a * a / tau - a**3 / tau**2, a)
    u_signed = (t / torch.sqrt(t * t + 1e-6**2)) * u
    u_pos = torch.clamp(u_signed, min=0.0)
    u_axis = torch.where(u_pos >= delta, u_pos, 2 * u_pos**2 / delta - u_pos**3 / delta**2)
    root = torch.sqrt(u_axis * u_axis + 2 * t_abs / (rho * area) + 1e-9**2)
    v_i = 0.5 * (-u_axis + root)
    return t_abs * (u_axis + v_i) / eta


def _old_sortie(e, vt, vs, tt, ts, d_x, areas, c):
    """A copy of core.mission.energy.sortie before the power models."""
    t_t = 2.0 * c.transit_distance_m / vt
    n = tt.shape[-1]
    rows = _old_thruster_power(torch.cat([tt, ts], -1), torch.cat([vt[..., None] * d_x, vs[..., None] * d_x], -1),
                               c.rho, torch.cat([areas, areas], -1), c.eta)
    p_t = rows[..., :n].sum(-1) + c.core_power_w
    p_s = rows[..., n:].sum(-1) + c.core_power_w + c.sonar_power_w
    e_u = c.usable_fraction * e * WH_TO_J
    t_s = (e_u - p_t * t_t) / p_s
    r = vs * c.swath_m * (1.0 - c.overlap)
    return (t_t, p_t, p_s, e_u, t_s, r, r * t_s, t_t + t_s + c.charge_time_s)


def _batch(seed: int = 0, b: int = 64):
    g = torch.Generator().manual_seed(seed)
    u = lambda *s: torch.rand(*s, generator=g, dtype=torch.float64)  # noqa: E731
    e = 5000 + 30000 * u(b)
    vt, vs = 0.05 + 2 * u(b), 0.005 + 2 * u(b)  # survey speeds reach the inflow window (< 0.01 m/s)
    tt = (u(b, 3) - 0.3) * 40
    ts = torch.where(u(b, 3) < 0.3, (u(b, 3) - 0.5) * 1.2, (u(b, 3) - 0.3) * 40)  # some in the |T| < τ window
    d_x = torch.tensor([1.0, 0.3, 0.0], dtype=torch.float64)
    areas = torch.tensor([math.pi * 0.038**2, math.pi * 0.038**2, math.pi * 0.0575**2], dtype=torch.float64)
    return e, vt, vs, tt, ts, d_x, areas


def test_default_power_is_bit_identical_to_the_old_model():
    c = MissionConstants()
    args = _batch()
    new = sortie(*args, c)
    explicit = sortie(*args, c, power="actuator_disk")
    old = _old_sortie(*args, c)
    for k, o in zip(Sortie.__dataclass_fields__, old):
        assert torch.equal(getattr(new, k), o), k
        assert torch.equal(getattr(explicit, k), o), k
    # row by row too (sums of 78 W would hide a change in a small row)
    e, vt, vs, tt, ts, d_x, areas = args
    thrusts = torch.cat([tt, ts, torch.tensor([[0.0, 1e-7, -1e-4]], dtype=torch.float64).expand(len(e), 3)], -1)
    inflows = torch.cat([vt[:, None] * d_x, vs[:, None] * d_x, vs[:, None] * d_x], -1)
    rows_areas = torch.cat([areas, areas, areas])
    assert torch.equal(propulsion_rows(thrusts, inflows, rows_areas, c),
                       _old_thruster_power(thrusts, inflows, c.rho, rows_areas, c.eta))
    # and the same numbers as the code computed before the change (float hex of one batch)
    T2 = lambda *v: torch.tensor(v, dtype=torch.float64)  # noqa: E731
    a = math.pi * 0.038**2
    s = sortie(T2(30000.0, 18000.0), T2(0.6, 1.5), T2(0.5, 1.2), T2(14.0, 0.3, -2.0), T2(10.0, -0.2, 0.004),
               T2(1.0, 0.3, 0.0), T2(a, a, 2 * a), c)
    assert [float(x).hex() for x in s.p_transit] == ["0x1.a979d48eb40cfp+5", "0x1.1b33a1dc178dep+6"]
    assert [float(x).hex() for x in s.p_survey] == ["0x1.a160255708649p+6", "0x1.c7e4ab0f356b1p+6"]
    assert [float(x).hex() for x in s.t_survey] == ["0x1.415a3d6b40f4cp+19", "0x1.6b4c1bab1b984p+18"]


def test_thrust_speed_sortie_matches_hand_computation(mission):
    """Each row costs |T|·v/η at its phase's speed, the vertical row (d_x = 0) included."""
    c = MissionConstants.from_mission(mission)
    area = math.pi * 0.038**2
    s = sortie(T(20000.0), T(0.5), T(0.4), T(12.0, 5.0), T(9.0, -5.0), T(1.0, 0.0), T(area, area), c,
               power="thrust_speed")
    p_t = (12.0 + 5.0) * 0.5 / 0.5 + 8.0
    p_s = (9.0 + 5.0) * 0.4 / 0.5 + 78.0
    t_t = 2 * 100e3 / 0.5
    e = 0.8 * 20000 * 3600
    assert float(s.p_transit) == pytest.approx(p_t, rel=1e-14)
    assert float(s.p_survey) == pytest.approx(p_s, rel=1e-14)
    assert float(s.t_survey) == pytest.approx((e - p_t * t_t) / p_s, rel=1e-14)
    assert float(s.a_sortie) == pytest.approx(0.4 * 400 * 0.5 * (e - p_t * t_t) / p_s, rel=1e-14)
    # the actuator disk charges the vertical row its static power instead
    d = sortie(T(20000.0), T(0.5), T(0.4), T(12.0, 5.0), T(9.0, -5.0), T(1.0, 0.0), T(area, area), c)
    assert float(d.p_transit) == pytest.approx(
        _hand_power(12.0, 0.5, 1027, area, 0.5) + _hand_power(5.0, 0.0, 1027, area, 0.5) + 8.0, rel=1e-6)


@pytest.mark.parametrize("power", ["actuator_disk", "thrust_speed"])
def test_sortie_batches_like_single_calls(power):
    c = MissionConstants()
    e, vt, vs, tt, ts, d_x, areas = _batch(1, 8)
    s = sortie(e, vt, vs, tt, ts, d_x, areas, c, power=power)
    assert s.t_survey.shape == (8,)
    for i in range(8):
        one = sortie(e[i], vt[i], vs[i], tt[i], ts[i], d_x, areas, c, power=power)
        for k in Sortie.__dataclass_fields__:
            assert float(getattr(one, k)) == pytest.approx(float(getattr(s, k)[i]), rel=1e-14), k
    # shared thrusts [T] against a batch of speeds [B]
    s2 = sortie(e, vt, vs, tt[0], ts[0], d_x, areas, c, power=power)
    one = sortie(e[3], vt[3], vs[3], tt[0], ts[0], d_x, areas, c, power=power)
    assert float(s2.p_survey[3]) == pytest.approx(float(one.p_survey), rel=1e-14)


@pytest.mark.parametrize("power", ["actuator_disk", "thrust_speed"])
def test_energy_ledger_balances(power):
    """E_usable = P_transit·t_transit + P_survey·t_survey (to rounding)."""
    c = MissionConstants()
    s = sortie(*_batch(2), c, power=power)
    spent = s.p_transit * s.t_transit + s.p_survey * s.t_survey
    assert torch.allclose(spent, s.e_usable, rtol=4e-16 * 8, atol=0.0)
    assert torch.equal(s.e_usable, 0.8 * _batch(2)[0] * WH_TO_J)


@pytest.mark.parametrize("power", ["actuator_disk", "thrust_speed"])
def test_sortie_gradcheck_both_models(power):
    c = MissionConstants()
    area = torch.tensor([math.pi * 0.038**2, math.pi * 0.0575**2, math.pi * 0.038**2], dtype=torch.float64)
    d_x = torch.tensor([1.0, 0.3, 0.0], dtype=torch.float64)

    def f(e, vt, vs, tt, ts):
        s = sortie(e, vt, vs, tt, ts, d_x, area, c, power=power)
        return torch.stack([s.t_survey / 3600, s.a_sortie / s.t_sortie, s.p_transit, s.p_survey])

    args = [T(30000.0), T(0.6), T(0.5), T(14.0, 3.0, 0.2), T(10.0, -2.5, -0.3)]  # 0.2, −0.3: in the |T| window
    for a in args:
        a.requires_grad_(True)
    assert torch.autograd.gradcheck(f, args, eps=1e-6, atol=1e-6, rtol=1e-5)


def test_power_models_differ_where_the_paper_says():
    """A thrust at right angles to the motion costs |T|v/η under thrust_speed: more at
    speed than the disk's static power, nothing at (near) zero speed."""
    c = MissionConstants()
    a = math.pi * 0.038**2
    row = lambda x: torch.tensor([x], dtype=torch.float64)  # noqa: E731
    vertical = lambda v, p: sortie(T(20000.0), T(v), T(v), row(20.0), row(20.0), row(0.0), row(a), c,  # noqa: E731
                                   power=p)
    fast_ts, fast_ad = vertical(5.0, "thrust_speed"), vertical(5.0, "actuator_disk")
    assert float(fast_ts.p_transit) == pytest.approx(20 * 5 / 0.5 + 8, rel=1e-14)
    assert float(fast_ad.p_transit) == pytest.approx(_hand_power(20.0, 0.0, 1027, a, 0.5) + 8, rel=1e-9)
    assert float(fast_ts.p_transit) > float(fast_ad.p_transit)
    slow = vertical(1e-3, "thrust_speed")
    assert float(slow.p_transit) == pytest.approx(20 * 1e-3 / 0.5 + 8, rel=1e-14)


def test_bad_power_model_names_the_field():
    c = MissionConstants()
    with pytest.raises(InputError, match=r"propulsion\.power"):
        sortie(T(20000.0), T(0.5), T(0.4), T(12.0, 1.0), T(9.0, 1.0), T(1.0, 0.0), T(4.5e-3, 4.5e-3), c,
               power="paper")
    with pytest.raises(InputError, match="speeds"):
        propulsion_rows(T(12.0, 1.0), T(0.5, 0.5), T(4.5e-3, 4.5e-3), c, power="thrust_speed")
    with pytest.raises(InputError, match="speed"):
        sortie(T(20000.0), T(0.5), T(-0.4), T(12.0, 1.0), T(9.0, 1.0), T(1.0, 0.0), T(4.5e-3, 4.5e-3), c,
               power="thrust_speed")


def test_initial_theta_follows_the_power_model(fig2, catalog):
    from core.design.initial import initial_theta
    from core.design.topology_problem import DesignTask, TopologyProblem

    prob = TopologyProblem(fig2, DesignTask(500.0, 600.0, catalog=catalog))
    default = initial_theta(prob)
    assert initial_theta(prob, power="actuator_disk") == default
    paper = initial_theta(prob, power="thrust_speed")
    assert paper.keys() == default.keys()
    assert (paper["op.v_transit"], paper["op.v_survey"]) != (default["op.v_transit"], default["op.v_survey"])
    with pytest.raises(InputError, match=r"propulsion\.power"):
        initial_theta(prob, power="nope")
