"""The rule set of the AUV graph grammar (paper §II, Fig. 1), loaded from rules.yaml."""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from core.catalog import Catalog, load_catalog
from core.grammar.errors import GrammarError

DEFAULT_RULES_PATH = Path(__file__).with_name("rules.yaml")

# Component symbols the geometry understands (lower case = terminal).
TERMINALS = ("nose", "hull", "tail", "battery", "bay", "thruster")
EDGE_KINDS = ("next", "contains", "mount", "mirror")
# Which catalog table a terminal's `model` refers to.
MODEL_TABLE = {"battery": "batteries", "bay": "bays", "thruster": "thrusters"}


def is_nonterminal(symbol: str) -> bool:
    return symbol.isupper()


# ---- file schema (pydantic) -------------------------------------------------

class _Strict(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class _NodeDoc(_Strict):
    key: str
    symbol: str
    model: str | None = None
    attrs: dict[str, bool | str] = Field(default_factory=dict)


class _RuleDoc(_Strict):
    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    description: str = Field(min_length=1)
    lhs: str
    weight: float = Field(default=1.0, gt=0, allow_inf_nan=False)
    nodes: list[_NodeDoc]
    edges: list[tuple[str, str, Literal["next", "contains", "mount", "mirror"]]] = Field(
        default_factory=list
    )
    incoming: dict[str, Literal["same", "next", "contains", "mount"]] = Field(default_factory=dict)
    outgoing: dict[str, Literal["same", "next", "contains", "mount"]] = Field(default_factory=dict)


class _Limit(_Strict):
    min: int = Field(default=0, ge=0)
    max: int = Field(ge=1)


class _GrammarDoc(_Strict):
    start: str
    limits: dict[str, _Limit]
    counts_as: dict[str, str]
    rules: list[_RuleDoc] = Field(min_length=1)


# ---- runtime records ----------------------------------------------------------

@dataclass(frozen=True)
class NodeTemplate:
    """A node a rule creates. model None: no model; "inherit": the replaced node's."""

    key: str
    symbol: str
    model: str | None
    attrs: tuple[tuple[str, Any], ...]


@dataclass(frozen=True)
class Rule:
    """lhs → (nodes, edges); incoming/outgoing: who inherits the replaced node's edges."""

    name: str
    description: str
    lhs: str
    weight: float
    nodes: tuple[NodeTemplate, ...]
    edges: tuple[tuple[int, int, str], ...]  # indices into nodes
    incoming: tuple[tuple[int, str], ...]  # (node index, kind or "same")
    outgoing: tuple[tuple[int, str], ...]

    def __str__(self) -> str:
        return f"{self.name}: {self.lhs} → {self.rhs_text()}"

    def rhs_text(self) -> str:
        """A one-line picture of the right-hand side, e.g. `hull ⊃ SLOT`."""
        if not self.nodes:
            return "ε"
        arrows = {"next": "→", "contains": "⊃", "mount": "+", "mirror": "↔"}
        linked = {j for _, j, _ in self.edges}
        parts = []
        for i, n in enumerate(self.nodes):
            label = n.symbol
            extra = [n.model] if n.model and n.model != "inherit" else []
            extra += [k if v is True else f"{k}={v}" for k, v in n.attrs if v is not False]
            if extra:
                label += "[" + ", ".join(extra) + "]"
            via = [(a, k) for a, b, k in self.edges if b == i]
            if via:
                a, k = via[0]
                label = f"{arrows[k]} {label}"
            elif i > 0 and i not in linked:
                label = f", {label}"
            parts.append(label)
        return " ".join(parts).replace(" ,", ",")


@dataclass(frozen=True)
class Limit:
    min: int
    max: int


@dataclass(frozen=True)
class Grammar:
    start: str
    rules: tuple[Rule, ...]
    limits: tuple[tuple[str, Limit], ...]
    counts_as: tuple[tuple[str, str], ...]
    source: str  # file the rules came from
    version: str  # sha256 of the rules' content

    def rule(self, name: str, node: int | None = None) -> Rule:
        for r in self.rules:
            if r.name == name:
                return r
        raise GrammarError(
            name, node, f"unknown rule {name!r}; known rules: {', '.join(r.name for r in self.rules)}"
        )

    def rules_for(self, symbol: str) -> tuple[Rule, ...]:
        return tuple(r for r in self.rules if r.lhs == symbol)

    def limit(self, cls: str) -> Limit | None:
        return dict(self.limits).get(cls)

    def count_class(self, symbol: str) -> str | None:
        return dict(self.counts_as).get(symbol)

    def listing(self) -> str:
        """The rules one per line: `name: lhs → rhs  — description`."""
        return "\n".join(f"{r}  — {r.description}" for r in self.rules)


def load_grammar(path: str | Path | None = None, catalog: Catalog | None = None) -> Grammar:
    """Load and check a rules file (the packaged rules.yaml when `path` is None)."""
    cat = catalog if catalog is not None else load_catalog()
    p = Path(path) if path is not None else DEFAULT_RULES_PATH
    try:
        text = p.read_text()
    except OSError as e:
        raise GrammarError(None, None, f"{p}: cannot read rules: {e.strerror}") from None
    return _load(str(p), text, cat)


@lru_cache(maxsize=1)
def default_grammar() -> Grammar:
    """The packaged rules with the packaged catalog (loaded once)."""
    return load_grammar()


@lru_cache(maxsize=8)
def _parse(text: str) -> Any:
    """The YAML of a rules file, parsed once per text (most of loading a grammar; read-only:
    validation copies it)."""
    return yaml.safe_load(text)


def _load(path: str, text: str, catalog: Catalog) -> Grammar:
    try:
        raw = _parse(text)
    except yaml.YAMLError as e:
        raise GrammarError(None, None, f"{path}: not valid YAML: {e}") from None
    try:
        doc = _GrammarDoc.model_validate(raw)
    except ValidationError as e:
        err = e.errors()[0]
        loc = list(err["loc"])
        rule = None
        if len(loc) >= 2 and loc[0] == "rules" and isinstance(loc[1], int):
            try:
                rule = raw["rules"][loc[1]].get("name", f"#{loc[1]}")
            except Exception:
                rule = f"#{loc[1]}"
        where = ".".join(str(x) for x in loc)
        raise GrammarError(rule, None, f"{path}: {where}: {err['msg']}") from None
    return _build(doc, path, text, catalog)


def _build(doc: _GrammarDoc, path: str, text: str, catalog: Catalog) -> Grammar:
    def fail(rule: str | None, msg: str) -> GrammarError:
        return GrammarError(rule, None, f"{path}: {msg}")

    if not is_nonterminal(doc.start):
        raise fail(None, f"start symbol {doc.start!r} must be UPPER case (a non-terminal)")
    for sym, cls in doc.counts_as.items():
        if cls not in doc.limits:
            raise fail(None, f"counts_as.{sym} = {cls!r} is not one of the limits {sorted(doc.limits)}")
    for cls, lim in doc.limits.items():
        if lim.min > lim.max:
            raise fail(None, f"limits.{cls}: min {lim.min} > max {lim.max}")
    names: set[str] = set()
    rules: list[Rule] = []
    for rd in doc.rules:
        if rd.name in names:
            raise fail(rd.name, "duplicate rule name")
        names.add(rd.name)
        if not is_nonterminal(rd.lhs):
            raise fail(rd.name, f"lhs {rd.lhs!r} must be UPPER case (a non-terminal)")
        keys = [n.key for n in rd.nodes]
        if len(set(keys)) != len(keys):
            raise fail(rd.name, f"duplicate node keys {keys}")
        index = {k: i for i, k in enumerate(keys)}
        templates = []
        for n in rd.nodes:
            if not is_nonterminal(n.symbol) and n.symbol not in TERMINALS:
                raise fail(rd.name, f"symbol {n.symbol!r} is neither UPPER case nor one of {TERMINALS}")
            table = MODEL_TABLE.get(n.symbol)
            if is_nonterminal(n.symbol):
                table = "thrusters"  # a non-terminal may carry the thruster model chosen early
            if n.model is not None and n.model != "inherit":
                if table is None:
                    raise fail(rd.name, f"{n.symbol} takes no model")
                entries = getattr(catalog, table)
                if n.model not in entries:
                    raise fail(rd.name, f"model {n.model!r} of {n.symbol} "
                                        f"is not in the catalog's {table} {sorted(entries)}")
            if n.symbol in MODEL_TABLE and n.model is None:
                raise fail(rd.name, f"{n.symbol} needs a model")
            templates.append(NodeTemplate(n.key, n.symbol, n.model, tuple(sorted(n.attrs.items()))))
        edges = []
        for a, b, kind in rd.edges:
            if a not in index or b not in index:
                raise fail(rd.name, f"edge [{a}, {b}, {kind}] names a node key not in {keys}")
            edges.append((index[a], index[b], kind))
        for side, spec in (("incoming", rd.incoming), ("outgoing", rd.outgoing)):
            for k in spec:
                if k not in index:
                    raise fail(rd.name, f"{side}.{k} is not a node key of this rule {keys}")
        rules.append(
            Rule(
                name=rd.name,
                description=rd.description,
                lhs=rd.lhs,
                weight=rd.weight,
                nodes=tuple(templates),
                edges=tuple(edges),
                incoming=tuple((index[k], v) for k, v in rd.incoming.items()),
                outgoing=tuple((index[k], v) for k, v in rd.outgoing.items()),
            )
        )
    lhs_symbols = {r.lhs for r in rules}
    if doc.start not in lhs_symbols:
        raise fail(None, f"no rule expands the start symbol {doc.start}")
    for r in rules:
        for n in r.nodes:
            if is_nonterminal(n.symbol) and n.symbol not in lhs_symbols:
                raise fail(r.name, f"non-terminal {n.symbol} is produced but no rule expands it")
    canon = json.dumps(doc.model_dump(mode="json"), sort_keys=True)
    return Grammar(
        start=doc.start,
        rules=tuple(rules),
        limits=tuple((k, Limit(v.min, v.max)) for k, v in doc.limits.items()),
        counts_as=tuple(doc.counts_as.items()),
        source=path,
        version=hashlib.sha256(canon.encode()).hexdigest(),
    )
