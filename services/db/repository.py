"""Queries of the service database. Reads only: the controller does every write.

Functions take a Session and return plain JSON-able dicts shaped like the API's
response models (services/api/schemas.py), so the routers stay thin.
"""
from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import Select, func, select
from sqlalchemy.orm import Session

from core.states import ENDED, FINISHED, SEARCHING, DesignStatus

from .tables import DesignRow, DesignTaskRow, EvaluationRow, FleetRow, MissionRow


def _iso(t: datetime | None) -> str | None:
    return None if t is None else t.isoformat() + "Z"


def _columns(row: Any, names: tuple[str, ...]) -> dict[str, Any]:
    """The row's attributes by name, timestamps (`*_at`) as ISO 8601 UTC text."""
    return {n: _iso(getattr(row, n)) if n.endswith("_at") else getattr(row, n) for n in names}


def mission_summary(m: MissionRow) -> dict[str, Any]:
    return {
        **_columns(m, ("id", "name", "state", "reason", "created_at", "started_at", "finished_at")),
        "links": {
            "self": f"/v1/missions/{m.id}",
            "designs": f"/v1/missions/{m.id}/designs",
            "fleet": f"/v1/missions/{m.id}/fleet",
        },
    }


def get_mission(session: Session, mission_id: int) -> MissionRow | None:
    return session.get(MissionRow, mission_id)


def list_missions(
    session: Session, *, state: str | None, cursor: int | None, limit: int
) -> tuple[list[dict[str, Any]], int | None]:
    """Newest first; keyset pagination on the id (`cursor` = last id of the previous page)."""
    query: Select[tuple[MissionRow]] = select(MissionRow).order_by(MissionRow.id.desc()).limit(limit + 1)
    if state is not None:
        query = query.where(MissionRow.state == state)
    if cursor is not None:
        query = query.where(MissionRow.id < cursor)
    rows = list(session.scalars(query))
    more = len(rows) > limit
    rows = rows[:limit]
    return [mission_summary(m) for m in rows], (rows[-1].id if more and rows else None)


def _eval_stats(session: Session, design_ids: list[int]) -> dict[int, tuple[int, float]]:
    """design id -> (evaluations stored, mean wall time per topology)."""
    if not design_ids:
        return {}
    rows = session.execute(
        select(
            EvaluationRow.design_id,
            func.count(EvaluationRow.id),
            func.avg(EvaluationRow.wall_s),
        )
        .where(EvaluationRow.design_id.in_(design_ids))
        .group_by(EvaluationRow.design_id)
    ).all()
    return {d: (int(n), float(w or 0.0)) for d, n, w in rows}


def task_progress(t: DesignTaskRow, d: DesignRow | None, stats: dict[int, tuple[int, float]],
                  default_budget: int, fallback_wall_s: float | None,
                  search: DesignRow | None = None) -> dict[str, Any]:
    """A task's progress over its stages: the search, then (with `search`) the refine row `d`.
    Until the search is finished the status is the search's; topologies count both stages."""
    searching = search is not None and search.status not in ENDED
    rows = [r for r in (search, d) if r is not None]
    budget = sum(r.budget for r in rows if r.budget) or default_budget
    if search is not None and not search.budget:
        budget += default_budget
    done = sum(r.topologies_done for r in rows)
    status = search.status if searching else (d.status if d is not None else DesignStatus.pending)
    now = search if searching else d
    wall = stats.get(now.id, (0, 0.0))[1] if now is not None else 0.0
    per_topology = wall if wall > 0 else fallback_wall_s
    finished = status in ENDED and not searching
    eta = 0.0 if finished else (None if per_topology is None else max(budget - done, 0) * per_topology)
    best = d.best_rate_m2s if d is not None and d.best_rate_m2s is not None else (
        search.best_rate_m2s if search is not None else None)
    return {
        "task_id": t.id,
        "kind": t.kind,
        "mass_limit_kg": t.mass_limit_kg,
        "depth_m": t.depth_m,
        "vehicle_count": t.vehicle_count,
        "design_id": t.design_id,
        "search_design_id": t.search_design_id,
        "stage": "search" if (search is None or searching) else "refine",
        "status": status,
        "cached": t.cached,
        "topologies_done": done,
        "topologies_budget": budget,
        "best_rate_m2s": best,
        "eta_s": eta,
        "error": (now.error if now is not None else None),
    }


def mission_detail(session: Session, m: MissionRow, parallelism: int = 1) -> dict[str, Any]:
    """State plus per-design progress and an ETA (remaining topologies × mean time / CPUs)."""
    tasks = list(m.tasks)
    design_ids = sorted({i for t in tasks for i in (t.design_id, t.search_design_id) if i is not None})
    designs = {d.id: d for d in session.scalars(select(DesignRow).where(DesignRow.id.in_(design_ids)))}
    stats = _eval_stats(session, design_ids)
    walls = [w for n, w in stats.values() if n > 0 and w > 0]
    fallback = sum(walls) / len(walls) if walls else None
    budget = int(m.spec.get("search", {}).get("topologies", 0))
    seen: set[int] = set()
    progress = []
    remaining_s: float | None = 0.0
    for t in tasks:
        d = designs.get(t.design_id) if t.design_id is not None else None
        search = designs.get(t.search_design_id) if t.search_design_id is not None else None
        p = task_progress(t, d, stats, budget, fallback, search)
        progress.append(p)
        key = t.design_id if t.design_id is not None else -t.id
        if key in seen:
            continue  # a design shared by two tasks counts once
        seen.add(key)
        if p["eta_s"] is None or remaining_s is None:
            remaining_s = None
        else:
            remaining_s += p["eta_s"]
    unique = {p["design_id"]: p for p in progress if p["design_id"] is not None}
    done = sum(p["topologies_done"] for p in unique.values())
    total = sum(p["topologies_budget"] for p in unique.values())
    out = mission_summary(m)
    active = m.state in SEARCHING
    out.update(
        {
            "spec": m.spec,
            "progress": {
                "designs_total": len(unique),
                "designs_done": sum(p["status"] in FINISHED for p in unique.values()),
                "topologies_done": done,
                "topologies_budget": total,
                "eta_s": (remaining_s / max(parallelism, 1)) if (active and remaining_s is not None)
                else (None if active else 0.0),
                "designs": progress,
            },
        }
    )
    return out


def artifact_flags(session: Session, design_ids: list[int]) -> dict[int, tuple[bool, bool]]:
    """design id -> (has a mesh, has an image), without loading the bytes."""
    if not design_ids:
        return {}
    rows = session.execute(
        select(DesignRow.id, DesignRow.mesh_stl.is_not(None), DesignRow.image_png.is_not(None))
        .where(DesignRow.id.in_(design_ids))
    ).all()
    return {i: (bool(m), bool(p)) for i, m, p in rows}


def design_summary(d: DesignRow, flags: dict[int, tuple[bool, bool]] | None = None) -> dict[str, Any]:
    has_mesh, has_image = (flags or {}).get(d.id, (False, False))
    return {
        "id": d.id,
        "status": d.status,
        "stage": d.stage,
        "base_id": d.base_id,  # a refine row's search
        "mass_limit_kg": d.mass_limit_kg,
        "depth_m": d.depth_m,
        "survey_rate_m2s": d.survey_rate_m2s,
        "mass_kg": d.mass_kg,
        "topology_hash": d.topology_hash,
        "explanation": d.explanation,
        "topologies_done": d.topologies_done,
        "topologies_budget": d.budget,
        "best_rate_m2s": d.best_rate_m2s,
        "error": d.error,
        "candidate": d.candidate,
        "has_mesh": has_mesh,
        "has_image": has_image,
        "links": {
            "self": f"/v1/designs/{d.id}",
            "mesh": f"/v1/designs/{d.id}/mesh?format=stl",
            "image": f"/v1/designs/{d.id}/image",
        },
    }


def design_detail(session: Session, d: DesignRow) -> dict[str, Any]:
    out = design_summary(d, artifact_flags(session, [d.id]))
    evals = session.scalars(
        select(EvaluationRow).where(EvaluationRow.design_id == d.id).order_by(EvaluationRow.index)
    )
    out.update(
        {
            "graph": d.graph,
            "theta": d.theta,
            "metrics": d.metrics,
            "design": d.design_json,
            "key_inputs": d.key_inputs,
            "submissions": d.submissions,
            "started_at": _iso(d.started_at),
            "finished_at": _iso(d.finished_at),
            "evaluations": [
                {
                    "index": e.index,
                    "topology_hash": e.topology_hash,
                    "explanation": e.explanation,
                    "feasible": e.feasible,
                    "survey_rate_m2s": e.survey_rate_m2s,
                    "iterations": e.iterations,
                    "nlopt_code": e.nlopt_code,
                    "wall_s": e.wall_s,
                    "reason": e.reason,
                    "best_so_far_m2s": e.best_so_far_m2s,
                }
                for e in evals
            ],
        }
    )
    return out


def mission_designs(session: Session, m: MissionRow) -> list[dict[str, Any]]:
    flags = artifact_flags(session, [t.design_id for t in m.tasks if t.design_id is not None])
    out = []
    for t in m.tasks:
        row = {
            "task_id": t.id,
            "kind": t.kind,
            "vehicle_count": t.vehicle_count,
            "cached": t.cached,
            "design": design_summary(t.design, flags) if t.design is not None else None,
        }
        out.append(row)
    return out


SORTABLE = {
    "id": DesignRow.id,
    "mass_limit_kg": DesignRow.mass_limit_kg,
    "depth_m": DesignRow.depth_m,
    "survey_rate_m2s": DesignRow.survey_rate_m2s,
    "mass_kg": DesignRow.mass_kg,
}


def query_designs(
    session: Session,
    *,
    mass_min: float | None = None,
    mass_max: float | None = None,
    depth_min: float | None = None,
    depth_max: float | None = None,
    rate_min: float | None = None,
    rate_max: float | None = None,
    status: str | None = DesignStatus.succeeded,
    sort: str = "id",
    offset: int = 0,
    limit: int = 50,
) -> tuple[list[dict[str, Any]], int]:
    """The design library filtered by mass limit, depth rating and survey-rate ranges."""
    query = select(DesignRow)
    if status is not None:
        query = query.where(DesignRow.status == status)
    for column, lo, hi in (
        (DesignRow.mass_limit_kg, mass_min, mass_max),
        (DesignRow.depth_m, depth_min, depth_max),
        (DesignRow.survey_rate_m2s, rate_min, rate_max),
    ):
        if lo is not None:
            query = query.where(column >= lo)
        if hi is not None:
            query = query.where(column <= hi)
    total = session.scalar(select(func.count()).select_from(query.subquery())) or 0
    descending = sort.startswith("-")
    column = SORTABLE[sort.lstrip("-")]
    order = (column.desc(), DesignRow.id.desc()) if descending else (column.asc(), DesignRow.id.asc())
    rows = list(session.scalars(query.order_by(*order).offset(offset).limit(limit)))
    flags = artifact_flags(session, [d.id for d in rows])
    return [design_summary(d, flags) for d in rows], int(total)


def get_design(session: Session, design_id: int) -> DesignRow | None:
    return session.get(DesignRow, design_id)


def fleet_detail(f: FleetRow) -> dict[str, Any]:
    return _columns(f, ("mission_id", "mission_time_s", "mission_time_days", "counts", "sorties", "schedule",
                        "candidates", "homogeneous", "excluded", "solution", "solver_s", "created_at"))
