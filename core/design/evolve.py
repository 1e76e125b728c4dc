"""The evolutionary topology search, `search.strategy: evolve` (docs/model.md §Random search).

A steady-state evolutionary search over the grammar: the first topologies are random
draws (`sample_design`, as in the random search); after that each new topology is, with
probability 1 − EXPLORE, a child of one of the ELITE best feasible topologies so far (rank
weights 1, 1/2, 1/3, …), made by one edit through the grammar's rules
(`core.grammar.edits`: add / remove a battery, a hull segment or an extra thruster, move a
component, swap a thruster model, mirror / unmirror), or two with probability
SECOND_EDIT; otherwise a random draw. Duplicates (same canonical hash) are skipped by the
search loop and cost no SLSQP run, as in the random search, so the budget is the same:
`search.topologies` distinct topologies optimised.

A child's SLSQP runs twice, and the better result is kept (`start_thetas`, CHILD_STARTS =
"both"): from `initial_theta` (the random search's start) and from that start with the
parameters it shares with its parent (same origin node; interface radii by position; the
speeds) set to the parent's optimised values. It is still one topology of the budget;
the records' iteration counts and wall times include both runs. Everything draws from the
search's one seeded generator: the same mission and seed give the same topologies in the
same order.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from core.catalog import Catalog
from core.design.initial import initial_theta
from core.design.slsqp import violation
from core.design.topology_problem import OBJECTIVE_SCALE, DesignTask, TopologyProblem
from core.grammar import Design, sample_design
from core.grammar.edits import Realised, edit
from core.mission.spec import STRATEGIES  # the values `search.strategy` allows

INITIAL_FRACTION = 0.25  # share of the budget drawn at random before any edit (at least MIN_INITIAL)
MIN_INITIAL = 2
EXPLORE = 0.2  # after that, the chance that a topology is still a random draw
ELITE = 4  # parents come from the best ELITE feasible topologies so far
SECOND_EDIT = 0.25  # the chance that a child gets a second edit
# A child's SLSQP starts: "initial" (initial_theta only), "inherited" (initial_theta with the
# parent's shared parameters), "better" (whichever of the two starts scores better),
# "both" (SLSQP from each, the better result kept).
CHILD_STARTS = "initial"  # one SLSQP run per topology, as random: equal budget (docs/search_strategy.md)


@dataclass(frozen=True)
class Proposal:
    """A topology to optimise, and where it came from."""

    design: Design
    how: str  # "random" or e.g. "add_battery of #3"
    parent_theta: dict[str, float] | None = None  # the parent's optimised θ
    origin: dict[int, int] = field(default_factory=dict)  # child node id -> parent node id


class RandomProposer:
    """The paper's random search (§IV-B): every topology a fresh draw."""

    def __init__(self, rng: np.random.Generator, catalog: Catalog):
        self.rng, self.catalog = rng, catalog

    def propose(self, evaluated: int) -> Proposal:
        return Proposal(sample_design(self.rng, catalog=self.catalog), "random")

    def observe(self, proposal: Proposal, index: int, feasible: bool, objective: float | None,
                theta: dict[str, float] | None) -> None:
        pass


@dataclass(frozen=True)
class _Member:
    index: int
    design: Design
    objective: float
    theta: dict[str, float]


class EvolveProposer:
    """Edits of the best topologies so far, with random draws for exploration."""

    def __init__(self, rng: np.random.Generator, catalog: Catalog, budget: int):
        self.rng, self.catalog = rng, catalog
        self.initial = max(MIN_INITIAL, math.ceil(INITIAL_FRACTION * budget))
        self.elite: list[_Member] = []  # best first

    def propose(self, evaluated: int) -> Proposal:
        rng = self.rng
        if evaluated < self.initial or not self.elite or rng.random() < EXPLORE:
            return Proposal(sample_design(rng, catalog=self.catalog), "random")
        w = 1.0 / np.arange(1, len(self.elite) + 1)
        parent = self.elite[int(rng.choice(len(self.elite), p=w / w.sum()))]
        first = edit(parent.design, rng)
        if first is None:
            return Proposal(sample_design(rng, catalog=self.catalog), "random")
        names, child = [first[0]], first[1]
        if rng.random() < SECOND_EDIT:
            second = edit(child.design, rng)
            if second is not None:
                names.append(second[0])
                child = Realised(second[1].design, {c: child.origin[m] for c, m in second[1].origin.items()
                                                    if m in child.origin})
        return Proposal(child.design, f"{' + '.join(names)} of #{parent.index}", parent.theta, child.origin)

    def observe(self, proposal: Proposal, index: int, feasible: bool, objective: float | None,
                theta: dict[str, float] | None) -> None:
        if not feasible or objective is None or theta is None:
            return
        self.elite.append(_Member(index, proposal.design, objective, theta))
        self.elite.sort(key=lambda m: (m.objective, m.index))
        del self.elite[ELITE:]


def proposer(strategy: str, rng: np.random.Generator, catalog: Catalog, budget: int):
    if strategy == "random":
        return RandomProposer(rng, catalog)
    if strategy == "evolve":
        return EvolveProposer(rng, catalog, budget)
    raise ValueError(f"unknown search strategy {strategy!r}; allowed: {', '.join(STRATEGIES)}")


# ---- warm start ----------------------------------------------------------------------

_NODE_PARAM = re.compile(r"^(seg|bat|bay|thr)(\d+)\.(.+)$")
_IFACE = re.compile(r"^iface(\d+)\.radius$")


def inherited_theta(names: list[str], parent_theta: dict[str, float], origin: dict[int, int]) -> dict[str, float]:
    """The child's parameters that have a counterpart in the parent's θ: a node's parameters
    through `origin`, interface radii by relative position along the chain, the speeds."""
    n_child = sum(1 for n in names if _IFACE.match(n)) - 1
    n_parent = sum(1 for n in parent_theta if _IFACE.match(n)) - 1
    out: dict[str, float] = {}
    for name in names:
        m = _NODE_PARAM.match(name)
        if m is not None:
            old = origin.get(int(m.group(2)))
            src = None if old is None else f"{m.group(1)}{old}.{m.group(3)}"
        elif (mi := _IFACE.match(name)) is not None:
            i = int(mi.group(1))
            j = i if n_child <= 0 else round(i * n_parent / n_child)
            src = f"iface{j}.radius"
        else:
            src = name  # op.v_transit, op.v_survey
        if src is not None and src in parent_theta:
            out[name] = parent_theta[src]
    return out


def start_thetas(prob: TopologyProblem, task: DesignTask, proposal: Proposal,
                 mode: str | None = None) -> list[dict[str, float]]:
    """SLSQP's start(s) for a proposal: `initial_theta`, and for a child that start with the
    parameters it shares with its parent taken from the parent ("inherited"), per `mode`
    (default CHILD_STARTS). "better" keeps the start that is feasible (within the
    tolerances) before one that is not, then the smaller violation, then the larger objective."""
    mode = CHILD_STARTS if mode is None else mode
    cold = initial_theta(prob, power=task.physics.propulsion.power)
    if proposal.parent_theta is None or mode == "initial":
        return [cold]
    lo = dict(zip(prob.names, prob.lower))
    hi = dict(zip(prob.names, prob.upper))
    warm = dict(cold)
    for k, v in inherited_theta(list(prob.names), proposal.parent_theta, proposal.origin).items():
        warm[k] = float(min(max(v, lo[k]), hi[k]))

    def score(theta: dict[str, float]) -> tuple[float, float]:
        try:
            ev = prob.evaluate(prob.to_x(theta), False)
            viol = violation(ev, prob.eq_tol, prob.ineq_tol)
            f = float(ev.f) * OBJECTIVE_SCALE
        except (ValueError, ArithmeticError, RuntimeError):
            return math.inf, math.inf
        if not (math.isfinite(viol) and math.isfinite(f)):
            return math.inf, math.inf
        return viol, f

    if mode == "inherited":
        return [warm]
    if mode == "both":
        return [cold, warm]
    if mode == "better":
        return [warm] if score(warm) < score(cold) else [cold]
    raise ValueError(f"unknown start mode {mode!r}; allowed: initial | inherited | better | both")
