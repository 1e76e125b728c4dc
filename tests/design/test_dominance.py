"""The monotone-library step (core/design/dominance.py): dominance, its order, warm starts,
floors, and a real refine of a cell that its own search left below a cell it dominates."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from core.design.dominance import Cell, Donor, dominated, refine, refine_order, top_k, violations, warm_starts
from core.design.problem import DesignTask
from core.design.search import best_design
from core.mission import load_mission


def test_dominance_is_more_mass_and_shallower():
    a, b = Cell(500, 600), Cell(300, 1000)
    assert a.dominates(b) and not b.dominates(a)
    assert Cell(500, 600).dominates(Cell(500, 1000)) and Cell(500, 600).dominates(Cell(300, 600))
    assert not Cell(500, 600).dominates(Cell(500, 600))  # a cell does not dominate itself
    assert not Cell(500, 1000).dominates(Cell(300, 600))  # incomparable
    assert dominated(Cell(500, 600), [Cell(300, 1000), Cell(700, 600), Cell(500, 400), Cell(200, 600)]) == \
        [Cell(200, 600), Cell(300, 1000)]


def test_refine_order_puts_every_cell_after_the_cells_it_dominates():
    rng = np.random.default_rng(3)
    cells = [Cell(float(m), float(d)) for m, d in itertools.product([200, 300, 500, 1000], [400, 600, 1000])]
    cells += [Cell(float(m), 1000.0) for m in rng.uniform(150, 1200, 5).round(1)]
    waves = refine_order(cells)
    assert sorted(c for w in waves for c in w) == sorted(set(cells))
    position = {c: i for i, w in enumerate(waves) for c in w}
    for c in cells:
        for d in dominated(c, cells):
            assert position[d] < position[c], (c, d)


def test_violations_lists_every_shortfall():
    rates = {Cell(200, 1000): 10.0, Cell(200, 800): 9.0, Cell(300, 800): 12.0, Cell(300, 1000): None}
    v = violations(rates)
    assert [(a, b) for a, b, _ in v] == [(Cell(300, 1000), Cell(200, 1000)), (Cell(200, 800), Cell(200, 1000))]
    assert v[1][2] == pytest.approx(0.1)
    assert violations({Cell(200, 1000): 10.0, Cell(200, 800): 9.999}, rtol=1e-3) == []


def _design(h: str, rate: float) -> dict:
    return {"topology_hash": h, "candidate": {"sortie_rate_m2s": rate}}


def test_top_k_and_warm_starts_keep_one_best_theta_per_topology():
    pool = [_design("a", 1.0), _design("b", 3.0), _design("a", 2.0), _design("c", 0.5)]
    assert [(d["topology_hash"], d["candidate"]["sortie_rate_m2s"]) for d in top_k(pool, 2)] == [("b", 3.0), ("a", 2.0)]
    donors = [Donor(Cell(200, 1000), _design("a", 5.0), (_design("b", 4.0),)),
              Donor(Cell(200, 800), None, (_design("a", 1.0), _design("c", 2.0)))]
    starts = warm_starts(donors, 2)
    assert sorted((c, d["topology_hash"], d["candidate"]["sortie_rate_m2s"]) for c, d in starts) == \
        [(Cell(200, 800), "c", 2.0), (Cell(200, 1000), "a", 5.0), (Cell(200, 1000), "b", 4.0)]


@pytest.fixture(scope="module")
def small():
    return load_mission("examples/paper_mission.yaml")


def test_a_refined_cell_is_never_below_a_cell_it_dominates(small, catalog):
    """(200 kg, 800 m) dominates (200 kg, 1000 m): with 3 topologies and seed 4 its own search
    ends below it; refine must lift it to at least that rate (the floor), reproducibly."""
    kw = dict(topologies=3, seed=4, slsqp_max_iter=300, catalog=catalog)
    deep = best_design(small, 200.0, 1000.0, **kw)
    shallow = best_design(small, 200.0, 800.0, **kw)
    rate = lambda d: d["candidate"]["sortie_rate_m2s"]  # noqa: E731
    assert rate(shallow) < rate(deep), "the fixed instance should start out of order"
    task = DesignTask.from_mission(small, 200.0, 800.0, catalog=catalog)
    donors = [Donor(Cell(200.0, 1000.0), deep, (deep,))]
    runs = []
    for _ in range(2):
        best = shallow
        records = list(refine(task, shallow, donors, 3, max_iter=300))
        for r in records:
            if r.design is not None:
                best = r.design
        runs.append((records, best))
    records, best = runs[0]
    assert rate(best) >= rate(deep)
    assert records[0].explanation.endswith("(warm start from 200 kg / 1000 m)")
    assert best["candidate"]["mass_kg"] <= 200.0 * (1 + 1e-6)
    # the warm start re-sized the hull for 800 m: a better design than the floor, or the floor itself
    if "inherited_from" in best:
        assert best["candidate"]["depth_m"] == 1000.0
    else:
        assert best["candidate"]["depth_m"] == 800.0
    def key(rs):  # everything but wall-clock times
        return [(r.topology_hash, r.feasible, r.sortie_rate_m2s, r.objective, r.iterations) for r in rs]

    assert key(runs[1][0]) == key(records) and runs[1][1]["theta"] == best["theta"]  # reproducible
