"""Planning (queued → running): a mission's design cells, their cache keys and their rows.

`compute_plan` is pure (no lock, no database); `write_plan` stores it in one transaction:
one design row per cache key, shared by every mission that needs the same design, and one
task row per cell. The refine stage's readiness (`refine_ready`) and inputs (`refine_inputs`)
are read from the same rows.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from sqlalchemy import select
from sqlalchemy.orm import Session

from core.design import adaptive
from core.design.dominance import Cell
from core.design.records import TopologyRecord
from core.mission.spec import ADAPTIVE_START_CELLS as ADAPTIVE_START
from core.mission.spec import Mission as MissionSpec
from core.states import FINISHED, RETRIED, REUSABLE, DesignStatus, MissionState

from ..db.tables import EVALUATION_FIELDS, DesignRow, DesignTaskRow, MissionRow, utcnow
from ..design_key import design_inputs, design_key
from .store import event


class PlanRejected(Exception):
    """A mission the controller refuses to plan (the message is its reason)."""


@dataclass(frozen=True)
class PlannedTask:
    kind: str  # library | homogeneous
    mass_limit_kg: float
    depth_m: float
    vehicle_count: int | None  # N of the homogeneous baseline


@dataclass(frozen=True)
class Plan:
    """A queued mission's design cells with their cache keys, computed without the lock."""

    mission_id: int
    budget: int
    physics: str  # the preset's name (core.physics)
    cells: list[tuple[PlannedTask, dict[str, Any], str]]  # (task, key inputs, cache key)
    # per planned task (same order): the refine stage's (key inputs, cache key), or None
    refine: list[tuple[dict[str, Any], str] | None] = field(default_factory=list)


def plan_size(spec: dict[str, Any], homogeneous_counts: list[int] | None = None) -> int:
    """len(plan_tasks(...)) of a mission's JSON from its list lengths (at least that if the
    counts repeat; 0 for a missing or malformed list: validation reports those)."""
    def length(value: Any) -> int:
        return len(value) if isinstance(value, (list, tuple)) else 0

    counts = spec.get("homogeneous_counts") if homogeneous_counts is None else homogeneous_counts
    cells = length(spec.get("depth_cutoffs_m")) * length(spec.get("mass_limits_kg"))
    library = spec.get("library")
    if isinstance(library, dict) and library.get("strategy") == "adaptive":  # N cells, added as it runs
        designs = library.get("designs")
        cells = designs if isinstance(designs, int) and not isinstance(designs, bool) else max(cells, ADAPTIVE_START)
    return cells + length(counts)


def plan_tasks(mission: MissionSpec, homogeneous_counts: list[int] | None = None) -> list[PlannedTask]:
    """The designs a mission needs: its library grid (an adaptive library: its coarse grid,
    growth.py adds the rest), then fleet_mass/N at full depth per N.

    `homogeneous_counts` (the service setting) replaces the mission's list when not None."""
    counts = list(mission.homogeneous_counts) if homogeneous_counts is None else list(homogeneous_counts)
    grid = ([(c.mass_limit_kg, c.depth_m) for c in adaptive.domain(mission).start()]
            if mission.library.strategy == "adaptive" else mission.library_grid())
    planned = [PlannedTask("library", float(mass), float(depth), None) for mass, depth in grid]
    planned += [PlannedTask("homogeneous", mission.fleet_mass_kg / n, float(mission.full_depth_m), n)
                for n in sorted(set(counts))]
    return planned


def refine_keys(cells: list[tuple[PlannedTask, dict[str, Any], str]], k: int,
                local_rounds: int = 0) -> list[tuple[dict[str, Any], str] | None]:
    """The refine stage's (key inputs, cache key) of each planned cell, or None when k = 0:
    its result (after the floors) is determined by its own search key, k, the local search's
    rounds and the search keys of the grid (its warm starts come from the comparable cells,
    its floors from the cells it dominates, whose warm starts come from theirs)."""
    if k <= 0:
        return [None] * len(cells)
    grid = sorted({key for _, _, key in cells})
    out = []
    for _, _, key in cells:
        inputs = {"stage": "refine", "search_key": key, "refine_top_k": int(k), "local_rounds": int(local_rounds),
                  "grid_search_keys": grid}
        out.append((inputs, design_key(inputs)))
    return out


def adaptive_refine_key(search_key: str, k: int, local_rounds: int,
                        warm_starts: list[Cell]) -> tuple[dict[str, Any], str]:
    """An adaptive library cell's refine row: warm starts from the given neighbours' designs, then
    the local search (none for a coarse-grid cell, which has no warm starts: core.design.adaptive.
    design_new_cell). Its floors depend on the whole library, which the search key's mission spec
    determines, so the row is that mission's own."""
    rounds = int(local_rounds) if warm_starts and k > 0 else 0
    inputs = {"stage": "refine", "search_key": search_key, "refine_top_k": int(k), "local_rounds": rounds,
              "adaptive": {"warm_starts": [[c.mass_limit_kg, c.depth_m] for c in warm_starts]}}
    return inputs, design_key(inputs)


def compute_plan(mission_id: int, spec: dict[str, Any], max_designs: int,
                 homogeneous_counts: list[int] | None) -> Plan:
    """The mission's cells and cache keys: pure computation, no lock, no database."""
    # Counted on the stored JSON, before validation: a huge row is refused whatever
    # bounds the spec model enforces, without validating (or building) its grid.
    size = plan_size(spec, homogeneous_counts)
    if size > max_designs:
        raise PlanRejected(f"the mission needs {size} design searches; at most {max_designs} are allowed per mission")
    mission = MissionSpec.model_validate(spec)
    cells = []
    for p in plan_tasks(mission, homogeneous_counts):
        inputs = design_inputs(spec, p.mass_limit_kg, p.depth_m)
        cells.append((p, inputs, design_key(inputs)))
    k, rounds = mission.search.refine_top_k, mission.search.local_rounds
    if mission.library.strategy == "adaptive":  # every library cell has its own row, for the floors
        refine = [adaptive_refine_key(key, k, rounds, []) if p.kind == "library" else None for p, _, key in cells]
    else:
        refine = refine_keys(cells, k, rounds)
    return Plan(mission_id, mission.search.topologies, mission.physics, cells, refine)


def write_plan(s: Session, plan: Plan) -> None:
    """Store the plan: queued → running, one design row per cache key (shared). A mission
    cancelled while it was planned stays cancelled."""
    m = s.get(MissionRow, plan.mission_id)
    if m is None or m.state != MissionState.queued:
        return
    refine = plan.refine or [None] * len(plan.cells)
    keys = sorted({key for _, _, key in plan.cells} | {r[1] for r in refine if r is not None})
    designs = {d.cache_key: d for d in s.scalars(select(DesignRow).where(DesignRow.cache_key.in_(keys)))}

    def row(key: str, p: PlannedTask, inputs: dict[str, Any], stage: str, budget: int,
            base: DesignRow | None = None) -> DesignRow:
        return design_row(s, designs, key, p.mass_limit_kg, p.depth_m, inputs, stage, budget, plan.physics, base)

    for (p, inputs, key), ref in zip(plan.cells, refine):
        searched = row(key, p, inputs, "search", plan.budget)
        final = searched if ref is None else row(ref[1], p, ref[0], "refine", 0, searched)
        if ref is None and lacks_artifacts(s, searched):
            searched.status = DesignStatus.pending  # stored as another mission's search only: run again, with them
        s.add(DesignTaskRow(
            mission=m, design=final, search_design=None if ref is None else searched,
            kind=p.kind, mass_limit_kg=p.mass_limit_kg, depth_m=p.depth_m,
            vehicle_count=p.vehicle_count, cached=final.status in REUSABLE,
        ))
    m.state, m.started_at = MissionState.running, utcnow()
    s.flush()
    finals = {t.design_id for t in m.tasks}
    cached = sum(t.cached for t in m.tasks)
    library = sum(p.kind == "library" for p, _, _ in plan.cells)
    homogeneous = len(plan.cells) - library
    event(s, m.id, f"started: {library} library cells and {homogeneous} homogeneous "
          f"design{'s' * (homogeneous != 1)}, {len(finals)} design searches ({cached} already stored), "
          f"{plan.physics} physics", "search")


def design_row(s: Session, designs: dict[str, DesignRow], key: str, mass_limit_kg: float, depth_m: float,
               inputs: dict[str, Any], stage: str, budget: int, physics: str,
               base: DesignRow | None = None) -> DesignRow:
    """The design row of cache key `key` (`designs`: the rows found so far, by key): a new
    pending row, or the stored one (retried if it failed or was cancelled)."""
    d = designs.get(key)
    if d is None:
        d = designs[key] = DesignRow(
            cache_key=key, mass_limit_kg=mass_limit_kg, depth_m=depth_m, key_inputs=inputs,
            status=DesignStatus.pending, budget=budget, topologies_done=0, submissions=0, stage=stage,
            base=base, physics=physics,
        )
        s.add(d)
    elif d.status in RETRIED:
        d.status, d.error = DesignStatus.pending, None  # a new mission retries it
    return d


def is_final(s: Session, design_id: int) -> bool:
    """Some task's final design is row `design_id` (not only the search a refine row replaces):
    a search makes its meshes and picture only then."""
    return s.scalar(select(DesignTaskRow.id).where(DesignTaskRow.design_id == design_id).limit(1)) is not None


def lacks_artifacts(s: Session, d: DesignRow) -> bool:
    """A succeeded search row stored without meshes (it was only a search then, `is_final`)."""
    if d.id is None or d.stage != "search" or d.status != DesignStatus.succeeded or d.error:
        return False
    return bool(s.scalar(select(DesignRow.mesh_stl.is_(None)).where(DesignRow.id == d.id)))


def add_cell(s: Session, m: MissionRow, cell: Cell, warm_starts: list[Cell]) -> DesignTaskRow:
    """An adaptive library's new cell in mission `m`: its search row (shared by cache key) and its
    own refine row, warm-started from `warm_starts` (core.design.adaptive.neighbours)."""
    mission = MissionSpec.model_validate(m.spec)
    inputs = design_inputs(m.spec, cell.mass_limit_kg, cell.depth_m)
    key = design_key(inputs)
    ref_inputs, ref_key = adaptive_refine_key(key, mission.search.refine_top_k, mission.search.local_rounds,
                                              warm_starts)
    found = {d.cache_key: d for d in s.scalars(select(DesignRow).where(DesignRow.cache_key.in_([key, ref_key])))}
    searched = design_row(s, found, key, cell.mass_limit_kg, cell.depth_m, inputs, "search",
                          mission.search.topologies, mission.physics)
    final = design_row(s, found, ref_key, cell.mass_limit_kg, cell.depth_m, ref_inputs, "refine", 0,
                       mission.physics, searched)
    t = DesignTaskRow(mission=m, design=final, search_design=searched, kind="library",
                      mass_limit_kg=cell.mass_limit_kg, depth_m=cell.depth_m, vehicle_count=None,
                      cached=final.status in REUSABLE)
    s.add(t)
    s.flush()
    return t


def refine_ready(m: MissionRow, t: DesignTaskRow) -> bool:
    """A refine row may start once the searches of its cell and of every comparable cell
    (their leaders are its warm starts) are finished."""
    if t.search_design is None or t.search_design.status not in FINISHED:
        return False
    cell = Cell(t.mass_limit_kg, t.depth_m)
    for o in m.tasks:
        other = Cell(o.mass_limit_kg, o.depth_m)
        search = o.search_design or o.design
        if (cell.dominates(other) or other.dominates(cell)) and search is not None and search.status not in FINISHED:
            return False
    return True


def searched(base: DesignRow | None) -> list[TopologyRecord]:
    """The topology records a search row stored (its evaluations, in order): what the refine
    step's local search does not optimise again (core.design.local.from_search)."""
    if base is None or base.status != DesignStatus.succeeded:
        return []
    return [TopologyRecord(budget=base.budget, **{k: getattr(e, k) for k in EVALUATION_FIELDS})
            for e in sorted(base.evaluations, key=lambda e: e.index)]


def refine_inputs(m: MissionRow, d: DesignRow) -> tuple[dict[str, Any] | None, list[dict[str, Any]]]:
    """The refine row `d`'s inputs within mission `m`: its search's design and, per comparable
    cell, its warm starts: the search's leaders of a cell it dominates, the search's best of
    a cell that dominates it. (The search's records: `searched`.)"""
    base = d.base
    own = base.design_json if base is not None and base.status == DesignStatus.succeeded else None
    cell = Cell(d.mass_limit_kg, d.depth_m)
    donors: dict[Cell, dict[str, Any]] = {}
    adaptive_inputs = (d.key_inputs or {}).get("adaptive")
    if adaptive_inputs is not None:  # the named neighbours, each with its own (pre-floor) design
        finals = {Cell(t.mass_limit_kg, t.depth_m): t.design for t in m.tasks if t.kind == "library"}
        for mass, depth in adaptive_inputs["warm_starts"]:
            c = Cell(float(mass), float(depth))
            row = finals.get(c)
            leaders = [row.design_json] if row is not None and row.status == DesignStatus.succeeded else []
            donors[c] = {"mass_limit_kg": c.mass_limit_kg, "depth_m": c.depth_m, "leaders": leaders}
        return own, [donors[c] for c in sorted(donors)]
    for t in m.tasks:
        c = Cell(t.mass_limit_kg, t.depth_m)
        if c in donors or not (cell.dominates(c) or c.dominates(cell)):
            continue
        search = t.search_design
        best = [search.design_json] if search is not None and search.design_json else []
        leaders = (search.leaders if cell.dominates(c) and search is not None and search.leaders is not None
                   else best)
        donors[c] = {"mass_limit_kg": c.mass_limit_kg, "depth_m": c.depth_m, "leaders": leaders}
    return own, [donors[c] for c in sorted(donors)]
