"""The monotone-library step (core/design/dominance.py): dominance, warm starts, the floors
(brute force: monotone in any order), and a real refine of a cell that its own search left
below a cell it dominates."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from core.design.dominance import (
    Cell,
    Donor,
    best_floor,
    dominated,
    feasible_floor,
    inherited,
    refine,
    top_k,
    violations,
    warm_starts,
)
from core.design.topology_problem import DesignTask
from core.design.topology_search import best_design
from core.mission import load_mission
from tests._records import synthetic_design


def test_dominance_is_more_mass_and_shallower():
    a, b = Cell(500, 600), Cell(300, 1000)
    assert a.dominates(b) and not b.dominates(a)
    assert Cell(500, 600).dominates(Cell(500, 1000)) and Cell(500, 600).dominates(Cell(300, 600))
    assert not Cell(500, 600).dominates(Cell(500, 600))  # a cell does not dominate itself
    assert not Cell(500, 1000).dominates(Cell(300, 600))  # incomparable
    assert dominated(Cell(500, 600), [Cell(300, 1000), Cell(700, 600), Cell(500, 400), Cell(200, 600)]) == \
        [Cell(200, 600), Cell(300, 1000)]


def _floor_pass(rates: dict[Cell, float | None], order: list[Cell]) -> dict[Cell, float | None]:
    """The controller's pass (services.controller.store.apply_floors) on synthetic designs, in `order`."""
    rows = {c: None if r is None else _design(f"{c}", r, mass=c.mass_limit_kg, depth=c.depth_m)
            for c, r in rates.items()}
    for cell in order:
        below = [(c, d) for c, d in rows.items() if cell.dominates(c) and d is not None]
        pick = best_floor(cell, rows[cell], below)
        if pick is not None:
            rows[cell] = inherited(pick[1], pick[0])
    return {c: None if d is None else d.candidate.sortie_rate_m2s for c, d in rows.items()}


def test_the_floors_make_any_grid_monotone_in_any_order():
    """Brute force over random grids and rates: one pass, in any order, leaves 0 violations,
    and each cell ends at the best rate over itself and every cell it dominates."""
    rng = np.random.default_rng(3)
    for trial in range(30):
        cells = [Cell(float(m), float(d)) for m, d in itertools.product([200, 300, 500, 1000], [400, 600, 1000])]
        cells += [Cell(float(m), 1000.0) for m in rng.uniform(150, 1200, 3).round(1)]
        rates = {c: (None if rng.random() < 0.15 else float(rng.uniform(1, 100))) for c in cells}
        order = [cells[i] for i in rng.permutation(len(cells))]
        after = _floor_pass(rates, order)
        assert violations(after) == [], trial
        for c in cells:
            pool = [r for d, r in rates.items() if (d == c or c.dominates(d)) and r is not None]
            assert after[c] == (max(pool) if pool else None), (trial, c)
        assert _floor_pass(rates, sorted(cells)) == after  # the order does not matter


def test_a_floor_must_fit_the_cell_as_it_is():
    cell = Cell(300.0, 800.0)
    ok = _design("a", 5.0, mass=290.0, depth=1000.0)
    assert feasible_floor(ok, cell)
    assert not feasible_floor(_design("b", 9.0, mass=310.0, depth=1000.0), cell)  # too heavy
    assert not feasible_floor(_design("c", 9.0, mass=200.0, depth=600.0), cell)  # rated too shallow
    below = [(Cell(300.0, 1000.0), ok), (Cell(200.0, 800.0), _design("d", 4.0, mass=200.0, depth=800.0))]
    assert best_floor(cell, _design("own", 4.5), below)[0] == Cell(300.0, 1000.0)
    assert best_floor(cell, _design("own", 6.0), below) is None  # its own design is better
    assert best_floor(Cell(200.0, 800.0), None, below) is None  # 300 kg / 1000 m is not below 200 kg


def test_violations_lists_every_shortfall():
    rates = {Cell(200, 1000): 10.0, Cell(200, 800): 9.0, Cell(300, 800): 12.0, Cell(300, 1000): None}
    v = violations(rates)
    assert [(a, b) for a, b, _ in v] == [(Cell(300, 1000), Cell(200, 1000)), (Cell(200, 800), Cell(200, 1000))]
    assert v[1][2] == pytest.approx(0.1)
    assert violations({Cell(200, 1000): 10.0, Cell(200, 800): 9.999}, rtol=1e-3) == []


_design = synthetic_design


def test_top_k_and_warm_starts_keep_one_best_theta_per_topology():
    pool = [_design("a", 1.0), _design("b", 3.0), _design("a", 2.0), _design("c", 0.5)]
    assert [(d.topology_hash, d.candidate.sortie_rate_m2s) for d in top_k(pool, 2)] == [("b", 3.0), ("a", 2.0)]
    donors = [Donor(Cell(200, 1000), (_design("a", 5.0), _design("b", 4.0))),
              Donor(Cell(200, 800), (_design("a", 1.0), _design("c", 2.0)))]
    starts = warm_starts(donors, 2)
    assert sorted((c, d.topology_hash, d.candidate.sortie_rate_m2s) for c, d in starts) == \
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
    rate = lambda d: d.candidate.sortie_rate_m2s  # noqa: E731
    assert rate(shallow) < rate(deep), "the fixed instance should start out of order"
    task = DesignTask.from_mission(small, 200.0, 800.0, catalog=catalog)
    donors = [Donor(Cell(200.0, 1000.0), (deep,))]
    runs = []
    for _ in range(2):
        best = shallow
        records = list(refine(task, shallow, donors, 3, local_rounds=1, max_iter=300, bound=None))
        for r in records:
            if r.design is not None:
                best = r.design
        runs.append((records, best))
    records, best = runs[0]
    assert records[0].explanation.endswith("(warm start from 200 kg / 1000 m)")
    local = [r for r in records if "(local search 1:" in r.explanation]
    assert len(local) == len(records) - 1 and local, "one warm start, then the best's whole neighbourhood"
    assert best.candidate.mass_kg <= 200.0 * (1 + 1e-6)
    assert best.candidate.depth_m == 800.0  # re-optimised here: the hull re-sized for 800 m
    floor = best_floor(Cell(200.0, 800.0), best, [(Cell(200.0, 1000.0), deep)])
    final = best if floor is None else inherited(floor[1], floor[0])
    assert rate(final) >= rate(deep) and rate(final) >= rate(shallow)

    def key(rs):  # everything but wall-clock times
        return [(r.topology_hash, r.feasible, r.sortie_rate_m2s, r.objective, r.iterations) for r in rs]

    assert key(runs[1][0]) == key(records) and runs[1][1].theta == best.theta  # reproducible


def test_a_warm_start_from_a_dominating_cell_is_pruned_by_its_rate_there(small, catalog):
    """(200 kg, 800 m) dominates (200 kg, 1000 m), and its search's best rates below the deeper
    cell's own: refined here it cannot do better than there (brute force: optimised anyway, it
    does not beat the cell's best), so the bound skips it; with nothing to beat, it runs."""
    from core.design.local import Optimised

    kw = dict(topologies=3, seed=4, slsqp_max_iter=300, catalog=catalog)
    deep = best_design(small, 200.0, 1000.0, **kw)
    shallow = best_design(small, 200.0, 800.0, **kw)
    assert shallow.candidate.sortie_rate_m2s < deep.candidate.sortie_rate_m2s
    task = DesignTask.from_mission(small, 200.0, 1000.0, catalog=catalog)
    donors = [Donor(Cell(200.0, 800.0), (shallow,))]
    every = list(refine(task, deep, donors, 3, local_rounds=0, max_iter=300, bound=None))
    assert len(every) == 1 and every[0].design is None
    assert every[0].sortie_rate_m2s is None or every[0].sortie_rate_m2s <= shallow.candidate.sortie_rate_m2s
    memo = Optimised()
    assert list(refine(task, deep, donors, 3, local_rounds=0, max_iter=300, memo=memo)) == []
    assert memo.pruned == 1
    assert len(list(refine(task, None, donors, 3, local_rounds=0, max_iter=300))) == 1
