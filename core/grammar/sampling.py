"""Random complete designs, reproducible from a seed (docs/model.md §Grammar and cages)."""
from __future__ import annotations

import numpy as np

from core import validate
from core.catalog import Catalog
from core.errors import AuvfleetError
from core.grammar.derivation import Builder, check_complete
from core.grammar.design import Design, resolve
from core.grammar.errors import GrammarError
from core.grammar.rules import Grammar, is_nonterminal

MAX_ATTEMPTS = 1000


def sample_design(
    seed: int | np.random.Generator,
    catalog: Catalog | None = None,
    grammar: Grammar | None = None,
    *,
    with_theta: bool = True,
) -> Design:
    """A random complete valid design with default θ.

    Leftmost derivation: always expand the lowest-id non-terminal, choosing among its
    applicable rules with the rules' weights; a derivation that ends short of a `min`
    limit (no bay, no battery) is discarded and redrawn from the same generator.
    """
    if isinstance(seed, np.random.Generator):
        rng = seed
    else:
        rng = np.random.default_rng(validate.integer("seed", seed, 0))
    g, c = resolve(grammar, catalog)
    for _ in range(MAX_ATTEMPTS):
        b = Builder(g)
        steps: list[tuple[str, int]] = []
        while True:
            pending = [i for i, n in b.nodes.items() if is_nonterminal(n.symbol)]
            if not pending:
                break
            nid = min(pending)
            options = [r for r in g.rules_for(b.nodes[nid].symbol) if b.blocked_by(r) is None]
            if not options:
                break  # dead end: redraw
            w = np.array([r.weight for r in options])
            rule = options[int(rng.choice(len(options), p=w / w.sum()))]
            b.apply(rule, nid)
            steps.append((rule.name, nid))
        graph = b.freeze()
        try:
            check_complete(g, graph, tuple(steps))
        except GrammarError:
            continue
        design = Design(graph, tuple(steps), None, g, c).finalize()
        return design.with_default_theta() if with_theta else design
    raise AuvfleetError(f"no complete design in {MAX_ATTEMPTS} random derivations; check the grammar limits")
