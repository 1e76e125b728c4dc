"""The mission model against hand-worked numbers, and its gradients."""
from __future__ import annotations

import math

import pytest
import torch

from core.errors import InputError
from core.mission.energy import MissionConstants, sortie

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
