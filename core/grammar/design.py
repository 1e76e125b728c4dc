"""A design: the grammar graph G plus its continuous parameters θ (paper §II)."""
from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from core import validate
from core.catalog import Catalog, load_catalog
from core.errors import InputError
from core.geometry.topology import HullTopology
from core.grammar.canonical import topology_hash
from core.grammar.derivation import Builder, Step, check_complete
from core.grammar.errors import GrammarError
from core.grammar.graph import DesignGraph, Edge, Node
from core.grammar.params import default_theta, validate_theta
from core.grammar.read_topology import hull_topology
from core.grammar.rules import EDGE_KINDS, Grammar, default_grammar, load_grammar

JSON_FORMAT = "auvfleet.design/1"


def resolve(grammar: Grammar | None, catalog: Catalog | None) -> tuple[Grammar, Catalog]:
    """Defaults: the packaged rules and catalog; a given catalog re-checks the rules."""
    if catalog is None:
        catalog = load_catalog()
        return (grammar or default_grammar()), catalog
    return (grammar or load_grammar(catalog=catalog)), catalog


@dataclass(frozen=True)
class Design:
    """Immutable: every operation returns a new Design.

    `steps` is the derivation that produced `graph` (empty for a graph given directly);
    `theta_items` the validated θ in layout order, or None.
    """

    graph: DesignGraph
    steps: tuple[Step, ...] = ()
    theta_items: tuple[tuple[str, float], ...] | None = None
    grammar: Grammar = field(default=None, compare=False, repr=False)  # type: ignore[assignment]
    catalog: Catalog = field(default=None, compare=False, repr=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.grammar is None or self.catalog is None:
            g, c = resolve(self.grammar, self.catalog)
            object.__setattr__(self, "grammar", g)
            object.__setattr__(self, "catalog", c)

    # ---- construction ---------------------------------------------------------
    @classmethod
    def start(cls, grammar: Grammar | None = None, catalog: Catalog | None = None) -> Design:
        """The axiom: one node 0 holding the start symbol."""
        g, c = resolve(grammar, catalog)
        return cls(Builder(g).freeze(), (), None, g, c)

    def apply(self, rule_name: str, node_id: int) -> Design:
        """Apply one rule at one node (GrammarError naming both if it does not match)."""
        rule = self.grammar.rule(rule_name, node_id)
        b = Builder(self.grammar, self.graph)
        b.apply(rule, node_id)
        return replace(self, graph=b.freeze(), steps=self.steps + ((rule_name, node_id),), theta_items=None)

    def applicable(self) -> list[tuple[str, int]]:
        """Every (rule_name, node_id) that can be applied now."""
        return Builder(self.grammar, self.graph).applicable()

    @property
    def is_complete(self) -> bool:
        try:
            self.finalize()
        except GrammarError:
            return False
        return True

    def finalize(self) -> Design:
        """Check completeness: no non-terminal left, grammar limits met, graph well formed."""
        check_complete(self.grammar, self.graph, self.steps)
        self._topology_unchecked()
        return self

    # ---- θ --------------------------------------------------------------------
    @property
    def theta(self) -> dict[str, float] | None:
        return None if self.theta_items is None else dict(self.theta_items)

    def with_theta(self, theta: Mapping[str, Any]) -> Design:
        """A copy holding θ, validated against this topology's parameter layout."""
        checked = validate_theta(self, theta, self.catalog)
        return replace(self, theta_items=tuple(checked.items()))

    def with_default_theta(self) -> Design:
        return self.with_theta(default_theta(self, self.catalog))

    # ---- views ----------------------------------------------------------------
    def topology_hash(self) -> str:
        return topology_hash(self.graph)

    def topology(self) -> HullTopology:
        """The static shape for the geometry; contents of each segment in canonical order."""
        self.finalize()
        return self._topology_unchecked()

    def _topology_unchecked(self) -> HullTopology:
        return hull_topology(self.graph, self.catalog)

    def explain(self) -> str:
        """A one-line summary, e.g. 'nose, 2 × hull, 3 × battery, bay, tail, main thruster t200'."""
        g = self.graph
        count = Counter(n.symbol for n in g.nodes)
        mirror_second = {max(e.src, e.dst) for e in g.edges if e.kind == "mirror"}

        def times(k: int, what: str) -> str:
            return what if k == 1 else f"{k} × {what}"

        parts = []
        for sym in ("nose", "hull", "battery", "bay", "tail"):
            if count[sym]:
                parts.append(times(count[sym], sym))
        mains = [n for n in g.nodes if n.symbol == "thruster" and n.attr("main")]
        parts += [f"main thruster {n.model}" for n in mains]
        extras: Counter = Counter()
        for n in g.nodes:
            if n.symbol == "thruster" and not n.attr("main") and n.id not in mirror_second:
                kind = "mirrored pair" if n.attr("mirrored") else "single thruster"
                extras[f"{kind} {n.model} (vertical-capable)"] += 1
        parts += [times(k, what) for what, k in sorted(extras.items())]
        pending = [n.symbol for n in g.nodes if not n.terminal]
        if pending:
            parts.append("pending " + " ".join(pending))
        return ", ".join(parts)

    def derivation_text(self) -> str:
        """The derivation, one rule per line with the rule's description."""
        lines = []
        for i, (name, nid) in enumerate(self.steps, 1):
            r = self.grammar.rule(name)
            lines.append(f"{i}. {name} at node {nid}: {r.lhs} → {r.rhs_text()} ({r.description})")
        return "\n".join(lines)

    def mirrored(self) -> Design:
        """The mirror image (y → −y): port and starboard swapped. Not derivable as is, so
        the copy carries no derivation steps."""
        swap = {"port": "starboard", "starboard": "port"}
        nodes = tuple(
            replace(n, attrs=tuple((k, swap.get(v, v) if k == "side" else v) for k, v in n.attrs))
            for n in self.graph.nodes
        )
        return replace(self, graph=replace(self.graph, nodes=nodes), steps=())

    # ---- JSON -----------------------------------------------------------------
    def to_json(self) -> dict:
        """Graph, component models, derivation and θ (plus derived hash and summary)."""
        return {
            "format": JSON_FORMAT,
            "nodes": [n.to_json() for n in self.graph.nodes],
            "edges": [e.to_json() for e in self.graph.edges],
            "next_id": self.graph.next_id,
            "derivation": [[r, n] for r, n in self.steps],
            "theta": self.theta,
            "topology_hash": self.topology_hash(),
            "explanation": self.explain(),
            "grammar_version": self.grammar.version,
            "catalog_version": self.catalog.version,
        }

    @classmethod
    def from_json(
        cls, data: Mapping[str, Any], grammar: Grammar | None = None, catalog: Catalog | None = None
    ) -> Design:
        """Inverse of to_json. Keys it does not own (hash, metrics, candidate, …) are ignored.

        With a derivation the graph is re-derived and must match; without one it must
        be a complete, well-formed design.
        """
        g, c = resolve(grammar, catalog)
        validate.mapping("design", data, "a JSON object")
        validate.one_of("format", data.get("format", JSON_FORMAT), (JSON_FORMAT,))
        graph = _graph_from_json(data)
        steps = _steps_from_json(data.get("derivation") or [])
        if steps:
            derived = derive(steps, g, c)
            if derived.graph != graph:
                raise InputError("derivation", "the graph does not match its derivation")
            design = derived
        else:
            design = cls(graph, (), None, g, c).finalize()
        theta = data.get("theta")
        if theta is not None:
            design = design.with_theta(validate.mapping("theta", theta, "an object of name: number"))
        return design


def derive(
    steps: Iterable[Step], grammar: Grammar | None = None, catalog: Catalog | None = None
) -> Design:
    """The design a list of (rule_name, node_id) steps grows from the axiom."""
    g, c = resolve(grammar, catalog)
    b = Builder(g)
    done = []
    for i, step in enumerate(steps):
        name, nid = _step(f"derivation[{i}]", step)
        b.apply(g.rule(name, nid), nid)
        done.append((name, nid))
    return Design(b.freeze(), tuple(done), None, g, c)


# ---- helpers ---------------------------------------------------------------------

def _graph_from_json(data: Mapping[str, Any]) -> DesignGraph:
    raw_nodes = validate.array("nodes", data.get("nodes"), "a non-empty list", non_empty=True)
    raw_edges = validate.array("edges", data.get("edges"))
    nodes: dict[int, Node] = {}
    for i, rn in enumerate(raw_nodes):
        f = f"nodes[{i}]"
        validate.mapping(f, rn, "an object {id, symbol, model, attrs}")
        nid = validate.integer(f"{f}.id", rn.get("id"), 0)
        if nid in nodes:
            raise InputError(f"{f}.id", f"duplicate node id {nid}")
        sym = validate.text(f"{f}.symbol", rn.get("symbol"))
        model = validate.text(f"{f}.model", rn.get("model"), optional=True, non_empty=False)
        attrs = validate.mapping(f"{f}.attrs", rn.get("attrs", {}), "an object of name: boolean or string")
        if not all(isinstance(k, str) and isinstance(v, (bool, str)) for k, v in attrs.items()):
            raise InputError(f"{f}.attrs", "must map names to booleans or strings")
        nodes[nid] = Node(nid, sym, model, tuple(sorted(attrs.items())))
    ids = sorted(nodes)
    edges = set()
    for i, re_ in enumerate(raw_edges):
        f = f"edges[{i}]"
        validate.mapping(f, re_, "an object {src, dst, kind}")
        src, dst = (validate.one_of(f"{f}.{end}", validate.integer(f"{f}.{end}", re_.get(end), 0), ids)
                    for end in ("src", "dst"))
        edges.add(Edge(src, dst, validate.one_of(f"{f}.kind", re_.get("kind"), EDGE_KINDS)))
    next_id = validate.integer("next_id", data.get("next_id", ids[-1] + 1), ids[-1] + 1)
    return DesignGraph(tuple(nodes[i] for i in ids), tuple(sorted(edges)), next_id)


def _step(field: str, step: Any) -> Step:
    """A derivation step: a (rule_name, node_id) pair."""
    try:
        name, nid = step
    except (TypeError, ValueError):
        raise InputError(field, f"must be a [rule_name, node_id] pair, got {step!r}") from None
    if not isinstance(name, str) or not validate.is_integer(nid):
        raise InputError(field, f"must be a [rule_name, node_id] pair, got {step!r}")
    return name, int(nid)


def _steps_from_json(raw: Any) -> list[Step]:
    validate.array("derivation", raw, "a list of [rule_name, node_id] pairs")
    return [_step(f"derivation[{i}]", s) for i, s in enumerate(raw)]
