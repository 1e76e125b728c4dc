"""θ layout: names per docs/internals.md, bounds, defaults, validation errors."""
from __future__ import annotations

import math
import re

import pytest
import torch

from core.catalog import load_catalog
from core.errors import InputError
from core.grammar import Design, default_theta, derive, parameter_layout, validate_theta

NAME = re.compile(
    r"^(seg\d+\.length|iface\d+\.radius|bat\d+\.(length|pos)|bay\d+\.pos|thr\d+\.(pos|angle)"
    r"|thr\d+\.thrust_(transit|survey)|op\.v_(transit|survey))$"
)


def test_layout_names_and_bounds_follow_the_contract(samples):
    cat = load_catalog()
    for d in samples[:200]:
        topo = d.topology()
        layout = parameter_layout(d)
        names = [p.name for p in layout]
        assert len(names) == len(set(names)) and all(NAME.match(n) for n in names)
        expect = {f"seg{s.node_id}.length" for s in topo.segments}
        expect |= {f"iface{k}.radius" for k in range(topo.n_hulls + 1)}
        expect |= {f"bat{b.node_id}.{f}" for b in topo.batteries for f in ("length", "pos")}
        expect |= {f"bay{topo.bay.node_id}.pos", "op.v_transit", "op.v_survey"}
        for t in topo.thrusters:
            expect |= {f"thr{t.node_id}.thrust_transit", f"thr{t.node_id}.thrust_survey"}
            if not t.main:
                expect |= {f"thr{t.node_id}.pos", f"thr{t.node_id}.angle"}
        assert set(names) == expect
        kinds = {f"seg{s.node_id}.length": s.kind for s in topo.segments}
        models = {f"thr{t.node_id}": t.model for t in topo.thrusters}
        for p in layout:
            assert p.lower < p.upper and p.scale > 0 and p.lower <= p.default <= p.upper
            if p.name in kinds:
                assert (p.lower, p.upper) == ((0.1, 3.0) if kinds[p.name] == "hull" else (0.1, 1.5))
            elif p.name.endswith(".radius"):
                assert (p.lower, p.upper) == (0.05, 0.6)
            elif ".thrust_" in p.name:
                m = cat.thruster(models[p.name.split(".")[0]])
                assert (p.lower, p.upper) == (-m.max_reverse_n, m.max_forward_n)
            elif p.name.endswith(".angle"):
                assert p.lower == pytest.approx(-math.pi / 2) and p.upper == pytest.approx(math.pi / 2)
            elif p.name.startswith("op."):
                assert (p.lower, p.upper) == (0.2, 3.0)
        assert layout == parameter_layout(d)  # deterministic


def test_defaults_are_a_sensible_vehicle(samples, fig2):
    d = derive(fig2).finalize()
    th = default_theta(d)
    assert 0.1 <= th["iface0.radius"] <= 0.2
    assert 1.0 <= th["op.v_survey"] <= th["op.v_transit"] <= 1.5
    bay = load_catalog().bay()
    # batteries fill about half of the hull's free length
    free = th["seg5.length"] - bay.length_m
    assert th["bat7.length"] == pytest.approx(0.5 * free)
    assert 1.2 <= th["seg1.length"] + th["seg5.length"] + th["seg11.length"] <= 2.0
    for s in samples[:200]:
        th = s.theta
        topo = s.topology()
        for k, seg in enumerate(topo.segments):
            if seg.kind != "hull":
                continue
            used = sum(th[f"bat{b.node_id}.length"] for b in topo.batteries if b.segment == k)
            used += bay.length_m if topo.bay.segment == k else 0.0
            assert used < th[f"seg{seg.node_id}.length"]


def test_defaults_fit_in_the_assembled_vehicle(samples):
    from core.geometry.vehicle import assemble

    cat = load_catalog()
    for d in samples[:5]:
        v = assemble(d, {k: torch.tensor(x, dtype=torch.float64) for k, x in d.theta.items()},
                     depth_m=1000.0, catalog=cat)
        assert float(v.fit.max()) <= 0.0
        assert cat.bay().diameter_m <= float(v.max_diameter) <= cat.bay().diameter_m + 0.1


def test_with_theta_validates_and_round_trips(fig2):
    d = derive(fig2).finalize()
    th = default_theta(d)
    th["op.v_survey"] = 1.25
    d2 = d.with_theta(th)
    assert d2.theta == th and d.theta is None
    assert Design.from_json(d2.to_json()) == d2
    # torch scalars (as while optimising) are accepted and stored as floats
    d3 = d.with_theta({k: torch.tensor(v, dtype=torch.float64) for k, v in th.items()})
    assert d3.theta == th


@pytest.mark.parametrize(
    "change,match",
    [
        (lambda t: t.__setitem__("seg99.length", 1.0), r"seg99.length: unknown parameter"),
        (lambda t: t.pop("bat7.length"), r"bat7.length: missing; give a value in \[0.05, 3\] m"),
        (lambda t: t.__setitem__("iface0.radius", 0.7), r"iface0.radius: 0.7 is outside \[0.05, 0.6\] m"),
        (lambda t: t.__setitem__("seg5.length", -1.0), r"seg5.length: -1.0 is outside \[0.1, 3\] m"),
        (lambda t: t.__setitem__("op.v_survey", float("nan")), r"op.v_survey: nan is outside \[0.2, 3\] m/s"),
        (lambda t: t.__setitem__("op.v_transit", float("inf")), r"op.v_transit: inf is outside"),
        (lambda t: t.__setitem__("thr12.thrust_survey", 60.0),
         r"thr12.thrust_survey: 60.0 is outside \[-40.2, 51.5\] N"),
        (lambda t: t.__setitem__("bay9.pos", "middle"), r"bay9.pos: must be a number in \[0, 1\]"),
        (lambda t: t.__setitem__("bat7.pos", True), r"bat7.pos: must be a number"),
    ],
)
def test_theta_validation_errors(fig2, change, match):
    d = derive(fig2).finalize()
    th = default_theta(d)
    change(th)
    with pytest.raises(InputError, match=match):
        d.with_theta(th)
    with pytest.raises(InputError, match=match):
        validate_theta(d, th)


def test_theta_needs_a_complete_design(fig2):
    with pytest.raises(InputError, match="leftover non-terminal"):
        parameter_layout(derive(fig2[:4]))
    with pytest.raises(InputError, match="theta"):
        derive(fig2).with_theta([("op.v_survey", 1.0)])  # type: ignore[arg-type]
