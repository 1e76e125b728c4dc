"""The rules file: readable, named, checked at load; every rule applicable somewhere."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from core.catalog import DEFAULT_CATALOG_PATH, load_catalog
from core.grammar import DEFAULT_RULES_PATH, Design, GrammarError, default_grammar, derive, load_grammar
from core.grammar.rules import TERMINALS, is_nonterminal


def _raw() -> dict:
    return yaml.safe_load(DEFAULT_RULES_PATH.read_text())


def _write(tmp_path: Path, data: dict, name: str = "rules.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


def test_rules_are_named_described_and_typed():
    g = default_grammar()
    names = [r.name for r in g.rules]
    assert len(names) == len(set(names)) >= 10
    for r in g.rules:
        assert r.description.strip()
        assert is_nonterminal(r.lhs)
        for n in r.nodes:
            assert is_nonterminal(n.symbol) or n.symbol in TERMINALS
    rhs_terminals = {n.symbol for r in g.rules for n in r.nodes if not is_nonterminal(n.symbol)}
    assert rhs_terminals == set(TERMINALS)
    listing = g.listing().splitlines()
    assert len(listing) == len(g.rules) and all("→" in line for line in listing)


def test_grammar_expresses_the_required_pieces():
    g = default_grammar()
    by = {r.name: r for r in g.rules}
    # a mirrored pair, a centre-line single, thruster models from the catalog
    pair = by["mirror_thrusters"].nodes
    assert len(pair) == 2 and all(dict(n.attrs)["mirrored"] for n in pair)
    assert {dict(n.attrs)["side"] for n in pair} == {"port", "starboard"}
    assert dict(by["single_thruster"].nodes[0].attrs)["side"] == "centre"
    cat = load_catalog()
    models = {n.model for r in g.rules for n in r.nodes if n.model not in (None, "inherit")}
    assert set(cat.thrusters) <= models
    assert g.limit("hull").min == 1 and g.limit("hull").max >= 2
    assert (g.limit("bay").min, g.limit("bay").max) == (1, 1)


def test_every_rule_is_applicable_somewhere(samples):
    g = default_grammar()
    seen_applicable: set[str] = set()
    seen_used: set[str] = set()
    for d in samples[:100]:
        cur = Design.start()
        for name, nid in d.steps:
            seen_applicable |= {r for r, _ in cur.applicable()}
            assert (name, nid) in cur.applicable()
            cur = cur.apply(name, nid)
            seen_used.add(name)
        assert cur == d.__class__(d.graph, d.steps, None, g, d.catalog)
    assert seen_applicable == {r.name for r in g.rules}
    assert seen_used == {r.name for r in g.rules}


def test_the_max_limit_blocks_rules_from_the_applicable_list():
    g = default_grammar()
    d = derive([("make_vehicle", 0)])
    body = 2
    for _ in range(g.limit("hull").max - 1):
        d = d.apply("grow_hull", body)
        body = max(n.id for n in d.graph.nodes if n.symbol == "BODY")
    assert ("grow_hull", body) not in d.applicable()
    assert ("end_body", body) in d.applicable()
    with pytest.raises(GrammarError, match=rf"grow_hull.*node {body}.*at most {g.limit('hull').max}"):
        d.apply("grow_hull", body)


def _rule(raw: dict, name: str) -> dict:
    return next(r for r in raw["rules"] if r["name"] == name)


@pytest.mark.parametrize(
    "edit,match",
    [
        (lambda r: _rule(r, "make_vehicle").__setitem__("lhs", "vehicle"), r"make_vehicle.*UPPER"),
        (lambda r: _rule(r, "main_t200")["nodes"][1].__setitem__("model", "t9000"), r"main_t200.*t9000"),
        (lambda r: _rule(r, "add_battery")["nodes"][0].__setitem__("symbol", "engine"), r"add_battery.*engine"),
        (lambda r: _rule(r, "grow_hull").__setitem__("name", "make_vehicle"), r"make_vehicle.*duplicate"),
        (lambda r: _rule(r, "hull_segment")["nodes"][1].__setitem__("symbol", "ROOM"), r"hull_segment.*ROOM"),
        (lambda r: _rule(r, "hull_segment")["edges"].append(["h", "zz", "contains"]), r"hull_segment.*zz"),
        (lambda r: _rule(r, "end_body").__setitem__("colour", "red"), r"end_body.*colour"),
        (lambda r: _rule(r, "add_bay").setdefault("edges", []).append(["e", "s", "glued"]), r"add_bay.*edges"),
        (lambda r: _rule(r, "add_bay")["nodes"][0].pop("model"), r"add_bay.*needs a model"),
        (lambda r: _rule(r, "hull_segment")["nodes"][0].__setitem__("model", "t200"), r"hull_segment.*takes no model"),
        (lambda r: r["limits"]["bay"].__setitem__("min", 2), r"limits.bay.*min 2 > max 1"),
        (lambda r: r["counts_as"].__setitem__("SLOT", "room"), r"counts_as.SLOT.*room"),
    ],
)
def test_bad_rules_file_names_the_rule(tmp_path, edit, match):
    raw = _raw()
    edit(raw)
    p = _write(tmp_path, raw)
    with pytest.raises(GrammarError, match=match) as ei:
        load_grammar(p)
    assert str(p) in str(ei.value)


def test_rules_are_checked_against_the_catalog(tmp_path):
    cat = yaml.safe_load(DEFAULT_CATALOG_PATH.read_text())
    del cat["thrusters"]["t500"]
    p = tmp_path / "cat.yaml"
    p.write_text(yaml.safe_dump(cat))
    with pytest.raises(GrammarError, match=r"extra_t500.*t500.*not in the catalog"):
        load_grammar(catalog=load_catalog(p))


def test_unreadable_rules_file(tmp_path):
    with pytest.raises(GrammarError, match="cannot read"):
        load_grammar(tmp_path / "none.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("rules: [unclosed\n")
    with pytest.raises(GrammarError, match="YAML"):
        load_grammar(bad)
