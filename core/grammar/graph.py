"""The design graph G: components as nodes, connections as edges (paper §II)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from core.grammar.rules import is_nonterminal


@dataclass(frozen=True)
class Node:
    """A graph node. `id` is assigned in derivation order; `model` is a catalog id."""

    id: int
    symbol: str
    model: str | None = None
    attrs: tuple[tuple[str, Any], ...] = ()

    def attr(self, name: str, default: Any = None) -> Any:
        for k, v in self.attrs:
            if k == name:
                return v
        return default

    @property
    def terminal(self) -> bool:
        return not is_nonterminal(self.symbol)

    def to_json(self) -> dict:
        return {"id": self.id, "symbol": self.symbol, "model": self.model, "attrs": dict(self.attrs)}


@dataclass(frozen=True, order=True)
class Edge:
    """A directed connection: next (nose → tail), contains, mount, mirror."""

    src: int
    dst: int
    kind: str

    def to_json(self) -> dict:
        return {"src": self.src, "dst": self.dst, "kind": self.kind}


@dataclass(frozen=True)
class DesignGraph:
    """Nodes sorted by id, edges sorted; `next_id` is the id the next new node gets."""

    nodes: tuple[Node, ...]
    edges: tuple[Edge, ...]
    next_id: int

    def node(self, node_id: int) -> Node | None:
        for n in self.nodes:
            if n.id == node_id:
                return n
        return None
