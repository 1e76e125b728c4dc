"""The canonical topology hash: equal exactly when the vehicles are physically the same."""
from __future__ import annotations

import random

from core.grammar import Design, default_grammar, derive


def _physical(d: Design) -> tuple:
    """An independent description from topology(): per segment, its kind and the
    multisets of its batteries, bay and thrusters (model, main, mirrored)."""
    t = d.topology()
    out = []
    for k, seg in enumerate(t.segments):
        out.append((
            seg.kind,
            tuple(sorted(b.model for b in t.batteries if b.segment == k)),
            t.bay.model if t.bay.segment == k else None,
            tuple(sorted((s.model, s.main, s.mirrored) for s in t.thrusters if s.segment == k)),
        ))
    return tuple(out)


def test_hash_equality_matches_physical_equality(samples):
    by_hash: dict[str, tuple] = {}
    by_phys: dict[tuple, str] = {}
    for d in samples:
        h, p = d.topology_hash(), _physical(d)
        assert len(h) == 64 and int(h, 16) >= 0
        assert by_hash.setdefault(h, p) == p
        assert by_phys.setdefault(p, h) == h


def test_mirrored_designs_hash_the_same(samples):
    with_pairs = [d for d in samples if any(t.mirrored for t in d.topology().thrusters)]
    assert len(with_pairs) > 50
    for d in with_pairs[:100]:
        m = d.mirrored()
        assert m.graph != d.graph  # port and starboard really swapped
        assert m.topology_hash() == d.topology_hash()
        assert m.topology() == d.topology()
        assert Design.from_json(m.to_json()).graph == m.graph  # a graph without derivation loads
        assert m.mirrored().graph == d.graph


def _reordered(d: Design, rng: random.Random) -> Design:
    """The same derivation steps applied in another (random, dependency-respecting) order."""
    g = default_grammar()
    made_by: dict[int, int] = {}  # original node id -> index of the step that made it
    nxt = 1
    for i, (name, _) in enumerate(d.steps):
        for j in range(len(g.rule(name).nodes)):
            made_by[nxt + j] = i
        nxt += len(g.rule(name).nodes)
    first_new = {}
    nxt = 1
    for i, (name, _) in enumerate(d.steps):
        first_new[i] = nxt
        nxt += len(g.rule(name).nodes)
    done: set[int] = set()
    id_map = {0: 0}
    cur = Design.start()
    while len(done) < len(d.steps):
        ready = [i for i, (_, n) in enumerate(d.steps)
                 if i not in done and (n == 0 or made_by[n] in done)]
        i = rng.choice(ready)
        name, n = d.steps[i]
        start = cur.graph.next_id
        cur = cur.apply(name, id_map[n])
        for j in range(len(g.rule(name).nodes)):
            id_map[first_new[i] + j] = start + j
        done.add(i)
    return cur


def test_reordered_derivations_hash_the_same(samples):
    rng = random.Random(2)
    changed = 0
    for d in samples[:300]:
        r = _reordered(d, rng).finalize()
        assert r.topology_hash() == d.topology_hash()
        changed += r.steps != d.steps
    assert changed > 200  # the orders (and node ids) really differ


def test_component_order_within_a_segment_does_not_matter():
    head = [("make_vehicle", 0), ("end_body", 2), ("hull_segment", 4)]
    a = derive(head + [("add_battery", 6), ("add_bay", 8), ("add_battery", 10),
                       ("end_contents", 12), ("main_t200", 3)]).finalize()
    b = derive(head + [("add_bay", 6), ("add_battery", 8), ("add_battery", 10),
                       ("end_contents", 12), ("main_t200", 3)]).finalize()
    c = derive([("make_vehicle", 0), ("main_t200", 3), ("end_body", 2), ("hull_segment", 6),
                ("add_thruster", 8), ("add_battery", 10), ("extra_t200", 9)])
    assert a.graph != b.graph and a.topology_hash() == b.topology_hash()
    # the bay is packed first in both (canonical order), so they are physically equal
    assert a.topology().bay.segment == b.topology().bay.segment == 1
    assert [x.segment for x in a.topology().batteries] == [1, 1]
    assert c.topology_hash() != a.topology_hash()


def test_node_numbering_and_list_order_do_not_matter(samples):
    rng = random.Random(3)
    for d in samples[:100]:
        js = d.to_json()
        ids = [n["id"] for n in js["nodes"]]
        new = rng.sample(range(1000, 1000 + 3 * len(ids)), len(ids))
        m = dict(zip(ids, new))
        nodes = [{**n, "id": m[n["id"]]} for n in js["nodes"]]
        edges = [{**e, "src": m[e["src"]], "dst": m[e["dst"]]} for e in js["edges"]]
        rng.shuffle(nodes)
        rng.shuffle(edges)
        other = Design.from_json({"nodes": nodes, "edges": edges})
        assert other.topology_hash() == d.topology_hash()
        assert _physical(other) == _physical(d)


def test_different_topologies_hash_differently():
    base = [("make_vehicle", 0), ("grow_hull", 2), ("hull_segment", 4), ("end_body", 5),
            ("hull_segment", 8)]
    # hull 6 ⊃ SLOT 7, hull 9 ⊃ SLOT 10 ; TAIL 3
    def make(*tail_steps):
        return derive(base + list(tail_steps)).finalize()

    bat_front = make(("add_battery", 7), ("end_contents", 12), ("add_bay", 10), ("end_contents", 14), ("main_t200", 3))
    bay_front = make(("add_bay", 7), ("end_contents", 12), ("add_battery", 10), ("end_contents", 14), ("main_t200", 3))
    t500_main = make(("add_battery", 7), ("end_contents", 12), ("add_bay", 10), ("end_contents", 14), ("main_t500", 3))
    pair = make(("add_battery", 7), ("end_contents", 12), ("add_bay", 10), ("add_thruster", 14),
                ("extra_t200", 15), ("mirror_thrusters", 17), ("end_contents", 16), ("main_t200", 3))
    single = make(("add_battery", 7), ("end_contents", 12), ("add_bay", 10), ("add_thruster", 14),
                  ("extra_t200", 15), ("single_thruster", 17), ("end_contents", 16), ("main_t200", 3))
    hashes = [x.topology_hash() for x in (bat_front, bay_front, t500_main, pair, single)]
    assert len(set(hashes)) == 5
