"""AUV graph grammar: rules (rules.yaml), derivations, designs, random sampling, θ layout."""
from core.grammar.canonical import canonical_form, topology_hash
from core.grammar.design import Design, derive
from core.grammar.errors import GrammarError
from core.grammar.graph import DesignGraph, Edge, Node
from core.grammar.params import ParamSpec, default_theta, parameter_layout, validate_theta
from core.grammar.rules import DEFAULT_RULES_PATH, Grammar, Rule, default_grammar, load_grammar
from core.grammar.sampling import sample_design

__all__ = [
    "DEFAULT_RULES_PATH",
    "Design",
    "DesignGraph",
    "Edge",
    "Grammar",
    "GrammarError",
    "Node",
    "ParamSpec",
    "Rule",
    "canonical_form",
    "default_grammar",
    "default_theta",
    "derive",
    "load_grammar",
    "parameter_layout",
    "sample_design",
    "topology_hash",
    "validate_theta",
]
