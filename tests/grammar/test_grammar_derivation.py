"""Derivations: Fig. 2 in 7 steps, immutability, and errors naming the rule and the node."""
from __future__ import annotations

from dataclasses import FrozenInstanceError

import pytest

from core.errors import InputError
from core.geometry.topology import HullTopology
from core.grammar import Design, GrammarError, derive


def test_fig2_propeller_driven_auv_in_seven_rules(fig2):
    assert len(fig2) == 7
    d = derive(fig2).finalize()
    assert d.is_complete
    assert d.explain() == "nose, hull, battery, bay, tail, main thruster t200"
    symbols = {n.id: n.symbol for n in d.graph.nodes}
    assert symbols == {1: "nose", 5: "hull", 7: "battery", 9: "bay", 11: "tail", 12: "thruster"}
    kinds = {(e.src, e.dst, e.kind) for e in d.graph.edges}
    assert kinds == {(1, 5, "next"), (5, 11, "next"), (5, 7, "contains"), (5, 9, "contains"), (11, 12, "mount")}
    assert d.graph.node(12).attr("main") is True and d.graph.node(12).model == "t200"
    topo = d.topology()
    assert isinstance(topo, HullTopology)
    assert [(s.node_id, s.kind) for s in topo.segments] == [(1, "nose"), (5, "hull"), (11, "tail")]
    assert [(b.node_id, b.segment, b.model) for b in topo.batteries] == [(7, 1, "li_ion")]
    assert (topo.bay.node_id, topo.bay.segment) == (9, 1)
    assert [(t.node_id, t.segment, t.main, t.mirrored) for t in topo.thrusters] == [(12, 2, True, False)]
    # every intermediate design is incomplete; only the 7th step completes it
    for k in range(7):
        assert not derive(fig2[:k]).is_complete
    text = d.derivation_text().splitlines()
    assert len(text) == 7 and text[0].startswith("1. make_vehicle at node 0")


def test_same_derivation_same_graph_and_ids_in_derivation_order(fig2):
    a, b = derive(fig2), derive(fig2)
    assert a == b and a.graph == b.graph
    step_by_step = Design.start()
    for name, nid in fig2:
        step_by_step = step_by_step.apply(name, nid)
    assert step_by_step == a
    assert a.graph.next_id == 13


def test_apply_returns_a_new_design(fig2):
    d0 = derive(fig2[:3])
    before = d0.to_json()
    d1 = d0.apply("add_battery", 6)
    assert d0.to_json() == before and d1 != d0
    with pytest.raises(FrozenInstanceError):
        d0.graph = d1.graph  # type: ignore[misc]


def test_applicable_pairs_at_the_start_and_midway(fig2):
    assert Design.start().applicable() == [("make_vehicle", 0)]
    d = derive(fig2[:3])  # nose, TAIL(3), hull(5) ⊃ SLOT(6)
    assert d.applicable() == [
        ("main_t200", 3), ("main_t500", 3),
        ("add_battery", 6), ("add_bay", 6), ("add_thruster", 6), ("end_contents", 6),
    ]


def test_rule_that_does_not_match_its_node(fig2):
    with pytest.raises(GrammarError, match=r"rule 'add_battery' at node 3.*rewrites SLOT.*node 3 is 'TAIL'") as ei:
        derive(fig2[:3] + [("add_battery", 3)])
    assert (ei.value.rule, ei.value.node) == ("add_battery", 3)
    assert isinstance(ei.value, InputError)
    with pytest.raises(GrammarError, match=r"rule 'end_body' at node 99.*no node 99"):
        derive([("make_vehicle", 0), ("end_body", 99)])
    with pytest.raises(GrammarError, match=r"rule 'end_body' at node 1.*node 1 is 'nose'"):
        derive([("make_vehicle", 0), ("end_body", 1)])


def test_a_second_sonar_bay_is_refused(fig2):
    steps = fig2[:5]  # ... add_bay at 8 -> SLOT(10)
    with pytest.raises(GrammarError, match=r"rule 'add_bay' at node 10.*2 × bay; at most 1") as ei:
        derive(steps + [("add_bay", 10)])
    assert (ei.value.rule, ei.value.node) == ("add_bay", 10)


def test_leftover_nonterminal_at_finalisation_names_node_and_rule(fig2):
    d = derive(fig2[:5])  # SLOT(10) and TAIL(3) still open
    with pytest.raises(GrammarError, match=r"leftover non-terminal TAIL at node 3.*make_vehicle") as ei:
        d.finalize()
    assert ei.value.node == 3 and ei.value.rule == "make_vehicle"
    d = derive(fig2[:5] + [fig2[6]])
    with pytest.raises(GrammarError, match=r"SLOT at node 10.*made by rule 'add_bay'.*end_contents"):
        d.finalize()
    with pytest.raises(GrammarError):
        d.topology()


def test_missing_bay_or_battery_fails_at_finalisation():
    no_bay = [("make_vehicle", 0), ("end_body", 2), ("hull_segment", 4), ("add_battery", 6),
              ("end_contents", 8), ("main_t200", 3)]
    with pytest.raises(GrammarError, match=r"0 × bay; allowed 1..1"):
        derive(no_bay).finalize()
    no_battery = [("make_vehicle", 0), ("end_body", 2), ("hull_segment", 4), ("add_bay", 6),
                  ("end_contents", 8), ("main_t200", 3)]
    with pytest.raises(GrammarError, match=r"0 × battery; allowed 1..6"):
        derive(no_battery).finalize()


def test_unknown_rule_name(fig2):
    with pytest.raises(GrammarError, match=r"rule 'add_rocket' at node 6.*unknown rule.*add_battery") as ei:
        derive(fig2[:3] + [("add_rocket", 6)])
    assert ei.value.rule == "add_rocket" and ei.value.node == 6
    with pytest.raises(GrammarError, match="unknown rule"):
        Design.start().apply("nope", 0)


@pytest.mark.parametrize("step", [("make_vehicle",), ("make_vehicle", "0"), (3, 0), ("make_vehicle", True), None])
def test_malformed_steps(step):
    with pytest.raises(InputError, match="derivation"):
        derive([step])


def test_vertical_capable_mirrored_pair_and_single(fig2):
    steps = fig2[:5] + [
        ("add_thruster", 10), ("extra_t200", 11), ("mirror_thrusters", 13),  # pair 14, 15 ; SLOT 12
        ("add_thruster", 12), ("extra_t500", 16), ("single_thruster", 18),   # single 19 ; SLOT 17
        ("end_contents", 17), ("main_t500", 3),
    ]
    d = derive(steps).finalize()
    assert d.explain() == (
        "nose, hull, battery, bay, tail, main thruster t500, "
        "mirrored pair t200 (vertical-capable), single thruster t500 (vertical-capable)"
    )
    topo = d.topology()
    extras = [(t.node_id, t.model, t.mirrored) for t in topo.thrusters if not t.main]
    assert extras == [(14, "t200", True), (19, "t500", False)]
    assert {d.graph.node(14).attr("side"), d.graph.node(15).attr("side")} == {"port", "starboard"}
    assert any(e.kind == "mirror" and {e.src, e.dst} == {14, 15} for e in d.graph.edges)
    from core.grammar import parameter_layout
    angle = {p.name: p for p in parameter_layout(d)}["thr14.angle"]
    assert angle.lower <= -1.5707 and angle.upper >= 1.5707  # a vertical thruster is expressible
