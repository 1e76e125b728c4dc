"""The local search over the grammar's edits (core/design/local.py) and the whole
neighbourhood it sweeps (core/grammar/edits.py: neighbours)."""
from __future__ import annotations

import numpy as np
import pytest

from core.design.local import local_search
from core.design.topology_problem import DesignTask
from core.design.topology_search import best_design
from core.grammar import sample_design
from core.grammar.edits import edit, neighbours
from core.mission import load_mission


@pytest.fixture(scope="module")
def mission():
    return load_mission("examples/paper_mission.yaml")


def test_the_neighbourhood_is_every_topology_a_random_edit_can_reach(catalog):
    """Brute force: 3000 seeded random edits of each design reach exactly the enumerated set."""
    rng = np.random.default_rng(11)
    for _ in range(6):
        design = sample_design(rng, catalog=catalog)
        enumerated = [rl.design.topology_hash() for _, rl in neighbours(design)]
        assert len(enumerated) == len(set(enumerated)) and design.topology_hash() not in enumerated
        draws = np.random.default_rng(0)
        sampled = set()
        for _ in range(3000):
            e = edit(design, draws)
            if e is not None:
                sampled.add(e[1].design.topology_hash())
        assert sampled == set(enumerated)
        assert neighbours(design)[0][1].design.topology_hash() == enumerated[0]  # a fixed order


def test_the_local_search_climbs_and_stops_at_a_local_optimum(mission, catalog):
    """From a weak 3-topology design, each sweep that finds a better neighbour moves to it;
    the result is never worse, feasible in the cell, and the same on a second run."""
    start = best_design(mission, 300.0, 800.0, topologies=3, seed=5, slsqp_max_iter=300, catalog=catalog)
    task = DesignTask.from_mission(mission, 300.0, 800.0, catalog=catalog)
    rate0 = start.candidate.sortie_rate_m2s

    def run():
        recs = list(local_search(task, start, 2, index=7, max_iter=300, bound=None))  # every neighbour
        best = [r.design for r in recs if r.design is not None]
        return recs, (best[-1] if best else start)

    recs, best = run()
    assert recs[0].index == 7 and [r.index for r in recs] == list(range(7, 7 + len(recs)))
    first = start.to_design()
    assert len([r for r in recs if "(local search 1:" in r.explanation]) == len(neighbours(first))
    assert best.candidate.sortie_rate_m2s > rate0, "a 3-topology design should have a better neighbour"
    assert best.candidate.mass_kg <= 300.0 * (1 + 1e-6) and best.candidate.depth_m == 800.0
    new = [r.sortie_rate_m2s for r in recs if r.design is not None]
    assert new == sorted(new) and all(b > a for a, b in zip(new, new[1:]))
    if any("(local search 2:" in r.explanation for r in recs):  # a second sweep only after a gain
        assert any(r.design is not None for r in recs if "(local search 1:" in r.explanation)
    again, best2 = run()
    assert [(r.topology_hash, r.sortie_rate_m2s) for r in again] == [(r.topology_hash, r.sortie_rate_m2s) for r in recs]
    assert best2.theta == best.theta


def test_no_rounds_no_work(mission, catalog):
    start = best_design(mission, 300.0, 800.0, topologies=2, seed=5, slsqp_max_iter=100, catalog=catalog)
    task = DesignTask.from_mission(mission, 300.0, 800.0, catalog=catalog)
    assert list(local_search(task, start, 0)) == [] and list(local_search(task, None, 2)) == []


def test_a_sweep_tries_at_most_the_neighbours_the_work_limit_counts(mission, catalog, monkeypatch):
    """The mission's work limit counts MAX_LOCAL_NEIGHBOURS per sweep (core/mission/spec.py):
    the local search keeps to it, in the neighbourhood's fixed order."""
    import core.design.local as local

    start = best_design(mission, 300.0, 800.0, topologies=2, seed=5, slsqp_max_iter=100, catalog=catalog)
    task = DesignTask.from_mission(mission, 300.0, 800.0, catalog=catalog)
    around = neighbours(start.to_design())
    assert len(around) > 3
    monkeypatch.setattr(local, "MAX_LOCAL_NEIGHBOURS", 3)
    recs = list(local_search(task, start, 1, max_iter=20, bound=None))
    assert [r.topology_hash for r in recs] == [rl.design.topology_hash() for _, rl in around[:3]]
    assert all(r.budget == 3 for r in recs)


# ---- the memo: what the cell's search already optimised --------------------------------

def _key(r):  # a record's result, without its wall time
    return (r.topology_hash, r.feasible, r.sortie_rate_m2s, r.objective, r.iterations, r.nlopt_code)


@pytest.fixture(scope="module")
def searched_cell(mission, catalog):
    """An evolve search whose children (one-edit children of its leaders) are neighbours of its best."""
    from core.design.topology_search import search

    records = list(search(mission, 300.0, 800.0, topologies=30, seed=1, slsqp_max_iter=300, catalog=catalog))
    best = [r.design for r in records if r.design is not None][-1]
    task = DesignTask.from_mission(mission, 300.0, 800.0, catalog=catalog)
    everything = list(local_search(task, best, 1, max_iter=300, bound=None))  # no memo, no bound
    return records, best, task, everything


def test_the_memo_skips_exactly_the_neighbours_the_search_optimised_alike(searched_cell):
    """Brute force: the sweep without the memo optimises every neighbour; with the cell's search
    as memo it skips exactly those the search ran from the same start, alike (no polish), whose
    results are the search's own, and keeps the other records and the best unchanged."""
    from core.design.local import from_search

    records, best, task, everything = searched_cell
    by_hash = {r.topology_hash: r for r in records}
    rerun = {r.topology_hash: r for r in everything}
    repeated = [h for h in rerun if h in by_hash]
    assert repeated, "the evolve search's children should include neighbours of its best"
    # what the search ran alike: its record is what the sweep's re-run gives (deterministic SLSQP)
    alike = {h for h in repeated if _key(by_hash[h])[1:] == _key(rerun[h])[1:]}
    memo = from_search(records)
    assert alike and {h for h in repeated if h in memo.rates} <= alike, "the memo must hold only exact repeats"
    skipped = [h for h in rerun if h in memo.rates]  # before the sweep adds its own runs
    kept = list(local_search(task, best, 1, max_iter=300, memo=memo, bound=None))
    assert memo.skipped == len(skipped) > 0
    assert [_key(r) for r in kept] == [_key(r) for r in everything if r.topology_hash not in skipped]
    assert [r.index for r in kept] == list(range(len(kept)))
    assert all(rerun[h].design is None for h in skipped)  # none of them would have been a new best
    new_best = [_key(r) for r in everything if r.design is not None]
    assert [_key(r) for r in kept if r.design is not None] == new_best


def test_the_memo_leaves_out_what_the_search_may_have_polished(searched_cell):
    """The search polishes a stalled feasible run within POLISH_MARGIN of its best objective so
    far; such a record is not a plain run from initial_theta, so the memo leaves it out (the first
    feasible record always qualifies), and it takes every infeasible SLSQP run."""
    from core.design.continuous import POLISH_MARGIN
    from core.design.local import from_search

    records = searched_cell[0]
    memo = from_search(records)
    best_obj, polishable = float("inf"), []
    for r in records:
        if r.feasible:
            if r.objective < best_obj + POLISH_MARGIN * abs(best_obj):
                polishable.append(r.topology_hash)
            best_obj = min(best_obj, r.objective)
    assert polishable and not set(polishable) & set(memo.rates)
    assert {r.topology_hash for r in records if not r.feasible and r.nlopt_code is not None} <= set(memo.rates)
    assert set(memo.rates) == {r.topology_hash for r in records} - set(polishable) - \
        {r.topology_hash for r in records if r.nlopt_code is None}


def test_a_known_result_that_would_beat_the_best_is_optimised_again(searched_cell):
    """The memo settles a neighbour only if its known rate cannot beat the best so far: given a
    (false) memo that claims a better rate for every neighbour, nothing is skipped."""
    from core.design.local import Optimised

    records, best, task, everything = searched_cell
    liar = Optimised({r.topology_hash: 1e9 for r in everything})
    assert not liar.settles(everything[0].topology_hash, best)
    loser = Optimised({r.topology_hash: None for r in everything})
    assert loser.settles(everything[0].topology_hash, best) and not loser.settles("not there", best)


def test_the_bound_prunes_the_take_only_edits_and_keeps_the_rest(searched_cell):
    """rate_bound: an edit that only takes from the best (a segment or a thruster fewer) is
    bounded by the best's rate, so the sweep leaves it out; the others run as without a bound."""
    from core.design.local import TAKE_ONLY, Optimised

    records, best, task, everything = searched_cell
    take = [r for r in everything if any(f": {name} of" in r.explanation for name in TAKE_ONLY)]
    assert take, "the best should have a segment or a thruster to remove"
    memo = Optimised()
    kept = list(local_search(task, best, 1, max_iter=300, memo=memo))
    assert memo.pruned == len(take) and memo.skipped == 0
    assert [_key(r) for r in kept] == [_key(r) for r in everything if r not in take]
    assert not any(r.design is not None for r in take), "on this instance the bound gives nothing up"
