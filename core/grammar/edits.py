"""Edits of a complete design through the grammar's rules (docs/model.md §Random search).

A design is read as a `Layout`: the hull segments nose to tail, each with its contents
(batteries, the bay, extra thrusters: single or a mirrored pair, of a catalog model), and
the main thruster's model. An edit changes the layout (add or remove a battery, a hull
segment or an extra thruster; move a component to another segment; swap a thruster's
model; mirror or unmirror an extra thruster), and `realise` derives the edited layout from
the axiom with the grammar's own rules (make_vehicle, grow_hull / end_body, hull_segment,
add_battery / add_bay / add_thruster / end_contents, extra_*, single_thruster /
mirror_thrusters, main_*), so the grammar's limits and `finalize` judge every edit.

Each layout element remembers the node of the design it came from (`origin`), so a
search can carry the parent's θ over to the child for what they share.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from core.grammar.derivation import Builder, Step
from core.grammar.design import Design
from core.grammar.errors import GrammarError
from core.grammar.rules import Grammar


@dataclass(frozen=True)
class Item:
    """One component in a hull segment. kind: battery | bay | thruster (an extra one)."""

    kind: str
    model: str
    mirrored: bool = False  # thrusters only: a port/starboard pair
    origin: int | None = None  # its node id in the design it was read from (a pair: the θ node)


@dataclass(frozen=True)
class Segment:
    items: tuple[Item, ...]
    origin: int | None = None


@dataclass(frozen=True)
class Layout:
    """A topology as a list: hull segments nose to tail, and the main thruster's model."""

    segments: tuple[Segment, ...]
    main_model: str
    nose_origin: int | None = None
    tail_origin: int | None = None
    main_origin: int | None = None

    def describe(self) -> str:
        """E.g. `[battery bay | battery] main t200` (one `|` between hull segments)."""
        def item(it: Item) -> str:
            if it.kind != "thruster":
                return it.kind
            return f"{'pair' if it.mirrored else 'single'} {it.model}"
        return "[" + " | ".join(" ".join(item(i) for i in s.items) for s in self.segments) + f"] main {self.main_model}"


@dataclass(frozen=True)
class Realised:
    design: Design
    origin: dict[int, int]  # node id in the new design -> node id in the design the layout was read from


def read_layout(design: Design) -> Layout:
    """The layout of a complete design (θ node ids kept as origins)."""
    topo = design.topology()
    contents: dict[int, list[tuple[int, Item]]] = {k: [] for k in range(len(topo.segments))}
    for b in topo.batteries:
        contents[b.segment].append((b.node_id, Item("battery", b.model, origin=b.node_id)))
    contents[topo.bay.segment].append((topo.bay.node_id, Item("bay", topo.bay.model, origin=topo.bay.node_id)))
    main = None
    for t in topo.thrusters:
        if t.main:
            main = t
        else:
            contents[t.segment].append((t.node_id, Item("thruster", t.model, t.mirrored, origin=t.node_id)))
    assert main is not None  # hull_topology checks there is exactly one
    segs = tuple(
        Segment(tuple(it for _, it in sorted(contents[k], key=lambda p: p[0])), origin=s.node_id)
        for k, s in enumerate(topo.segments) if s.kind == "hull"
    )
    return Layout(segs, main.model, nose_origin=topo.segments[0].node_id,
                  tail_origin=topo.segments[-1].node_id, main_origin=main.node_id)


def _rule_for(grammar: Grammar, lhs: str, symbol: str | None = None, model: str | None = None,
              mirrored: bool | None = None) -> str:
    """The name of the rule rewriting `lhs` that makes a `symbol` of `model` (or a mirrored pair)."""
    for r in grammar.rules_for(lhs):
        if symbol is not None and not any(n.symbol == symbol for n in r.nodes):
            continue
        if model is not None and not any(n.model == model for n in r.nodes):
            continue
        if mirrored is not None and (any(k == "mirror" for _, _, k in r.edges) != mirrored):
            continue
        return r.name
    what = " ".join(str(x) for x in (symbol, model, "mirrored" if mirrored else None) if x)
    raise GrammarError(None, None, f"no rule rewrites {lhs} into {what}")


def _empty_rule(grammar: Grammar, lhs: str) -> str:
    """The rule that ends `lhs` with nothing (end_contents for SLOT)."""
    for r in grammar.rules_for(lhs):
        if not r.nodes:
            return r.name
    raise GrammarError(None, None, f"no rule ends {lhs} with nothing")


def realise(layout: Layout, grammar: Grammar, catalog) -> Realised:
    """Derive `layout` from the axiom with the grammar's rules; GrammarError if a limit or the
    design's well-formedness forbids it (the returned design is finalized)."""
    b = Builder(grammar)
    steps: list[Step] = []
    origin: dict[int, int] = {}

    def apply(name: str, node: int) -> list[int]:
        rule = grammar.rule(name, node)
        first = b.next_id
        b.apply(rule, node)
        steps.append((name, node))
        return list(range(first, b.next_id))

    def keep(new: int, old: int | None) -> None:
        if old is not None:
            origin[new] = old

    nose, body, tail = apply("make_vehicle", 0)
    keep(nose, layout.nose_origin)
    if not layout.segments:
        raise GrammarError(None, None, "a design needs at least one hull segment")
    for k, seg in enumerate(layout.segments):
        if k < len(layout.segments) - 1:
            h, body = apply("grow_hull", body)
        else:
            (h,) = apply("end_body", body)
        hull, slot = apply("hull_segment", h)
        keep(hull, seg.origin)
        for it in seg.items:
            if it.kind in ("battery", "bay"):
                node, slot = apply(_rule_for(grammar, "SLOT", it.kind, it.model), slot)
                keep(node, it.origin)
            elif it.kind == "thruster":
                thr, slot = apply(_rule_for(grammar, "SLOT", "THR"), slot)
                (prop,) = apply(_rule_for(grammar, "THR", "PROP", it.model), thr)
                made = apply(_rule_for(grammar, "PROP", "thruster", mirrored=it.mirrored), prop)
                keep(min(made), it.origin)  # a pair's θ hangs on its lower node id
            else:
                raise GrammarError(None, None, f"unknown component kind {it.kind!r}")
        apply(_empty_rule(grammar, "SLOT"), slot)
    tail_node, main = apply(_rule_for(grammar, "TAIL", "thruster", layout.main_model), tail)
    keep(tail_node, layout.tail_origin)
    keep(main, layout.main_origin)
    design = Design(b.freeze(), tuple(steps), None, grammar, catalog).finalize()
    return Realised(design, origin)


# ---- edit operators ---------------------------------------------------------------
# Each takes a layout, the catalog's thruster models and a generator, and returns an
# edited layout, or None when it does not apply (nothing to remove, …). Grammar limits
# (at most 6 batteries, 4 hulls, 3 mounts; at least 1 battery and 1 hull) are checked
# by `realise`; `edit` retries another operator when one is refused.

Edit = Callable[[Layout, tuple[str, ...], np.random.Generator], "Layout | None"]


def _with_segment(layout: Layout, k: int, items: tuple[Item, ...]) -> Layout:
    segs = list(layout.segments)
    segs[k] = replace(segs[k], items=items)
    return replace(layout, segments=tuple(segs))


def _positions(layout: Layout, pred: Callable[[Item], bool]) -> list[tuple[int, int]]:
    return [(k, j) for k, s in enumerate(layout.segments) for j, it in enumerate(s.items) if pred(it)]


def _pick(rng: np.random.Generator, options: list):
    return options[int(rng.integers(len(options)))]


def add_battery(layout: Layout, models: tuple[str, ...], rng: np.random.Generator) -> Layout | None:
    """add_battery on one hull segment's SLOT."""
    k = int(rng.integers(len(layout.segments)))
    model = next((it.model for s in layout.segments for it in s.items if it.kind == "battery"), "li_ion")
    return _with_segment(layout, k, layout.segments[k].items + (Item("battery", model),))


def remove_battery(layout: Layout, models: tuple[str, ...], rng: np.random.Generator) -> Layout | None:
    """Drop one add_battery step."""
    where = _positions(layout, lambda it: it.kind == "battery")
    if len(where) < 2:
        return None
    k, j = _pick(rng, where)
    items = layout.segments[k].items
    return _with_segment(layout, k, items[:j] + items[j + 1:])


def move_component(layout: Layout, models: tuple[str, ...], rng: np.random.Generator) -> Layout | None:
    """Move a battery, the bay or an extra thruster to another hull segment."""
    if len(layout.segments) < 2:
        return None
    k, j = _pick(rng, _positions(layout, lambda it: True))
    to = _pick(rng, [i for i in range(len(layout.segments)) if i != k])
    items = layout.segments[k].items
    out = _with_segment(layout, k, items[:j] + items[j + 1:])
    return _with_segment(out, to, out.segments[to].items + (items[j],))


def add_segment(layout: Layout, models: tuple[str, ...], rng: np.random.Generator) -> Layout | None:
    """One more grow_hull: an empty hull segment at a random place in the chain."""
    at = int(rng.integers(len(layout.segments) + 1))
    segs = list(layout.segments)
    segs.insert(at, Segment(()))
    return replace(layout, segments=tuple(segs))


def remove_segment(layout: Layout, models: tuple[str, ...], rng: np.random.Generator) -> Layout | None:
    """One grow_hull fewer: a hull segment goes, its contents move to a neighbouring segment."""
    n = len(layout.segments)
    if n < 2:
        return None
    k = int(rng.integers(n))
    to = k - 1 if k == n - 1 or (k > 0 and rng.random() < 0.5) else k + 1
    segs = list(layout.segments)
    segs[to] = replace(segs[to], items=segs[to].items + segs[k].items)
    del segs[k]
    return replace(layout, segments=tuple(segs))


def add_thruster(layout: Layout, models: tuple[str, ...], rng: np.random.Generator) -> Layout | None:
    """add_thruster on a hull segment: a random model, single or mirrored."""
    k = int(rng.integers(len(layout.segments)))
    it = Item("thruster", _pick(rng, list(models)), bool(rng.random() < 0.5))
    return _with_segment(layout, k, layout.segments[k].items + (it,))


def remove_thruster(layout: Layout, models: tuple[str, ...], rng: np.random.Generator) -> Layout | None:
    """Drop one extra thruster (a single one or a mirrored pair)."""
    where = _positions(layout, lambda it: it.kind == "thruster")
    if not where:
        return None
    k, j = _pick(rng, where)
    items = layout.segments[k].items
    return _with_segment(layout, k, items[:j] + items[j + 1:])


def swap_thruster_model(layout: Layout, models: tuple[str, ...], rng: np.random.Generator) -> Layout | None:
    """Another extra_* (or main_*) rule: a thruster of a different catalog model."""
    where: list[tuple[int, int] | None] = [None, *_positions(layout, lambda it: it.kind == "thruster")]
    at = _pick(rng, where)
    current = layout.main_model if at is None else layout.segments[at[0]].items[at[1]].model
    others = [m for m in models if m != current]
    if not others:
        return None
    model = _pick(rng, others)
    if at is None:
        return replace(layout, main_model=model)
    k, j = at
    items = list(layout.segments[k].items)
    items[j] = replace(items[j], model=model)
    return _with_segment(layout, k, tuple(items))


def toggle_mirror(layout: Layout, models: tuple[str, ...], rng: np.random.Generator) -> Layout | None:
    """single_thruster ↔ mirror_thrusters on one extra thruster."""
    where = _positions(layout, lambda it: it.kind == "thruster")
    if not where:
        return None
    k, j = _pick(rng, where)
    items = list(layout.segments[k].items)
    items[j] = replace(items[j], mirrored=not items[j].mirrored)
    return _with_segment(layout, k, tuple(items))


OPERATORS: dict[str, Edit] = {
    "add_battery": add_battery,
    "remove_battery": remove_battery,
    "move_component": move_component,
    "add_segment": add_segment,
    "remove_segment": remove_segment,
    "add_thruster": add_thruster,
    "remove_thruster": remove_thruster,
    "swap_thruster_model": swap_thruster_model,
    "toggle_mirror": toggle_mirror,
}


def thruster_models(grammar: Grammar) -> tuple[str, ...]:
    """The thruster models the grammar's rules can make, in rule order."""
    out: list[str] = []
    for r in grammar.rules:
        if r.lhs in ("THR", "TAIL"):
            for n in r.nodes:
                if n.model and n.model != "inherit" and n.model not in out:
                    out.append(n.model)
    return tuple(out)


def edit(design: Design, rng: np.random.Generator, operator: str | None = None,
         layout: Layout | None = None) -> tuple[str, Realised] | None:
    """One edit of `design`: `operator` (or one drawn uniformly from those that apply) on its
    layout, realised through the rules. Returns (operator name, realised design), or None
    when no operator gives a valid design different from `design`."""
    base = layout if layout is not None else read_layout(design)
    models = thruster_models(design.grammar)
    names = [operator] if operator is not None else list(OPERATORS)
    if operator is not None and operator not in OPERATORS:
        raise KeyError(f"unknown edit {operator!r}; known: {', '.join(OPERATORS)}")
    h0 = design.topology_hash()
    order = [names[int(i)] for i in rng.permutation(len(names))]
    for name in order:
        new = OPERATORS[name](base, models, rng)
        if new is None:
            continue
        try:
            out = realise(new, design.grammar, design.catalog)
        except GrammarError:
            continue  # a grammar limit refuses it: try the next operator
        if out.design.topology_hash() != h0:
            return name, out
    return None


# ---- the whole neighbourhood ------------------------------------------------------
# Every layout one edit away, in a fixed order (operator, then position), for a local
# search that tries them all (core.design.local) rather than drawing one.

def _without(layout: Layout, k: int, j: int) -> Layout:
    items = layout.segments[k].items
    return _with_segment(layout, k, items[:j] + items[j + 1:])


def _single_edits(layout: Layout, models: tuple[str, ...]) -> list[tuple[str, Layout]]:
    segs, n = layout.segments, len(layout.segments)
    battery = next((it.model for s in segs for it in s.items if it.kind == "battery"), "li_ion")
    out: list[tuple[str, Layout]] = []
    out += [("add_battery", _with_segment(layout, k, segs[k].items + (Item("battery", battery),))) for k in range(n)]
    batteries = _positions(layout, lambda it: it.kind == "battery")
    if len(batteries) >= 2:
        out += [("remove_battery", _without(layout, k, j)) for k, j in batteries]
    for k, j in _positions(layout, lambda it: True) if n >= 2 else []:
        rest = _without(layout, k, j)
        out += [("move_component", _with_segment(rest, to, rest.segments[to].items + (segs[k].items[j],)))
                for to in range(n) if to != k]
    out += [("add_segment", replace(layout, segments=segs[:at] + (Segment(()),) + segs[at:])) for at in range(n + 1)]
    for k in range(n) if n >= 2 else []:
        for to in (t for t in (k - 1, k + 1) if 0 <= t < n):  # its contents go to a neighbour
            merged = list(segs)
            merged[to] = replace(merged[to], items=merged[to].items + segs[k].items)
            del merged[k]
            out.append(("remove_segment", replace(layout, segments=tuple(merged))))
    out += [("add_thruster", _with_segment(layout, k, segs[k].items + (Item("thruster", m, mirrored),)))
            for k in range(n) for m in models for mirrored in (False, True)]
    thrusters = _positions(layout, lambda it: it.kind == "thruster")
    out += [("remove_thruster", _without(layout, k, j)) for k, j in thrusters]
    out += [("swap_thruster_model", replace(layout, main_model=m)) for m in models if m != layout.main_model]
    for k, j in thrusters:
        it = segs[k].items[j]
        out += [("swap_thruster_model", _with_segment(layout, k, segs[k].items[:j] + (replace(it, model=m),)
                                                      + segs[k].items[j + 1:])) for m in models if m != it.model]
        toggled = replace(it, mirrored=not it.mirrored)
        out.append(("toggle_mirror", _with_segment(layout, k, segs[k].items[:j] + (toggled,) + segs[k].items[j + 1:])))
    return out


def neighbours(design: Design) -> list[tuple[str, Realised]]:
    """Every design one edit from `design` that the grammar allows, one per topology (the
    first edit reaching it), in a fixed order; `design` itself is not among them."""
    seen = {design.topology_hash()}
    out: list[tuple[str, Realised]] = []
    for name, layout in _single_edits(read_layout(design), thruster_models(design.grammar)):
        try:
            realised = realise(layout, design.grammar, design.catalog)
        except GrammarError:
            continue
        h = realised.design.topology_hash()
        if h not in seen:
            seen.add(h)
            out.append((name, realised))
    return out
