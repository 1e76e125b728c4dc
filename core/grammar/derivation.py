"""Applying grammar rules: one step `(rule_name, node_id)` at a time."""
from __future__ import annotations

from collections import Counter
from collections.abc import Iterable

from core.grammar.errors import GrammarError
from core.grammar.graph import DesignGraph, Edge, Node
from core.grammar.rules import Grammar, Rule, is_nonterminal

Step = tuple[str, int]


def unit_counts(grammar: Grammar, nodes: Iterable[Node], edges: Iterable[Edge]) -> Counter:
    """Counts per limit class; a mirror-linked pair is one unit; the main thruster is no mount."""
    pair_second = {max(e.src, e.dst) for e in edges if e.kind == "mirror"}
    counts: Counter = Counter()
    for n in nodes:
        if n.attr("main") or n.id in pair_second:
            continue
        cls = grammar.count_class(n.symbol)
        if cls is not None:
            counts[cls] += 1
    return counts


def _rule_delta(grammar: Grammar, rule: Rule) -> Counter:
    """How applying `rule` changes the limit counts."""
    nodes = [Node(i, t.symbol, None, t.attrs) for i, t in enumerate(rule.nodes)]
    edges = [Edge(a, b, k) for a, b, k in rule.edges]
    delta = unit_counts(grammar, nodes, edges)
    lhs_cls = grammar.count_class(rule.lhs)
    if lhs_cls is not None:
        delta[lhs_cls] -= 1
    return delta


class Builder:
    """A mutable working graph used while deriving; `freeze()` gives the DesignGraph."""

    def __init__(self, grammar: Grammar, graph: DesignGraph | None = None):
        self.grammar = grammar
        if graph is None:
            graph = DesignGraph((Node(0, grammar.start),), (), 1)
        self.nodes: dict[int, Node] = {n.id: n for n in graph.nodes}
        self.edges: set[Edge] = set(graph.edges)
        self.next_id = graph.next_id
        self.counts = unit_counts(grammar, graph.nodes, graph.edges)
        self._deltas = {r.name: _rule_delta(grammar, r) for r in grammar.rules}

    def freeze(self) -> DesignGraph:
        return DesignGraph(
            tuple(self.nodes[i] for i in sorted(self.nodes)), tuple(sorted(self.edges)), self.next_id
        )

    def blocked_by(self, rule: Rule) -> str | None:
        """Why applying `rule` would break a `max` limit, or None."""
        for cls, d in self._deltas[rule.name].items():
            lim = self.grammar.limit(cls)
            if d > 0 and lim is not None and self.counts[cls] + d > lim.max:
                return f"it would make {self.counts[cls] + d} × {cls}; at most {lim.max} allowed"
        return None

    def check(self, rule: Rule, node_id: int) -> Node:
        """The node `rule` would replace, or a GrammarError naming rule and node."""
        node = self.nodes.get(node_id)
        if node is None:
            raise GrammarError(rule.name, node_id, f"there is no node {node_id} in the design")
        if node.symbol != rule.lhs:
            raise GrammarError(
                rule.name, node_id,
                f"the rule rewrites {rule.lhs} but node {node_id} is {node.symbol!r}",
            )
        why = self.blocked_by(rule)
        if why:
            raise GrammarError(rule.name, node_id, f"cannot apply: {why}")
        return node

    def apply(self, rule: Rule, node_id: int) -> None:
        node = self.check(rule, node_id)
        incoming = [e for e in self.edges if e.dst == node_id]
        outgoing = [e for e in self.edges if e.src == node_id]
        if outgoing and not rule.outgoing:
            raise GrammarError(rule.name, node_id, "the rule would orphan this node's children")
        if incoming and not rule.incoming and rule.nodes:
            raise GrammarError(rule.name, node_id, "the rule would disconnect its subgraph")
        ids = list(range(self.next_id, self.next_id + len(rule.nodes)))
        self.next_id += len(rule.nodes)
        del self.nodes[node_id]
        self.edges.difference_update(incoming)
        self.edges.difference_update(outgoing)
        for i, t in zip(ids, rule.nodes):
            model = node.model if t.model == "inherit" else t.model
            self.nodes[i] = Node(i, t.symbol, model, t.attrs)
        for a, b, kind in rule.edges:
            self.edges.add(Edge(ids[a], ids[b], kind))
        for e in incoming:
            for j, kind in rule.incoming:
                self.edges.add(Edge(e.src, ids[j], e.kind if kind == "same" else kind))
        for e in outgoing:
            for j, kind in rule.outgoing:
                self.edges.add(Edge(ids[j], e.dst, e.kind if kind == "same" else kind))
        self.counts.update(self._deltas[rule.name])

    def applicable(self) -> list[tuple[str, int]]:
        """(rule, node) pairs that can be applied now: non-terminals by id, rules in file order."""
        out = []
        for nid in sorted(self.nodes):
            sym = self.nodes[nid].symbol
            if not is_nonterminal(sym):
                continue
            for r in self.grammar.rules_for(sym):
                if self.blocked_by(r) is None:
                    out.append((r.name, nid))
        return out


def creator_of(grammar: Grammar, steps: Iterable[Step], node_id: int) -> str | None:
    """The rule whose application created node `node_id` (ids are handed out in order)."""
    nxt = 1
    for name, _ in steps:
        n = len(grammar.rule(name).nodes)
        if nxt <= node_id < nxt + n:
            return name
        nxt += n
    return None


def check_complete(grammar: Grammar, graph: DesignGraph, steps: tuple[Step, ...]) -> None:
    """No non-terminal left and every `min` limit met (GrammarError otherwise)."""
    for n in graph.nodes:
        if not n.terminal:
            made_by = creator_of(grammar, steps, n.id) if steps else None
            options = ", ".join(r.name for r in grammar.rules_for(n.symbol))
            raise GrammarError(
                made_by, n.id,
                f"leftover non-terminal {n.symbol} at node {n.id}"
                + (f" (made by rule {made_by!r})" if made_by else "")
                + f"; expand it with one of: {options}",
            )
    counts = unit_counts(grammar, graph.nodes, graph.edges)
    for cls, lim in grammar.limits:
        if not lim.min <= counts[cls] <= lim.max:
            raise GrammarError(
                None, None,
                f"the design has {counts[cls]} × {cls}; allowed {lim.min}..{lim.max}",
            )
