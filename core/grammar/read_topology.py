"""From a complete design graph to the geometry's HullTopology (docs/internals.md)."""
from __future__ import annotations

from dataclasses import dataclass

from core.catalog import Catalog
from core.geometry.topology import BatterySpec, BaySpec, HullTopology, SegmentSpec, ThrusterSpec
from core.grammar.errors import GrammarError
from core.grammar.graph import DesignGraph, Edge, Node


@dataclass(frozen=True)
class _Links:
    """A design graph's nodes by id and its edges by source and by destination."""

    by_id: dict[int, Node]
    out: dict[int, list[Edge]]
    inc: dict[int, list[Edge]]

    @classmethod
    def of(cls, graph: DesignGraph) -> _Links:
        out: dict[int, list[Edge]] = {}
        inc: dict[int, list[Edge]] = {}
        for e in graph.edges:
            out.setdefault(e.src, []).append(e)
            inc.setdefault(e.dst, []).append(e)
        return cls({n.id: n for n in graph.nodes}, out, inc)


def _bad(nid: int | None, msg: str) -> GrammarError:
    return GrammarError(None, nid, msg)


def hull_topology(graph: DesignGraph, catalog: Catalog) -> HullTopology:
    """Walk the hull chain nose to tail, check the graph is a well-formed vehicle, and
    list each segment's contents in canonical order (by segment, then node id)."""
    links = _Links.of(graph)
    chain = _hull_chain(graph, links)
    kinds = [links.by_id[i].symbol for i in chain]
    if kinds[-1] != "tail" or len(kinds) < 3 or any(k != "hull" for k in kinds[1:-1]):
        raise _bad(chain[-1], f"the hull chain must be nose, hull × H ≥ 1, tail; it is {kinds}")
    segments = tuple(SegmentSpec(i, k) for i, k in zip(chain, kinds, strict=True))  # type: ignore[arg-type]
    batteries, bays, thrusters = _components(links, chain, kinds, catalog)
    return HullTopology(
        segments=segments,
        batteries=tuple(BatterySpec(nid, k, m) for k, nid, m in sorted(batteries)),
        bay=BaySpec(bays[0][1], bays[0][0], bays[0][2]),
        thrusters=_thruster_specs(graph, links, chain, kinds, thrusters),
    )


def _hull_chain(graph: DesignGraph, links: _Links) -> list[int]:
    """The node ids of the `next` chain from its one root, the nose."""
    roots = [n.id for n in graph.nodes if n.id not in links.inc]
    if len(roots) != 1 or links.by_id[roots[0]].symbol != "nose":
        raise _bad(roots[0] if roots else None, f"the graph must have one root, the nose; roots: {roots}")
    chain = [roots[0]]
    while True:
        nxt = [e.dst for e in links.out.get(chain[-1], []) if e.kind == "next"]
        if len(nxt) > 1:
            raise _bad(chain[-1], "the hull chain branches")
        if not nxt:
            return chain
        if nxt[0] in chain:
            raise _bad(nxt[0], "the hull chain has a loop")
        chain.append(nxt[0])


def _components(links: _Links, chain: list[int], kinds: list[str], catalog: Catalog
                ) -> tuple[list[tuple[int, int, str]], list[tuple[int, int, str]], list[tuple[int, Node]]]:
    """What hangs from each segment: batteries and bays as (segment, node id, model), thrusters as
    (segment, node); every node must hang from the chain, and there must be one bay."""
    reached = set(chain)
    batteries, bays, thrusters = [], [], []
    for k, sid in enumerate(chain):
        for e in links.out.get(sid, []):
            if e.kind == "next":
                continue
            n = links.by_id[e.dst]
            reached.add(n.id)
            if len(links.inc.get(n.id, [])) != 1 + sum(1 for x in links.inc[n.id] if x.kind == "mirror"):
                raise _bad(n.id, "a component must hang from exactly one segment")
            where = kinds[k]
            if n.symbol in ("battery", "bay"):
                if e.kind != "contains" or where != "hull":
                    raise _bad(n.id, f"a {n.symbol} must be contained in a hull segment")
                table = catalog.batteries if n.symbol == "battery" else catalog.bays
                if n.model not in table:
                    raise _bad(n.id, f"{n.symbol} model {n.model!r} is not in the catalog {sorted(table)}")
                (batteries if n.symbol == "battery" else bays).append((k, n.id, n.model))
            elif n.symbol == "thruster":
                if e.kind != "mount":
                    raise _bad(n.id, "a thruster must be mounted (edge kind 'mount')")
                if n.model not in catalog.thrusters:
                    raise _bad(n.id, f"thruster model {n.model!r} is not in the catalog {sorted(catalog.thrusters)}")
                thrusters.append((k, n))
            else:
                raise _bad(n.id, f"{n.symbol!r} cannot hang from a {where}")
    extra = sorted(set(links.by_id) - reached)
    if extra:
        raise _bad(extra[0], f"nodes {extra} are not connected to the hull chain")
    if len(bays) != 1:
        raise _bad(None, f"a design needs exactly one bay; it has {len(bays)}")
    return batteries, bays, thrusters


def _thruster_specs(graph: DesignGraph, links: _Links, chain: list[int], kinds: list[str],
                    thrusters: list[tuple[int, Node]]) -> tuple[ThrusterSpec, ...]:
    """One main thruster alone on the tail; extras on hull segments, each single on the centre
    line or one of a mirrored port/starboard pair (the pair is one spec, under its lower id)."""
    partner: dict[int, int] = {}
    for e in graph.edges:
        if e.kind == "mirror":
            partner[e.src], partner[e.dst] = e.dst, e.src
    seg_index = {nid: k for k, nid in enumerate(chain)}
    specs = []
    mains = 0
    for k, n in thrusters:
        if n.attr("main"):
            mains += 1
            if kinds[k] != "tail" or n.id in partner:
                raise _bad(n.id, "the main thruster must sit alone on the tail")
            specs.append(ThrusterSpec(n.id, k, n.model, True, False))
            continue
        if kinds[k] != "hull":
            raise _bad(n.id, "an extra thruster must be mounted on a hull segment")
        p = partner.get(n.id)
        if p is None:
            if n.attr("mirrored") or n.attr("side", "centre") != "centre":
                raise _bad(n.id, "a single thruster sits on the centre line (side centre, not mirrored)")
            specs.append(ThrusterSpec(n.id, k, n.model, False, False))
            continue
        q = links.by_id[p]
        if (
            q.symbol != "thruster" or q.model != n.model or seg_index.get(
                next((e.src for e in links.inc[p] if e.kind == "mount"), -1)) != k
            or not (n.attr("mirrored") and q.attr("mirrored"))
            or {n.attr("side"), q.attr("side")} != {"port", "starboard"}
        ):
            raise _bad(n.id, f"nodes {n.id} and {p} are not a mirrored port/starboard pair of one model on one segment")
        if n.id < p:
            specs.append(ThrusterSpec(n.id, k, n.model, False, True))
    if mains != 1:
        raise _bad(chain[-1], f"a design needs exactly one main thruster on the tail; it has {mains}")
    return tuple(sorted(specs, key=lambda s: (s.segment, s.node_id)))
