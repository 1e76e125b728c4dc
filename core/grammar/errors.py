"""Grammar errors: bad input that names the rule and the node."""
from __future__ import annotations

from core.errors import InputError


class GrammarError(InputError):
    """A derivation step, a design graph or the rules file is invalid."""

    def __init__(self, rule: str | None, node: int | None, message: str):
        self.rule = rule
        self.node = node
        parts = []
        if rule is not None:
            parts.append(f"rule {rule!r}")
        if node is not None:
            parts.append(f"node {node}")
        super().__init__(" at ".join(parts) if parts else "design", message)
