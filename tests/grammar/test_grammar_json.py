"""Design JSON: bad or tampered documents give InputError naming the field."""
from __future__ import annotations

import copy

import pytest

from core.errors import InputError
from core.grammar import Design, GrammarError, derive


@pytest.fixture
def doc(fig2):
    return derive(fig2).finalize().with_default_theta().to_json()


def test_document_carries_graph_models_theta_and_summary(doc):
    assert doc["format"] == "auvfleet.design/1"
    assert {n["symbol"] for n in doc["nodes"]} == {"nose", "hull", "battery", "bay", "tail", "thruster"}
    assert {n["model"] for n in doc["nodes"] if n["symbol"] == "thruster"} == {"t200"}
    assert doc["theta"]["op.v_transit"] == 1.5
    assert len(doc["topology_hash"]) == 64 and doc["explanation"].startswith("nose, hull")
    # keys owned by others (metrics, candidate) are ignored on load
    assert Design.from_json({**doc, "metrics": {"x": 1}, "candidate": {}}) == Design.from_json(doc)


def test_partial_designs_round_trip(fig2):
    d = derive(fig2[:4])
    assert Design.from_json(d.to_json()) == d


def _edit(doc, fn):
    d = copy.deepcopy(doc)
    fn(d)
    return d


@pytest.mark.parametrize(
    "fn,match",
    [
        (lambda d: d.__setitem__("format", "other/9"), r"format"),
        (lambda d: d.__setitem__("nodes", []), r"nodes: must be a non-empty list"),
        (lambda d: d["nodes"][0].__setitem__("id", -3), r"nodes\[0\].id"),
        (lambda d: d["nodes"][1].__setitem__("id", d["nodes"][0]["id"]), r"nodes\[1\].id: duplicate"),
        (lambda d: d["edges"][0].__setitem__("kind", "glued"), r"edges\[0\].kind"),
        (lambda d: d["edges"][0].__setitem__("dst", 777), r"edges\[0\].dst"),
        (lambda d: d["derivation"].__setitem__(0, ["make_vehicle"]), r"derivation\[0\]"),
        (lambda d: d["nodes"][2].__setitem__("model", "li_po"), r"derivation: the graph does not match"),
        (lambda d: d["theta"].__setitem__("op.v_survey", 9.0), r"op.v_survey: 9.0 is outside"),
        (lambda d: d.__setitem__("theta", [1, 2]), r"theta"),
        (lambda d: d.__setitem__("next_id", 3), r"next_id"),
    ],
)
def test_bad_documents(doc, fn, match):
    with pytest.raises(InputError, match=match):
        Design.from_json(_edit(doc, fn))


def _no_derivation(doc):
    d = copy.deepcopy(doc)
    d["derivation"] = []
    return d


def test_graph_without_derivation_is_checked_structurally(doc):
    ok = _no_derivation(doc)
    assert Design.from_json(ok).topology_hash() == doc["topology_hash"]
    bad_model = _no_derivation(doc)
    next(n for n in bad_model["nodes"] if n["symbol"] == "battery")["model"] = "li_po"
    with pytest.raises(GrammarError, match=r"node 7.*li_po"):
        Design.from_json(bad_model)
    two_bays = _no_derivation(doc)
    two_bays["nodes"].append({"id": 50, "symbol": "bay", "model": "electronics_sonar", "attrs": {}})
    two_bays["edges"].append({"src": 5, "dst": 50, "kind": "contains"})
    two_bays["next_id"] = 51
    with pytest.raises(GrammarError, match=r"2 × bay"):
        Design.from_json(two_bays)
    bat_in_nose = _no_derivation(doc)
    for e in bat_in_nose["edges"]:
        if e["dst"] == 7:
            e["src"] = 1
    with pytest.raises(GrammarError, match=r"node 7.*hull segment"):
        Design.from_json(bat_in_nose)
    loose = _no_derivation(doc)
    loose["edges"] = [e for e in loose["edges"] if e["dst"] != 12]
    with pytest.raises(GrammarError, match=r"root|main thruster"):
        Design.from_json(loose)
    leftover = _no_derivation(doc)
    leftover["nodes"][0]["symbol"] = "NOSE"
    with pytest.raises(GrammarError, match=r"leftover non-terminal NOSE at node 1"):
        Design.from_json(leftover)
