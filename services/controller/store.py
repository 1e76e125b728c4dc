"""Every write of a design's results: the worker messages, a design's end, the floors and
the mission's event log. Each function runs inside the caller's write transaction."""
from __future__ import annotations

import logging

from sqlalchemy import func, select
from sqlalchemy.orm import Session, defer

from core.design.dominance import Cell, best_floor, inherited
from core.design.records import DesignRecord
from core.states import ACTIVE, MISSION_TRANSITIONS, REUSABLE, TERMINAL, DesignStatus, MissionState
from workers.messages import ArtifactsMessage, EndMessage, LeadersMessage, ResultMessage, TopologyMessage, WorkerMessage

from ..db.tables import DESIGN_RECORDS, DesignRow, DesignTaskRow, EvaluationRow, MissionEventRow, MissionRow, utcnow
from .text import one_line

log = logging.getLogger("auvfleet.controller")


_WRITTEN_NOT_READ = tuple(defer(c) for c in DESIGN_RECORDS)


def apply_messages(s: Session, design_id: int, messages: list[WorkerMessage]) -> None:
    """Store messages of design `design_id`'s task, in order, in one transaction (an
    EndMessage is its stream's end: `finish_design`)."""
    d = s.get(DesignRow, design_id, options=_WRITTEN_NOT_READ)
    for message in messages:
        apply_message(s, d, message)


def apply_message(s: Session, d: DesignRow, message: WorkerMessage) -> None:
    """Store one message of design row `d`'s task."""
    design_id = d.id
    match message:
        case TopologyMessage(record=rec):
            exists = s.scalar(select(func.count(EvaluationRow.id)).where(
                EvaluationRow.design_id == design_id, EvaluationRow.index == rec.index))
            if not exists:  # a retried task streams its topologies again: each is stored once
                # the best sortie rate so far is the running max over feasible topologies (monotone);
                # the search keeps the design of the best eq. (14) objective (r_survey: best_survey)
                d.best_sortie_rate_m2s = _max(d.best_sortie_rate_m2s, rec.sortie_rate_m2s if rec.feasible else None)
                s.add(EvaluationRow.of(design_id, rec, d.best_sortie_rate_m2s))
                s.flush()
            d.topologies_done = s.scalar(
                select(func.count(EvaluationRow.id)).where(EvaluationRow.design_id == design_id))
            d.budget = rec.budget or d.budget
            if rec.best_survey_rate_m2s is not None:
                d.best_survey_rate_m2s = rec.best_survey_rate_m2s
            d.worker_pid, d.worker_node = message.pid, message.node
            if rec.design is not None:
                store_best(d, rec.design)
        case LeadersMessage(designs=designs):
            d.leaders = [x.model_dump(mode="json") for x in designs]
        case ResultMessage(design=design):
            store_best(d, design)
        case ArtifactsMessage():
            d.mesh_stl, d.mesh_glb, d.image_png = message.stl, message.glb, message.png
            if message.error:
                d.error = f"artifacts: {message.error}"
        case EndMessage():
            raise ValueError("an EndMessage ends a stream: it is not stored as a message")


def finish_design(s: Session, design_id: int, status: str, error: str | None) -> None:
    """A design's end (its status and error), in the log of every mission that needs it."""
    d = s.get(DesignRow, design_id)
    if d is None:
        return
    if status == DesignStatus.succeeded and d.design_json is None:
        status, error = DesignStatus.failed, "the search reported success without a design"
    d.status, d.finished_at = status, utcnow()
    if d.stage == "refine" and status in (DesignStatus.succeeded, DesignStatus.infeasible):
        d.budget = d.topologies_done  # its budget was a bound: the starts and neighbours it pruned are not work
    if status != DesignStatus.succeeded or error:
        d.error = error if status != DesignStatus.succeeded else (d.error or error)
    design_event(s, d)


def store_best(d: DesignRow, design: DesignRecord) -> None:
    """A design row's result: the record as JSON, and its fields the API lists and queries."""
    data = design.model_dump(mode="json")
    d.design_json = data
    d.graph = design.graph()
    d.theta, d.metrics, d.candidate = data["theta"], data["metrics"], data["candidate"]
    d.topology_hash = design.topology_hash
    d.explanation = design.explanation
    d.sortie_rate_m2s = design.candidate.sortie_rate_m2s
    d.survey_rate_m2s = design.candidate.survey_rate_m2s
    d.mass_kg = design.candidate.mass_kg
    d.physics = (design.physics or {}).get("name", d.physics)


def apply_floors(m: MissionRow) -> None:
    """The floors (core.design.dominance.best_floor): each refine row that a cell it
    dominates beats takes that cell's refined design as it is, with its artifacts. A row
    whose search failed stays failed. Idempotent, and independent of the order."""
    rows: dict[Cell, DesignRow] = {}
    for t in m.tasks:
        if t.search_design is not None and t.design is not None:
            rows.setdefault(Cell(t.mass_limit_kg, t.depth_m), t.design)
    for cell in sorted(rows):
        d = rows[cell]
        if d.status not in REUSABLE:
            continue
        below = [(c, DesignRecord.model_validate(r.design_json)) for c, r in rows.items()
                 if cell.dominates(c) and r.status == DesignStatus.succeeded and r.design_json]
        ok = d.status == DesignStatus.succeeded and d.design_json
        own = DesignRecord.model_validate(d.design_json) if ok else None
        pick = best_floor(cell, own, below)
        if pick is None:
            continue
        donor = rows[pick[0]]
        store_best(d, inherited(pick[1], pick[0]))
        d.mesh_stl, d.mesh_glb, d.image_png = donor.mesh_stl, donor.mesh_glb, donor.image_png
        d.best_survey_rate_m2s = donor.survey_rate_m2s
        d.best_sortie_rate_m2s = _max(d.best_sortie_rate_m2s, donor.sortie_rate_m2s)
        d.status, d.error = DesignStatus.succeeded, None


def interrupted(s: Session, design_ids: list[int]) -> None:
    """Designs a shutdown stopped: pending again (the next start resubmits them)."""
    missions: set[int] = set()
    for d in s.scalars(select(DesignRow).where(DesignRow.id.in_(design_ids))).all():
        if d.status in (DesignStatus.running, DesignStatus.cancelled):
            d.status, d.error, d.finished_at = DesignStatus.pending, None, None
            missions |= {t.mission_id for t in s.scalars(select(DesignTaskRow).where(
                (DesignTaskRow.design_id == d.id) | (DesignTaskRow.search_design_id == d.id))).all()}
    for m in s.scalars(select(MissionRow).where(MissionRow.id.in_(missions), MissionRow.state.in_(ACTIVE))):
        event(s, m.id, "the server stopped: its running design searches will resume when it starts again",
              None, "warning")


def move(s: Session, m: MissionRow, to: MissionState, message: str, stage: str | None = None,
         level: str = "info") -> None:
    """Mission `m` goes to state `to` (one of MISSION_TRANSITIONS[m.state]), logged in the same
    transaction."""
    if to not in MISSION_TRANSITIONS[MissionState(m.state)]:
        raise AssertionError(f"mission {m.id}: no transition {m.state} → {to}")
    m.state = to
    if to in TERMINAL:
        m.finished_at = utcnow()
    event(s, m.id, message, stage, level)


def event(s: Session, mission_id: int, message: str, stage: str | None = None, level: str = "info") -> None:
    """A line of the mission's event log (in the same transaction as the change it reports),
    and of the server's log."""
    message = one_line(message, 1000)
    s.add(MissionEventRow(mission_id=mission_id, message=message, stage=stage, level=level))
    log.log(logging.getLevelName(level.upper()), "mission %s: %s", mission_id, message)


def design_event(s: Session, d: DesignRow) -> None:
    """The end of design `d`, in the log of every active mission that needs it."""
    missions = s.scalars(
        select(DesignTaskRow.mission_id)
        .join(MissionRow, MissionRow.id == DesignTaskRow.mission_id)
        .where((DesignTaskRow.design_id == d.id) | (DesignTaskRow.search_design_id == d.id),
               MissionRow.state.in_(ACTIVE)).distinct().order_by(DesignTaskRow.mission_id)
    ).all()
    what = f"{d.mass_limit_kg:g} kg / {d.depth_m:g} m {d.stage} (design {d.id})"
    if d.status == DesignStatus.succeeded:
        text = (f"{what} succeeded after {d.topologies_done} topologies: sortie rate "
                f"{_g(d.sortie_rate_m2s)} m²/s, {_g(d.mass_kg)} kg, {d.explanation}")
        level = "info"
    else:
        # an infeasible cell is an answer (info); a cancelled design a warning; a failed one an error
        text = f"{what} {d.status}" + (f": {d.error}" if d.error else "")
        level = {DesignStatus.infeasible: "info", DesignStatus.cancelled: "warning"}.get(d.status, "error")
    for mission_id in missions:  # once per mission, even when two of its tasks share the design
        event(s, mission_id, text, d.stage, level)


def _g(x: float | None) -> str:
    return "?" if x is None else f"{x:.4g}"


def _max(a: float | None, b: float | None) -> float | None:
    """max of two optional numbers (None is absent)."""
    return a if b is None else (b if a is None else max(a, b))
