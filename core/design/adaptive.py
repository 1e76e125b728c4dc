"""The adaptive library (issue 26; docs/model.md §Adaptive library): the mass and depth bins
chosen by the fleet problem, the paper's first item of future work (§VI).

The paper designs a fixed grid (6 mass limits × 4 depth cutoffs, §IV-B). Here the library starts
from a coarse grid over the mission's mass and depth ranges (`Domain`) and adds one cell at a time,
the one the fleet problem values most:

1. predict each candidate cell's design from the designed cells (`predict`): its survey rate,
   survey and transit times and mass fraction interpolated linearly in (log mass limit, depth),
   its sortie rate clipped to the dominance bounds (at least the best cell it dominates, whose
   design it can adopt as it is; at most the least cell dominating it);
2. re-solve the fleet (Algorithm 1, `core.fleet.solve_fleet`) with each prediction added to the
   library, on the demand cut at the library's depth ratings (`demand`);
3. design the candidate with the least predicted fleet time (ties: lighter, then shallower), with
   warm starts from its neighbours in the dominance order (`neighbours`), and apply the floors
   (`core.design.dominance.best_floor`) so the library stays monotone;

until N cells are designed or no candidate is predicted to shorten the mission by TOLERANCE, even
optimistically (`explore`: each candidate at its dominance upper bound, once the interpolated
predictions promise nothing).
`adaptive_library` is pure: the designs come from a callback, so the service can run each cell
as a Ray task.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from core.design.dominance import Cell, Donor, best_floor, dominated, inherited
from core.design.records import DesignRecord
from core.errors import InfeasibleError
from core.fleet import Candidate, FleetSolution, solve_fleet
from core.mission.spec import DepthBin

MASS_STEPS = 20  # candidate mass limits: a geometric ladder of MASS_STEPS + 1 values (×1.122 over 200–2000 kg)
DEPTH_STEPS = 8  # candidate depth ratings on a uniform slope: DEPTH_STEPS equal steps of the range (100 m)
TOLERANCE = 1e-3  # stop when no candidate is predicted to shorten the mission by 0.1 %
TIE_RTOL = 1e-8  # predicted times this close are a tie (the solver's gap is 1e-9)
_FIELDS = ("mass_fraction", "survey_rate_m2s", "t_survey_s", "t_transit_s")


@dataclass(frozen=True)
class Domain:
    """Where new cells may go: candidate mass limits and depth ratings, both ascending (the last
    depth is the full depth)."""

    masses: tuple[float, ...]
    depths: tuple[float, ...]

    def start(self) -> list[Cell]:
        """The coarse grid: the lightest, middle and heaviest mass × the shallowest and full depth."""
        ms = sorted({self.masses[0], self.masses[len(self.masses) // 2], self.masses[-1]})
        ds = sorted({self.depths[0], self.depths[-1]})
        return [Cell(m, d) for d in ds for m in ms]

    def candidates(self) -> list[Cell]:
        return [Cell(m, d) for d in self.depths for m in self.masses]

    def position(self, cell: Cell) -> tuple[float, float]:
        """(log mass, depth), each scaled to [0, 1] over the domain: where interpolation happens."""
        lo, hi = math.log(self.masses[0]), math.log(self.masses[-1])
        x = (math.log(cell.mass_limit_kg) - lo) / (hi - lo) if hi > lo else 0.0
        y = (cell.depth_m - self.depths[0]) / (self.depths[-1] - self.depths[0]) if len(self.depths) > 1 else 0.0
        return x, y


def domain(mission: Any, mass_steps: int = MASS_STEPS, depth_steps: int = DEPTH_STEPS) -> Domain:
    """The mission's domain. Masses: geometric from the least of `mass_limits_kg` to the greatest
    (at most the fleet mass), mass_steps + 1 values. Depths: a histogram's bin edges deeper than its
    shallowest edge (a rating between edges buys nothing: eq. (20) counts whole bins); a uniform
    slope's range cut in depth_steps equal steps."""
    lo = min(mission.mass_limits_kg)
    hi = min(max(mission.mass_limits_kg), mission.fleet_mass_kg)
    masses = (lo,) if hi <= lo else tuple(lo * (hi / lo) ** (j / mass_steps) for j in range(mass_steps + 1))
    if mission.bin_demand is not None:
        depths = tuple(sorted({b.hi_m for b in mission.depth_bins()}))
    else:
        d0, d1 = mission.depth_range_m
        depths = tuple(d0 + (d1 - d0) * k / depth_steps for k in range(1, depth_steps + 1))
    return Domain(masses, depths)


def demand(mission: Any, depths: Sequence[float]) -> list[DepthBin]:
    """Â_k of eq. (20) for a library rated at `depths`: a histogram's own bins; a uniform slope cut
    at the ratings (and the full depth), so each rating bounds a bin."""
    if mission.bin_demand is not None:
        return mission.depth_bins()
    lo, hi = mission.depth_range_m
    edges = [lo, *sorted({d for d in depths if lo < d < hi}), hi]
    return [DepthBin(a, b, mission.survey_area_m2 * (b - a) / (hi - lo)) for a, b in zip(edges, edges[1:])]


def sortie_rate(c: Candidate, charge_time_s: float) -> float:
    """a_sortie / t_sortie = r t_survey / (t_transit + t_survey + t_charge) (eq. 14)."""
    t = max(c.t_survey_s, 0.0)
    return c.survey_rate_m2s * t / (c.t_transit_s + t + charge_time_s)


def candidate(cell: Cell, design: DesignRecord) -> Candidate:
    """The fleet's row of a cell's design (a floor keeps its own, deeper, rating)."""
    return replace(design.candidate, id=cell.label())


def _interpolate(points: np.ndarray, values: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Piecewise-linear interpolation (a Delaunay triangulation); the nearest designed cell outside
    the triangulation or when the points are collinear (then linear along the line's axis)."""
    from scipy.interpolate import LinearNDInterpolator, NearestNDInterpolator
    from scipy.spatial import QhullError

    out = np.full((len(query), values.shape[1]), np.nan)
    spread = np.ptp(points, axis=0) > 0
    if spread.all() and len(points) >= 3:
        try:
            out = LinearNDInterpolator(points, values)(query)
        except QhullError:  # collinear
            pass
    elif spread.sum() == 1:  # one mass (or one depth): linear along the other axis
        a = int(np.flatnonzero(spread)[0])
        order = np.argsort(points[:, a], kind="stable")
        for k in range(values.shape[1]):
            out[:, k] = np.interp(query[:, a], points[order, a], values[order, k], left=np.nan, right=np.nan)
    missing = np.isnan(out).any(axis=1)
    if missing.any():
        out[missing] = NearestNDInterpolator(points, values)(query[missing]) if len(points) > 1 else values[0]
    return out


def predict(cells: Sequence[Cell], library: dict[Cell, DesignRecord | None], dom: Domain,
            charge_time_s: float, optimistic: bool = False) -> list[Candidate]:
    """Each new cell's predicted design (module docstring, step 1), from the library's designs
    (after floors): the interpolated fields, the survey rate scaled down to the least sortie rate
    of the cells dominating it, or, when below the best cell it dominates, that cell's design.
    `optimistic`: the survey rate scaled to that upper bound whenever there is one (the most any
    design of the cell could reach, if the designs of the cells dominating it are the best)."""
    known = [(c, candidate(c, d)) for c, d in sorted(library.items()) if d is not None]
    if not known:
        raise InfeasibleError("no library cell has a design to predict from")
    points = np.array([dom.position(c) for c, _ in known])
    values = np.array([[k.mass_kg / c.mass_limit_kg, k.survey_rate_m2s, k.t_survey_s, k.t_transit_s]
                       for c, k in known])
    fields = _interpolate(points, values, np.array([dom.position(c) for c in cells]))
    rates = {c: sortie_rate(k, charge_time_s) for c, k in known}
    out = []
    for cell, (frac, r, ts, tt) in zip(cells, fields):
        p = Candidate(id=cell.label(), mass_kg=frac * cell.mass_limit_kg, depth_m=cell.depth_m,
                      survey_rate_m2s=max(r, 0.0), t_survey_s=ts, t_transit_s=max(tt, 0.0))
        s = sortie_rate(p, charge_time_s)
        above = [rates[c] for c, _ in known if c.dominates(cell)]
        if above and s > 0 and (optimistic or s > min(above)):
            p = replace(p, survey_rate_m2s=p.survey_rate_m2s * min(above) / s)
            s = min(above)
        below = [(rates[c], k) for c, k in known if cell.dominates(c)]
        if below:
            best_rate, best = max(below, key=lambda rk: rk[0])
            if s < best_rate:
                p = replace(best, id=cell.label())
        out.append(p)
    return out


def fleet_time(mission: Any, rows: Sequence[Candidate], depths: Sequence[float]) -> tuple[float, FleetSolution | None]:
    """(mission time s, solution) of the best fleet of `rows` on the demand cut at `depths`; (inf, None)
    when no fleet covers the deepest bin."""
    if not rows:
        return math.inf, None
    try:
        sol = solve_fleet(rows, demand(mission, depths), mission.fleet_mass_kg, mission.charge_time_s,
                          robust_losses=mission.fleet.robust_losses)
    except InfeasibleError:
        return math.inf, None
    return sol.mission_time_s, sol


@dataclass(frozen=True)
class Choice:
    """The next cell and what the fleet problem predicts with it."""

    cell: Cell
    predicted_s: float  # the fleet's mission time with the predicted design added
    current_s: float  # ... without it
    optimistic: bool = False  # predicted at the dominance upper bound (exploration)

    @property
    def gain(self) -> float:
        """Predicted relative shortening of the mission (inf: the first feasible fleet)."""
        if math.isinf(self.current_s):
            return math.inf if math.isfinite(self.predicted_s) else 0.0
        return (self.current_s - self.predicted_s) / self.current_s


def covers(q: Candidate, p: Candidate) -> bool:
    """Row q can do whatever row p does in any fleet: as deep, no heavier, a survey rate and a survey
    time per sortie as large and a transit as short (then a_q(T) ≥ a_p(T) for every T, eq. (21):
    q flies p's schedule with each transit shortened). Adding such a p cannot shorten the mission."""
    return (q.depth_m >= p.depth_m and q.mass_kg <= p.mass_kg and q.survey_rate_m2s >= p.survey_rate_m2s
            and q.t_survey_s >= p.t_survey_s and q.t_transit_s <= p.t_transit_s)


def next_cell(mission: Any, library: dict[Cell, DesignRecord | None], dom: Domain,
              designed: set[Cell] | None = None, optimistic: bool = False) -> Choice | None:
    """The candidate (not yet designed) of least predicted fleet time (steps 1–2); ties within
    TIE_RTOL go to the lighter, then the shallower cell. A prediction some library row `covers`
    keeps the current time without a solve. None when every candidate is designed."""
    done = set(library) | (designed or set())
    cells = [c for c in dom.candidates() if c not in done]
    if not cells:
        return None
    rows = [candidate(c, d) for c, d in sorted(library.items()) if d is not None]
    depths = [c.depth_m for c in library]
    current, _ = fleet_time(mission, rows, depths)
    times = [current if any(covers(q, p) for q in rows) else fleet_time(mission, [*rows, p], [*depths, c.depth_m])[0]
             for c, p in zip(cells, predict(cells, library, dom, mission.charge_time_s, optimistic))]
    best = min(times)
    tied = [c for c, t in zip(cells, times) if t <= best * (1 + TIE_RTOL) or t == best]
    return Choice(min(tied), best, current, optimistic)


def floors(own: dict[Cell, DesignRecord | None]) -> dict[Cell, DesignRecord | None]:
    """The monotone library: each cell's own design, or the best design of a cell it dominates when
    that beats it (core.design.dominance.best_floor, marked `inherited_from`)."""
    below = [(c, d) for c, d in own.items() if d is not None]
    out = {}
    for cell, design in own.items():
        pick = best_floor(cell, design, below)
        out[cell] = design if pick is None else inherited(pick[1], pick[0])
    return out


def neighbours(cell: Cell, own: dict[Cell, DesignRecord | None]) -> tuple[Donor, ...]:
    """The warm starts of a new cell: the designed cells next to it in the dominance order (the
    heaviest-shallowest cells it dominates and the lightest-deepest cells dominating it), each with
    its own best design."""
    have = [c for c, d in own.items() if d is not None]
    below = dominated(cell, have)
    above = [c for c in have if c.dominates(cell)]
    nearest_below = [b for b in below if not any(o != b and o.dominates(b) for o in below)]
    nearest_above = [a for a in above if not any(o != a and a.dominates(o) for o in above)]
    return tuple(Donor(c, (own[c],)) for c in sorted({*nearest_below, *nearest_above}))


@dataclass(frozen=True)
class Step:
    """One cell added: what was predicted and what designing it achieved."""

    cell: Cell
    predicted_days: float | None  # the fleet's predicted mission time with it (None: a coarse-grid cell)
    achieved_days: float | None  # the fleet's mission time once it is designed (None: no fleet yet)
    sortie_rate_m2s: float | None  # its own design's (None: none found)
    warm_starts: tuple[Cell, ...] = ()
    optimistic: bool = False  # chosen by the optimistic prediction (no interpolated gain was left)


@dataclass(frozen=True)
class AdaptiveLibrary:
    own: dict[Cell, DesignRecord | None]  # each designed cell's own design (the callback's)
    library: dict[Cell, DesignRecord | None]  # after the floors: what the fleet uses
    steps: tuple[Step, ...]
    stopped: str  # "designs" (N reached), "tolerance", "candidates" (every candidate designed)
    fleet: FleetSolution | None

    @property
    def mission_time_days(self) -> float | None:
        return None if self.fleet is None else self.fleet.mission_time_days


@dataclass(frozen=True)
class Decision:
    """One step of the loop: the next cell (`choice`), or None and why the library is complete
    (`stopped`: "designs", N reached; "candidates", every candidate designed; "tolerance")."""

    choice: Choice | None
    stopped: str | None = None


def decide(mission: Any, own: dict[Cell, DesignRecord | None], dom: Domain, designs: int,
           tolerance: float = TOLERANCE, explore: bool = True) -> Decision:
    """The next cell after the designed cells `own` (each its own design, before the floors), or
    why there is none: the step of `adaptive_library`, and of the service's (services/controller/growth.py)."""
    if len(own) >= designs:
        return Decision(None, "designs")
    library = floors(own)
    choice = next_cell(mission, library, dom)
    if choice is None:
        return Decision(None, "candidates")
    if choice.gain < tolerance and explore:
        choice = next_cell(mission, library, dom, optimistic=True)
    if choice.gain < tolerance:
        return Decision(None, "tolerance")
    return Decision(choice)


# One design per request (cell, its warm starts), in order; None where no design was found.
DesignCells = Callable[[Sequence[tuple[Cell, tuple[Donor, ...]]]], Sequence[DesignRecord | None]]


def one_at_a_time(design_cell: Callable[[Cell, tuple[Donor, ...]], DesignRecord | None]) -> DesignCells:
    """A DesignCells from a per-cell callback `design_cell(cell, warm_starts)`."""
    def run(requests: Sequence[tuple[Cell, tuple[Donor, ...]]]) -> list[DesignRecord | None]:
        return [design_cell(c, w) for c, w in requests]
    return run


def adaptive_library(mission: Any, design_cells: DesignCells, *, designs: int | None = None,
                     tolerance: float = TOLERANCE, explore: bool = True, dom: Domain | None = None,
                     on_step: Callable[[Step], None] | None = None) -> AdaptiveLibrary:
    """Design the coarse grid (one batch, no warm starts), then add cells one at a time (module
    docstring) until `designs` cells (default: the mission's library.designs), a predicted gain
    below `tolerance`, or no candidate left. With `explore`, a step whose best interpolated gain is
    below `tolerance` takes the best optimistic one instead (`predict(optimistic=True)`), and the
    loop stops only when that too is below it."""
    dom = dom or domain(mission)
    n = mission.library_designs if designs is None else designs
    start = dom.start()
    if not len(start) <= n <= len(dom.candidates()):
        raise ValueError(f"designs must be in [{len(start)}, {len(dom.candidates())}] (the coarse grid to every "
                         f"candidate cell), got {n}")
    own: dict[Cell, DesignRecord | None] = dict(zip(start, design_cells([(c, ()) for c in start])))
    library = floors(own)
    steps = []
    for c in start:
        steps.append(Step(c, None, None, _rate(own[c])))
    time_s, fleet = library_fleet(mission, library)
    steps[-1] = replace(steps[-1], achieved_days=_days(time_s))
    for s in steps:
        if on_step is not None:
            on_step(s)
    while True:
        decision = decide(mission, own, dom, n, tolerance, explore)
        if decision.choice is None:
            stopped = decision.stopped
            break
        choice = decision.choice
        warm = neighbours(choice.cell, own)
        own[choice.cell] = design_cells([(choice.cell, warm)])[0]
        library = floors(own)
        time_s, fleet = library_fleet(mission, library)
        step = Step(choice.cell, _days(choice.predicted_s), _days(time_s), _rate(own[choice.cell]),
                    tuple(w.cell for w in warm), choice.optimistic)
        steps.append(step)
        if on_step is not None:
            on_step(step)
    return AdaptiveLibrary(own, library, tuple(steps), stopped, fleet)


def design_new_cell(job: tuple[Any, Cell, tuple[Donor, ...]]) -> DesignRecord | None:
    """One cell (mission, cell, warm starts): the mission's topology search, then its warm starts
    re-optimised and the local search (core.design.dominance.refine, the mission's refine_top_k and
    local_rounds; none when refine_top_k = 0); the best design by sortie rate, None if none is feasible."""
    from core.catalog import load_catalog
    from core.design.dominance import refine
    from core.design.topology_problem import DesignTask
    from core.design.topology_search import search

    mission, cell, warm = job
    best, searched = None, []
    for rec in search(mission, cell.mass_limit_kg, cell.depth_m):
        searched.append(rec)
        if rec.design is not None:
            best = rec.design
    k = mission.search.refine_top_k
    if warm and k > 0:
        task = DesignTask.from_mission(mission, cell.mass_limit_kg, cell.depth_m, catalog=load_catalog())
        for rec in refine(task, best, list(warm), k, local_rounds=mission.search.local_rounds,
                          max_iter=mission.search.slsqp_max_iter, searched=searched):
            if rec.design is not None:
                best = rec.design
    return best


def library_fleet(mission: Any, library: dict[Cell, DesignRecord | None]) -> tuple[float, FleetSolution | None]:
    """(mission time s, solution) of the best fleet of a library (after floors), on its own depth cuts."""
    rows = [candidate(c, d) for c, d in sorted(library.items()) if d is not None]
    return fleet_time(mission, rows, [c.depth_m for c in library])


def _rate(design: DesignRecord | None) -> float | None:
    return None if design is None else design.candidate.sortie_rate_m2s


def _days(seconds: float) -> float | None:
    from core.constants import DAY_S

    return None if math.isinf(seconds) else seconds / DAY_S
