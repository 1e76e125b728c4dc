"""SQLAlchemy 2 models of the batch service (Alembic owns the schema: migrations/).

A *design* row is one design search, shared by every mission that needs the same
inputs: its `cache_key` hashes everything that determines the result
(services/design_key.py). A *design task* is a mission's need for a design at one
(kind, mass limit, depth); it points at the design row that satisfies it.
"""
from __future__ import annotations

from datetime import UTC, datetime
from typing import TYPE_CHECKING, Any

from sqlalchemy import (
    JSON,
    Boolean,
    DateTime,
    Float,
    ForeignKey,
    Integer,
    LargeBinary,
    MetaData,
    String,
    Text,
    UniqueConstraint,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship

from core.states import DesignStatus, MissionState

if TYPE_CHECKING:
    from core.design.records import TopologyRecord

# The columns of topology_evaluations that are a TopologyRecord's fields, by the same names.
EVALUATION_FIELDS = ("index", "topology_hash", "explanation", "feasible", "sortie_rate_m2s", "survey_rate_m2s",
                     "objective", "max_violation", "iterations", "nlopt_code", "wall_s", "reason",
                     "best_survey_rate_m2s")

# Deterministic constraint names, so that batch migrations on SQLite can refer to them.
NAMING = {
    "ix": "ix_%(table_name)s_%(column_0_N_name)s",
    "uq": "uq_%(table_name)s_%(column_0_N_name)s",
    "ck": "ck_%(table_name)s_%(constraint_name)s",
    "fk": "fk_%(table_name)s_%(column_0_name)s_%(referred_table_name)s",
    "pk": "pk_%(table_name)s",
}


def utcnow() -> datetime:
    return datetime.now(UTC).replace(tzinfo=None)


class Base(DeclarativeBase):
    metadata = MetaData(naming_convention=NAMING)


class MissionRow(Base):
    __tablename__ = "missions"

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    name: Mapped[str] = mapped_column(String(200))
    spec: Mapped[dict[str, Any]] = mapped_column(JSON)
    spec_hash: Mapped[str] = mapped_column(String(64), index=True)
    idempotency_key: Mapped[str | None] = mapped_column(String(200), unique=True)
    state: Mapped[str] = mapped_column(String(20), index=True, default=MissionState.queued)
    reason: Mapped[str | None] = mapped_column(Text)
    created_at: Mapped[datetime] = mapped_column(DateTime, default=utcnow)
    updated_at: Mapped[datetime] = mapped_column(DateTime, default=utcnow, onupdate=utcnow)
    started_at: Mapped[datetime | None] = mapped_column(DateTime)
    finished_at: Mapped[datetime | None] = mapped_column(DateTime)
    # Who submitted it over the API (client address or token identity), for the
    # per-client limit on active missions; None for in-process runs (`auvfleet run`).
    client: Mapped[str | None] = mapped_column(String(200), index=True)

    tasks: Mapped[list[DesignTaskRow]] = relationship(
        back_populates="mission", cascade="all, delete-orphan", order_by="DesignTaskRow.id"
    )
    fleet: Mapped[FleetRow | None] = relationship(back_populates="mission", cascade="all, delete-orphan")


class DesignRow(Base):
    __tablename__ = "designs"

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    cache_key: Mapped[str] = mapped_column(String(64), unique=True)
    mass_limit_kg: Mapped[float] = mapped_column(Float, index=True)
    depth_m: Mapped[float] = mapped_column(Float, index=True)
    key_inputs: Mapped[dict[str, Any]] = mapped_column(JSON)  # what the cache key hashes
    # "search": a cell's topology search; "refine": its monotone-library step (warm starts from
    # the cells it dominates and their designs as floors, core.design.dominance) on `base`.
    stage: Mapped[str] = mapped_column(String(10), index=True, default="search", server_default="search")
    base_id: Mapped[int | None] = mapped_column(ForeignKey("designs.id"))
    # A search's best K designs (design JSON, best first): the refine stage's warm starts.
    leaders: Mapped[list[Any] | None] = mapped_column(JSON)
    base: Mapped[DesignRow | None] = relationship(remote_side=[id], foreign_keys=[base_id])
    status: Mapped[str] = mapped_column(String(20), index=True, default=DesignStatus.pending)
    error: Mapped[str | None] = mapped_column(Text)
    budget: Mapped[int] = mapped_column(Integer, default=0)
    topologies_done: Mapped[int] = mapped_column(Integer, default=0)
    # Of the search (or refine step) so far: the highest sortie rate of its feasible topologies
    # (monotone), and r_survey of the design it keeps (by eq. 14's objective) so far.
    best_sortie_rate_m2s: Mapped[float | None] = mapped_column(Float)
    best_survey_rate_m2s: Mapped[float | None] = mapped_column(Float)
    physics: Mapped[str | None] = mapped_column(String(40), index=True)  # the preset's name
    submissions: Mapped[int] = mapped_column(Integer, default=0)  # Ray tasks submitted for it
    worker_pid: Mapped[int | None] = mapped_column(Integer)
    worker_node: Mapped[str | None] = mapped_column(String(100))

    # The result (status succeeded): the best design found.
    topology_hash: Mapped[str | None] = mapped_column(String(64))
    explanation: Mapped[str | None] = mapped_column(Text)
    sortie_rate_m2s: Mapped[float | None] = mapped_column(Float, index=True)  # a_sortie/t_sortie, eq. (14)
    survey_rate_m2s: Mapped[float | None] = mapped_column(Float, index=True)  # r_survey (the fleet solver's rate)
    mass_kg: Mapped[float | None] = mapped_column(Float, index=True)  # the vehicle's mass
    graph: Mapped[dict[str, Any] | None] = mapped_column(JSON)
    theta: Mapped[dict[str, Any] | None] = mapped_column(JSON)
    metrics: Mapped[dict[str, Any] | None] = mapped_column(JSON)
    candidate: Mapped[dict[str, Any] | None] = mapped_column(JSON)
    design_json: Mapped[dict[str, Any] | None] = mapped_column(JSON)
    # Loaded only when asked for (the controller polls design rows often).
    mesh_stl: Mapped[bytes | None] = mapped_column(LargeBinary, deferred=True)
    mesh_glb: Mapped[bytes | None] = mapped_column(LargeBinary, deferred=True)
    image_png: Mapped[bytes | None] = mapped_column(LargeBinary, deferred=True)

    created_at: Mapped[datetime] = mapped_column(DateTime, default=utcnow)
    started_at: Mapped[datetime | None] = mapped_column(DateTime)
    finished_at: Mapped[datetime | None] = mapped_column(DateTime)

    evaluations: Mapped[list[EvaluationRow]] = relationship(
        back_populates="design", cascade="all, delete-orphan", order_by="EvaluationRow.index"
    )


# A design row's JSON records: what a status read (the controller's step, a stored message)
# leaves unloaded, `defer(...)` (decoding them for every row on every step was most of its CPU).
DESIGN_RECORDS = (DesignRow.leaders, DesignRow.graph, DesignRow.theta, DesignRow.metrics, DesignRow.candidate,
                  DesignRow.design_json)


class DesignTaskRow(Base):
    __tablename__ = "design_tasks"
    __table_args__ = (UniqueConstraint("mission_id", "kind", "mass_limit_kg", "depth_m"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    mission_id: Mapped[int] = mapped_column(ForeignKey("missions.id", ondelete="CASCADE"), index=True)
    # The cell's library design: its refine-stage row, or (no refine stage) the search itself.
    design_id: Mapped[int | None] = mapped_column(ForeignKey("designs.id"), index=True)
    # The search the refine stage starts from (None when the mission has no refine stage).
    search_design_id: Mapped[int | None] = mapped_column(ForeignKey("designs.id"), index=True)
    kind: Mapped[str] = mapped_column(String(20))  # library | homogeneous
    mass_limit_kg: Mapped[float] = mapped_column(Float)
    depth_m: Mapped[float] = mapped_column(Float)
    vehicle_count: Mapped[int | None] = mapped_column(Integer)  # N of the homogeneous baseline
    cached: Mapped[bool] = mapped_column(Boolean, default=False)  # reused a stored design

    mission: Mapped[MissionRow] = relationship(back_populates="tasks")
    design: Mapped[DesignRow | None] = relationship(foreign_keys=[design_id])
    search_design: Mapped[DesignRow | None] = relationship(foreign_keys=[search_design_id])

    @property
    def designs(self) -> list[DesignRow]:
        """Every design row the task needs: its search, then (if any) its refine stage."""
        return [d for d in (self.search_design, self.design) if d is not None]


class EvaluationRow(Base):
    __tablename__ = "topology_evaluations"
    __table_args__ = (UniqueConstraint("design_id", "index"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    design_id: Mapped[int] = mapped_column(ForeignKey("designs.id", ondelete="CASCADE"), index=True)
    index: Mapped[int] = mapped_column(Integer)
    topology_hash: Mapped[str] = mapped_column(String(64))
    explanation: Mapped[str] = mapped_column(Text)
    feasible: Mapped[bool] = mapped_column(Boolean)
    sortie_rate_m2s: Mapped[float | None] = mapped_column(Float)
    survey_rate_m2s: Mapped[float | None] = mapped_column(Float)
    # eq. (14) at SLSQP's result, m²/s: −sortie rate + λ exp(−t_survey/τ) (lower is better)
    objective: Mapped[float | None] = mapped_column(Float)
    max_violation: Mapped[float | None] = mapped_column(Float)
    iterations: Mapped[int] = mapped_column(Integer, default=0)
    nlopt_code: Mapped[int | None] = mapped_column(Integer)
    wall_s: Mapped[float] = mapped_column(Float, default=0.0)
    reason: Mapped[str | None] = mapped_column(Text)
    best_sortie_rate_m2s: Mapped[float | None] = mapped_column(Float)  # running max over feasible rows
    best_survey_rate_m2s: Mapped[float | None] = mapped_column(Float)  # r_survey of the design kept so far
    new_best: Mapped[bool] = mapped_column(Boolean, default=False)
    created_at: Mapped[datetime] = mapped_column(DateTime, default=utcnow)

    design: Mapped[DesignRow] = relationship(back_populates="evaluations")

    @classmethod
    def of(cls, design_id: int, record: TopologyRecord, best_sortie_rate_m2s: float | None) -> EvaluationRow:
        """The row of a topology record: its columns are the record's fields of the same names
        (core.design.records.TopologyRecord); the running best sortie rate is the design row's."""
        fields = {k: getattr(record, k) for k in EVALUATION_FIELDS}
        if not record.feasible:
            fields["sortie_rate_m2s"] = None
        return cls(design_id=design_id, **fields, best_sortie_rate_m2s=best_sortie_rate_m2s,
                   new_best=record.design is not None)


class MissionEventRow(Base):
    """A line of a mission's event log (GET /v1/missions/{id}/events): its start, stage
    changes, each design's end, the fleet and the mission's end."""

    __tablename__ = "mission_events"

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    mission_id: Mapped[int] = mapped_column(ForeignKey("missions.id", ondelete="CASCADE"), index=True)
    at: Mapped[datetime] = mapped_column(DateTime, default=utcnow)
    level: Mapped[str] = mapped_column(String(10), default="info")  # info | warning | error
    stage: Mapped[str | None] = mapped_column(String(20))  # search | refine | fleet, or None
    message: Mapped[str] = mapped_column(Text)


class FleetRow(Base):
    __tablename__ = "fleets"

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    mission_id: Mapped[int] = mapped_column(
        ForeignKey("missions.id", ondelete="CASCADE"), unique=True
    )
    mission_time_s: Mapped[float] = mapped_column(Float)
    mission_time_days: Mapped[float] = mapped_column(Float)
    counts: Mapped[dict[str, Any]] = mapped_column(JSON)  # design id -> vehicles
    sorties: Mapped[dict[str, Any]] = mapped_column(JSON)  # design id -> sorties per vehicle
    schedule: Mapped[list[Any]] = mapped_column(JSON)
    solution: Mapped[dict[str, Any]] = mapped_column(JSON)  # the full FleetSolution
    candidates: Mapped[list[Any]] = mapped_column(JSON)  # the candidate records it was solved on
    homogeneous: Mapped[list[Any]] = mapped_column(JSON)  # Table II rows
    excluded: Mapped[list[Any]] = mapped_column(JSON)  # designs left out, with reasons
    solver_s: Mapped[float] = mapped_column(Float, default=0.0)
    created_at: Mapped[datetime] = mapped_column(DateTime, default=utcnow)

    mission: Mapped[MissionRow] = relationship(back_populates="fleet")


class SessionRow(Base):
    """A browser sign-in (/login): the cookie holds a random secret, this row its sha256.
    Valid until `expires_at`; logout sets `revoked_at`."""

    __tablename__ = "sessions"

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    token_hash: Mapped[str] = mapped_column(String(64), unique=True)
    client: Mapped[str | None] = mapped_column(String(200))
    created_at: Mapped[datetime] = mapped_column(DateTime, default=utcnow)
    expires_at: Mapped[datetime] = mapped_column(DateTime, index=True)
    revoked_at: Mapped[datetime | None] = mapped_column(DateTime)
