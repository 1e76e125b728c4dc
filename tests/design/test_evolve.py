"""The evolutionary topology search (`search.strategy: evolve`): grammar edits, warm starts,
reproducibility, the mission field, and a comparison with random search at equal budget."""
from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from core.design.evolve import EvolveProposer, Proposal, inherited_theta, start_thetas
from core.design.topology_problem import DesignTask, TopologyProblem
from core.design.topology_search import search
from core.errors import InputError
from core.grammar import Design, derive, sample_design
from core.grammar.edits import OPERATORS, edit, read_layout, realise
from core.mission import mission_from_dict
from services.cli.main import main


def _counts(design: Design) -> Counter:
    """Hulls, batteries, extra mounts, mirrored pairs and thruster models of a design."""
    topo = design.topology()
    c = Counter(hull=topo.n_hulls, battery=len(topo.batteries))
    for t in topo.thrusters:
        if not t.main:
            c["mount"] += 1
            c["pair"] += t.mirrored
        c[f"model {t.model}"] += 1
    return c


@pytest.fixture(scope="module")
def designs(catalog):
    rng = np.random.default_rng(2024)
    return [sample_design(rng, catalog=catalog) for _ in range(60)]


def test_a_layout_is_rederived_through_the_rules(designs):
    for d in designs:
        out = realise(read_layout(d), d.grammar, d.catalog)
        assert out.design.topology_hash() == d.topology_hash()
        # the steps are grammar rules: replaying them from the axiom gives the same graph
        assert derive(out.design.steps, catalog=d.catalog).graph == out.design.graph
        # every θ node of the new design comes from the same kind of node of the old one
        old = {n.id: n for n in d.graph.nodes}
        for new_id, old_id in out.origin.items():
            assert out.design.graph.node(new_id).symbol == old[old_id].symbol


# What each operator must change (a Counter delta on _counts), None: checked separately.
EXPECTED = {
    "add_battery": Counter(battery=1),
    "remove_battery": Counter(battery=-1),
    "add_segment": Counter(hull=1),
    "remove_segment": Counter(hull=-1),
    "add_thruster": None,
    "remove_thruster": None,
    "swap_thruster_model": None,
    "toggle_mirror": None,
    "move_component": Counter(),
}


@pytest.mark.parametrize("operator", sorted(OPERATORS))
def test_every_edit_gives_a_valid_different_topology(operator, designs):
    rng = np.random.default_rng(7)
    applied = 0
    for d in designs:
        out = edit(d, rng, operator)
        if out is None:
            continue
        name, child = out
        applied += 1
        assert name == operator
        c = child.design
        c.finalize()
        assert c.topology_hash() != d.topology_hash()
        assert derive(c.steps, catalog=d.catalog).graph == c.graph  # reachable by the rules
        Design.from_json(c.with_default_theta().to_json())  # a valid θ layout, JSON round trip
        before, after = _counts(d), _counts(c)
        delta = Counter(after)
        delta.subtract(before)
        delta = Counter({k: v for k, v in delta.items() if v})
        if EXPECTED[operator] is not None:
            assert delta == EXPECTED[operator], (operator, d.explain(), c.explain())
        elif operator == "add_thruster":
            assert delta["mount"] == 1
        elif operator == "remove_thruster":
            assert delta["mount"] == -1
        elif operator == "toggle_mirror":
            assert delta["mount"] == 0 and abs(delta["pair"]) == 1
        elif operator == "swap_thruster_model":
            assert delta["mount"] == 0 and sum(v for k, v in delta.items() if k.startswith("model")) == 0
            assert any(k.startswith("model") for k in delta)
    assert applied >= 20, f"{operator} applied to only {applied} of {len(designs)} designs"


def test_grammar_limits_refuse_an_edit(catalog):
    rng = np.random.default_rng(0)
    one = derive([("make_vehicle", 0), ("end_body", 2), ("hull_segment", 4), ("add_battery", 6),
                  ("add_bay", 8), ("end_contents", 10), ("main_t200", 3)], catalog=catalog).finalize()
    for op in ("remove_battery", "remove_segment", "remove_thruster", "toggle_mirror", "move_component"):
        assert edit(one, rng, op) is None, op  # one battery, one hull, no extra thruster
    layout = read_layout(one)
    full = layout
    for _ in range(5):
        full = OPERATORS["add_battery"](full, ("t200",), rng)
    six = realise(full, one.grammar, one.catalog).design
    assert _counts(six)["battery"] == 6
    assert edit(six, rng, "add_battery") is None  # at most 6 batteries
    with pytest.raises(KeyError, match="unknown edit"):
        edit(one, rng, "add_wing")


def test_a_child_inherits_its_parents_parameters(mission, catalog, designs):
    task = DesignTask.from_mission(mission, 500, 600, catalog=catalog)
    parent = next(d for d in designs if len(read_layout(d).segments) >= 2)
    ptheta = {k: float(v) + 0.001 * i for i, (k, v) in enumerate(TopologyProblem(parent, task).default_theta().items())}
    name, child = edit(parent, np.random.default_rng(1), "add_battery")
    prob = TopologyProblem(child.design, task)
    got = inherited_theta(list(prob.names), ptheta, child.origin)
    for new, old in child.origin.items():
        for suffix in (".length", ".pos"):
            for kind in ("seg", "bat", "bay"):
                if f"{kind}{new}{suffix}" in prob.names and f"{kind}{old}{suffix}" in ptheta:
                    assert got[f"{kind}{new}{suffix}"] == ptheta[f"{kind}{old}{suffix}"]
    assert got["op.v_survey"] == ptheta["op.v_survey"]
    new_battery = [n for n in prob.names if n.startswith("bat") and n not in got]
    assert len(new_battery) == 2  # the added battery's length and position: not inherited
    proposal = Proposal(child.design, name, ptheta, child.origin)
    for mode, n in (("initial", 1), ("inherited", 1), ("better", 1), ("both", 2)):
        starts = start_thetas(prob, task, proposal, mode)
        assert len(starts) == n and all(set(s) == set(prob.names) for s in starts)
    assert start_thetas(prob, task, proposal, "inherited")[0]["op.v_survey"] == ptheta["op.v_survey"]


def test_the_proposer_edits_the_best_after_the_random_start(catalog, designs):
    p = EvolveProposer(np.random.default_rng(3), catalog, budget=8)
    assert p.initial == 2
    for i in range(p.initial):
        assert p.propose(i).how == "random"
    best = designs[0]
    p.observe(Proposal(best, "random"), 0, True, -10.0, {"op.v_survey": 1.0})
    p.observe(Proposal(designs[1], "random"), 1, False, None, None)  # infeasible: not a parent
    hows = [p.propose(2).how for _ in range(30)]
    children = [h for h in hows if h != "random"]
    assert children and all(h.endswith("of #0") for h in children)
    assert 0 < len(children) < 30  # some random draws remain (EXPLORE)


SMALL = dict(topologies=6, slsqp_max_iter=200)


def _trace(records):
    return [(r.index, r.topology_hash, r.feasible, r.objective, r.iterations,
             None if r.design is None else r.design.theta) for r in records]


def test_evolve_is_reproducible_from_the_seed(mission):
    a = list(search(mission, 500, 600, strategy="evolve", seed=3, **SMALL))
    b = list(search(mission, 500, 600, strategy="evolve", seed=3, **SMALL))
    assert len(a) == 6 and _trace(a) == _trace(b)
    assert len({r.topology_hash for r in a}) == len(a)  # distinct topologies: the budget counts them
    c = list(search(mission, 500, 600, strategy="evolve", seed=4, **SMALL))
    assert [r.topology_hash for r in c] != [r.topology_hash for r in a]


def test_the_mission_selects_the_strategy(mission):
    assert mission.search.strategy == "evolve"  # the default (it won the comparison, docs/search_strategy.md)
    random = mission.model_copy(update={"search": mission.search.model_copy(update={"strategy": "random"})})
    by_mission = list(search(random, 500, 600, **SMALL))
    by_argument = list(search(mission, 500, 600, strategy="random", **SMALL))
    assert _trace(by_mission) == _trace(by_argument)
    by_default = list(search(mission, 500, 600, **SMALL))
    assert _trace(by_default) == _trace(list(search(mission, 500, 600, strategy="evolve", **SMALL)))
    with pytest.raises(InputError, match="search.strategy"):
        search(mission, 500, 600, strategy="greedy")


def test_a_bad_strategy_names_the_field_and_the_allowed_values(mission, tmp_path, capsys):
    data = mission.model_dump(by_alias=True)
    data["search"]["strategy"] = "greedy"
    with pytest.raises(InputError, match=r"search\.strategy.*random \| evolve.*'greedy'"):
        mission_from_dict(data)
    bad = tmp_path / "m.yaml"
    bad.write_text(open("examples/paper_mission.yaml").read().replace(
        "slsqp_max_iter: 1000}", "slsqp_max_iter: 1000, strategy: greedy}"))
    rc = main(["design", "--mission", str(bad), "--mass", "500", "--depth", "600", "-o", str(tmp_path / "x.json")])
    err = capsys.readouterr().err
    assert rc == 2 and "search.strategy" in err and "random | evolve" in err


def test_the_strategy_is_part_of_the_design_cache_key(mission):
    from services.design_key import design_inputs, design_key

    spec = mission.model_dump(mode="json")
    other = {**spec, "search": {**spec["search"], "strategy": "random"}}
    assert design_key(design_inputs(spec, 500, 600)) != design_key(design_inputs(other, 500, 600))


# --- evolve beats random at equal budget on a small fixed instance -------------------
# Two cells, 12 distinct topologies each (the same SLSQP budget and polish rule for both
# strategies), four seeds: the mean over the 8 searches of the best sortie rate found.
CELLS = ((500.0, 600.0), (1000.0, 800.0))
BUDGET = 12
SEEDS = (0, 1, 2, 3)


def test_evolve_beats_random_at_equal_budget(mission):
    mean = {}
    for strategy in ("random", "evolve"):
        bests = []
        for mass, depth in CELLS:
            for seed in SEEDS:
                recs = list(search(mission, mass, depth, topologies=BUDGET, seed=seed, strategy=strategy))
                assert len(recs) == BUDGET and len({r.topology_hash for r in recs}) == BUDGET
                bests.append(max(r.sortie_rate_m2s for r in recs if r.feasible))
        mean[strategy] = float(np.mean(bests))
    assert mean["evolve"] > mean["random"], mean
