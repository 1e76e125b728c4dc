"""The mission controller: the state machine (core.states.MISSION_TRANSITIONS), its step,
and the dispatch of design tasks to Ray (docs/service.md §Behaviour).

One `step` is a pass over the active missions, in one thread:

1. plan the queued missions (planner; queued → running, or failed alone);
2. advance each active mission by its state (`_ADVANCE`) and store ends a failed write
   could not store;
3. dispatch: mark up to `capacity` design rows running and submit their Ray tasks (a refine
   row once its cell's and every comparable cell's searches are finished);
4. read the streams (streams.StreamReader: `ray.wait` over the task generators) and store
   each design's end;
5. solve the fleets of the missions in solving_fleet (fleet_job).

State lives in the database; the only state in memory is the open streams and the ends
not yet written. Shutdown (`stop`) cancels the streams and leaves their designs pending,
so the next start resumes them. Resume (`start`): designs left running by a previous
process are pending again, missions left cancelling are cancelled, solving_fleet ones
are solved again.
"""
from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from typing import Any

from sqlalchemy import func, select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session, defer, selectinload

from core.mission.spec import Mission as MissionSpec
from core.mission.spec import mission_from_dict
from core.states import ACTIVE, FINISHED, TERMINAL, WORKING, DesignStatus, MissionState
from workers.messages import WorkerMessage

from ..db.engine import Database
from ..db.tables import DESIGN_RECORDS, DesignRow, DesignTaskRow, MissionRow
from ..errors import ConflictError, NotFoundError, StorageError, TooManyActiveMissionsError
from ..ray_runtime import ensure_ray, ray_status
from ..settings import Settings
from . import dispatch, fleet_job, growth, planner, store
from .storage import DATABASE_DOWN, DB_WRITE_ATTEMPTS, Storage
from .store import move
from .streams import StreamReader
from .text import one_line, short_reason, spec_hash

log = logging.getLogger("auvfleet.controller")

FAILING_AFTER_STEPS = 3  # /healthz reports the controller degraded after this many failed steps in a row
RUN_GIVES_UP_AFTER_STEPS = 5  # `auvfleet run` stops after this many failed steps in a row
# A step reads the tasks' design rows for their statuses; their JSON records load where used.
STATUS_ONLY = tuple(selectinload(MissionRow.tasks).selectinload(rel).options(*(defer(c) for c in DESIGN_RECORDS))
                    for rel in (DesignTaskRow.design, DesignTaskRow.search_design))
READ_SLICE_S = 0.05  # the loop waits on the streams in slices this long, to see `_wake` between


class Controller:
    """Owns all writes. Thread-safe: one lock serialises every write transaction."""

    def __init__(self, db: Database, settings: Settings, *, task: Any = None,
                 solver: fleet_job.Solver | None = None, refine_task: Any = None):
        self.db = db
        self.settings = settings
        if task is None or refine_task is None:
            from workers.tasks import design_refine, design_search

            task, refine_task = task or design_search, refine_task or design_refine
        self._task, self._refine_task = task, refine_task
        self._solve_fn = solver or fleet_job.solve_mission_fleet
        self.storage = Storage(db, settings.db_busy_timeout_ms)
        self._lock = self.storage.lock
        self.streams = StreamReader(settings.cancel_grace_s)
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.parallelism = 1
        self.last_error: str | None = None  # of the last step, None once a step succeeds
        self.consecutive_failures = 0  # failed steps in a row
        # Final design states a failed write could not store: written by the next step.
        self._unwritten: dict[int, tuple[str, str | None]] = {}

    @property
    def capacity(self) -> int:
        """How many design tasks may be submitted to Ray at once (CPUs + queue)."""
        return self.parallelism + self.settings.dispatch_queue

    @property
    def open_streams(self) -> int:
        return len(self.streams)

    @property
    def failing(self) -> bool:
        """The controller failed its last FAILING_AFTER_STEPS steps (reported by /healthz)."""
        return self.consecutive_failures >= FAILING_AFTER_STEPS

    @property
    def alive(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def storage_problem(self) -> str | None:
        return self.storage.problem()

    def _write(self, fn: Callable[[Session], Any], attempts: int = DB_WRITE_ATTEMPTS) -> Any:
        return self.storage.write(fn, attempts)

    # ---- lifecycle ---------------------------------------------------------
    def start(self, background: bool = True) -> None:
        ensure_ray(self.settings)
        self.parallelism = max(1, ray_status().get("cpus", 1))
        self.resume()
        if background:
            self._thread = threading.Thread(target=self._loop, name="auvfleet-controller", daemon=True)
            self._thread.start()

    def stop(self, timeout: float = 10.0) -> None:
        """Stop the loop, then the design tasks: each is cancelled in Ray and left `pending`,
        with what it stored so far, so the next start resumes it (its mission's log says so)."""
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None
        stopped = list(self.streams.streams)
        self.streams.cancel_all()
        deadline = time.monotonic() + timeout
        while len(self.streams) and time.monotonic() < deadline:
            self.streams.read(READ_SLICE_S, lambda design_id, message: None)
        if stopped:
            try:
                self._write(lambda s: store.interrupted(s, stopped), attempts=1)
            except Exception as exc:
                log.error("could not mark the interrupted designs for resume: %s", short_reason(exc))

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                self.step()
            except Exception:
                log.exception("controller step failed (%d in a row)", self.consecutive_failures)
            self._wait()

    def _wait(self) -> None:
        """Until a message arrives, `_wake` is set or poll_interval_s has passed."""
        deadline = time.monotonic() + self.settings.poll_interval_s
        while not self._wake.is_set() and time.monotonic() < deadline:
            if len(self.streams):
                if self._read(min(READ_SLICE_S, max(0.0, deadline - time.monotonic()))):
                    break
            else:
                self._wake.wait(max(0.0, deadline - time.monotonic()))
        self._wake.clear()

    def run_until_done(self, mission_id: int, on_progress: Callable[[], None] | None = None,
                       timeout_s: float | None = None) -> str:
        """Drive one mission in this thread (`auvfleet run`); returns its final state."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while True:
            try:
                self.step()
            except DATABASE_DOWN as exc:
                # a database that stays unwritable ends the run (its state is consistent: a
                # later run resumes the mission) rather than leaving it waiting for ever
                if self.consecutive_failures >= RUN_GIVES_UP_AFTER_STEPS or isinstance(exc, StorageError):
                    raise StorageError(f"the database cannot be written: {short_reason(exc)}") from None
            if on_progress is not None:
                on_progress()
            state = self.mission_state(mission_id)
            if state in TERMINAL:
                return state
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError(f"mission {mission_id} still {state} after {timeout_s} s")
            self._wait()

    # ---- API entry points ----------------------------------------------------
    def submit(self, spec: dict[str, Any] | MissionSpec, idempotency_key: str | None = None,
               client: str | None = None) -> tuple[int, bool]:
        """Store a mission (queued). Returns (id, created); the same key returns the same mission.

        With `client` (an API caller), a client that already has
        `settings.max_active_missions_per_client` active missions gets TooManyActiveMissionsError.
        """
        mission = spec if isinstance(spec, MissionSpec) else mission_from_dict(spec)
        data = mission.model_dump(mode="json")
        digest = spec_hash(data)
        self.storage.check()
        with self._lock, self.db.write_session.begin() as s:
            if idempotency_key is not None:
                existing = s.scalars(select(MissionRow).where(MissionRow.idempotency_key == idempotency_key)).first()
                if existing is not None:
                    if existing.spec_hash != digest:
                        raise ConflictError(f"Idempotency-Key {idempotency_key!r} was used for mission "
                                            f"{existing.id} with a different spec")
                    return existing.id, False
            if client is not None:
                limit = self.settings.max_active_missions_per_client
                active = s.scalar(select(func.count()).select_from(MissionRow).where(
                    MissionRow.client == client, MissionRow.state.in_(ACTIVE)))
                if active >= limit:
                    raise TooManyActiveMissionsError(limit, active)
            row = MissionRow(name=mission.name, spec=data, spec_hash=digest, idempotency_key=idempotency_key,
                             state=MissionState.queued, client=client)
            s.add(row)
            try:
                s.flush()
            except IntegrityError:
                raise ConflictError(f"Idempotency-Key {idempotency_key!r} is being used concurrently") from None
            mission_id = row.id
        self._wake.set()
        return mission_id, True

    def unfinished_mission(self, spec: dict[str, Any] | MissionSpec) -> int | None:
        """The oldest active mission with this spec (`auvfleet run` resumes it), or None."""
        mission = spec if isinstance(spec, MissionSpec) else mission_from_dict(spec)
        digest = spec_hash(mission.model_dump(mode="json"))
        with self.db.read_session() as s:
            return s.scalars(select(MissionRow.id).where(
                MissionRow.spec_hash == digest, MissionRow.state.in_(ACTIVE)).order_by(MissionRow.id)).first()

    def cancel(self, mission_id: int) -> str:
        """Request cancellation; returns the new state. Finished missions: ConflictError."""
        self.storage.check()
        with self._lock, self.db.write_session.begin() as s:
            m = s.get(MissionRow, mission_id)
            if m is None:
                raise NotFoundError("mission", mission_id)
            if m.state in TERMINAL:
                raise ConflictError(f"mission {mission_id} is already {m.state}")
            if m.state == MissionState.queued:
                m.reason = "cancelled before it started"
                move(s, m, MissionState.cancelled, "cancelled before it started")
            elif m.state != MissionState.cancelling:
                move(s, m, MissionState.cancelling, "cancel requested")
            state = m.state
        self._wake.set()
        return state

    def mission_state(self, mission_id: int) -> str:
        with self.db.read_session() as s:
            m = s.get(MissionRow, mission_id)
            if m is None:
                raise NotFoundError("mission", mission_id)
            return m.state

    def resume(self) -> None:
        """Recover after a restart: nothing of a previous process is still streaming here."""
        with self._lock, self.db.write_session.begin() as s:
            for d in s.scalars(select(DesignRow).where(DesignRow.status == DesignStatus.running,
                                                       DesignRow.id.not_in(list(self.streams.streams)))).all():
                d.status = DesignStatus.pending  # the running missions that need it resubmit it
            for m in s.scalars(select(MissionRow).where(MissionRow.state == MissionState.cancelling)).all():
                move(s, m, MissionState.cancelled, "cancelled (finished after a restart)")
            dispatch.cancel_unneeded(s, self.streams)

    # ---- the step --------------------------------------------------------------
    def step(self) -> None:
        """One pass over the active missions (called by the loop, or by `run_until_done`).

        Counts failed steps in a row (`consecutive_failures`, `failing`) for /healthz."""
        try:
            self._step()
        except Exception as exc:
            self.consecutive_failures += 1
            self.last_error = short_reason(exc)
            raise
        self.consecutive_failures, self.last_error = 0, None

    def _step(self) -> None:
        if (fault := self.storage.fault) is not None:
            for design_id, st in self.streams.streams.items():  # free the workers: nothing can be stored
                if st.cancel_requested_at is None:
                    self.streams.cancel(design_id)
            raise StorageError(fault)
        if not self.settings.paused:
            self._plan_queued()
        self._grow_libraries()
        to_solve: list[int] = []
        with self._lock:
            with self.db.write_session.begin() as s:
                unwritten = dict(self._unwritten)
                for design_id, (status, error) in unwritten.items():
                    store.finish_design(s, design_id, status, error)
                missions = s.scalars(select(MissionRow).where(
                    MissionRow.state.in_(ACTIVE - {MissionState.queued})).order_by(MissionRow.id)
                    .options(*STATUS_ONLY)).all()
                for m in missions:
                    self._ADVANCE[MissionState(m.state)](self, s, m, to_solve)
                to_submit = dispatch.select([m for m in missions if m.state in WORKING],  # oldest first
                                            self.capacity - len(self.streams), self.streams)
            for design_id in unwritten:
                self._unwritten.pop(design_id, None)
            if unwritten:
                self.storage.write_error = None  # those ends are stored: the database takes writes again
            for design_id, mission_id, spec in to_submit:
                self._launch(design_id, mission_id, spec)
        self._read(0.0)
        for mission_id in to_solve:
            fleet_job.solve(self.db, self._lock, self._solve_fn, mission_id)

    # ---- queued → running (or failed) ----------------------------------------------
    def _plan_queued(self) -> None:
        """Plan each queued mission on its own; one that cannot be planned fails alone."""
        with self.db.read_session() as s:
            queued = s.execute(select(MissionRow.id, MissionRow.spec).where(
                MissionRow.state == MissionState.queued).order_by(MissionRow.id)).all()
        for mission_id, spec in queued:
            try:
                plan = self._compute_plan(mission_id, spec)
                for attempt in (1, 2):
                    try:
                        with self._lock, self.db.write_session.begin() as s:
                            planner.write_plan(s, plan)
                        break
                    except IntegrityError:
                        # The look-up and the insert share one BEGIN IMMEDIATE transaction, so no other
                        # writer can store the same cache key in between; if one did anyway (a writer
                        # without IMMEDIATE), the second attempt finds its row and shares it.
                        if attempt == 2:
                            raise
            except DATABASE_DOWN:
                raise  # locked, disk, schema, pool: the step fails, the mission stays queued
            except planner.PlanRejected as exc:
                self._fail_queued(mission_id, str(exc))
            except Exception as exc:
                self._fail_queued(mission_id, f"could not be planned: {short_reason(exc)}")

    def _compute_plan(self, mission_id: int, spec: dict[str, Any]) -> planner.Plan:
        return planner.compute_plan(mission_id, spec, self.settings.max_mission_designs,
                                    self.settings.homogeneous_counts)

    def _fail_queued(self, mission_id: int, reason: str) -> None:
        log.warning("mission %s cannot be planned: %s", mission_id, reason)
        with self._lock, self.db.write_session.begin() as s:
            m = s.get(MissionRow, mission_id)
            if m is not None and m.state == MissionState.queued:
                m.reason = reason
                move(s, m, MissionState.failed, f"failed: {reason}", None, "error")

    # ---- an adaptive library's new cells (running) ---------------------------------------
    def _grow_libraries(self) -> None:
        """Each running adaptive mission whose designs are all finished gets its next cell, or
        (its library complete) its floors and the move to solving_fleet (growth.py). The choice
        is computed outside the lock; the write checks that nothing changed meanwhile."""
        with self.db.read_session() as s:
            ready = [(m.id, len(m.tasks), MissionSpec.model_validate(m.spec), growth.own_designs(m))
                     for m in s.scalars(select(MissionRow).where(MissionRow.state == MissionState.running)
                                        .order_by(MissionRow.id))
                     if growth.is_adaptive(m.spec) and all(d.status in FINISHED for t in m.tasks for d in t.designs)]
        for mission_id, n_tasks, spec, own in ready:
            try:
                step, error = growth.decide(spec, own), None
            except Exception as exc:  # a bug or a bad record: this mission fails, the others go on
                log.exception("mission %s: the adaptive library could not choose its next cell", mission_id)
                step, error = None, short_reason(exc)
            with self._lock, self.db.write_session.begin() as s:
                m = s.get(MissionRow, mission_id)
                if m is None or m.state != MissionState.running or len(m.tasks) != n_tasks:
                    continue  # cancelled, or grown by another step meanwhile
                if step is None:
                    m.reason = f"the adaptive library could not choose its next cell: {error}"
                    move(s, m, MissionState.failed, f"failed: {m.reason}", "search", "error")
                elif step.cell is None:
                    store.apply_floors(m)
                    move(s, m, MissionState.solving_fleet, f"the adaptive library is complete: {step.why}; solving "
                         "the fleet", "fleet")
                else:
                    planner.add_cell(s, m, step.cell, list(step.warm_starts))
                    store.event(s, m.id, f"added {step.why}", "search")

    # ---- advancing each state ----------------------------------------------------------
    def _advance_working(self, s: Session, m: MissionRow, to_solve: list[int]) -> None:
        """running → refining once every search is finished; → solving_fleet once every design is.
        An adaptive library's mission stays running until its library is complete (_grow_libraries)."""
        if growth.is_adaptive(m.spec):
            return

        def finished(ds: list[DesignRow | None]) -> bool:
            return all(d.status in FINISHED for d in ds if d is not None)

        searches = [t.search_design or t.design for t in m.tasks]
        refines = [t.design for t in m.tasks if t.search_design is not None]
        if finished(searches) and finished(refines):
            store.apply_floors(m)
            move(s, m, MissionState.solving_fleet, "every design is finished: solving the fleet", "fleet")
            to_solve.append(m.id)
        elif finished(searches) and m.state == MissionState.running:
            cells = len({d.id for d in refines if d is not None})
            move(s, m, MissionState.refining, f"every search is finished: refining {cells} cells (the monotone "
                 "library)", "refine")

    def _advance_solving(self, s: Session, m: MissionRow, to_solve: list[int]) -> None:
        to_solve.append(m.id)

    def _advance_cancelling(self, s: Session, m: MissionRow, to_solve: list[int]) -> None:
        """cancelling → cancelled once no task of this mission that no other mission needs streams."""
        needed = dispatch.needed_elsewhere(s, exclude=m.id)
        waiting = False
        for t in m.tasks:
            for design_id in (t.search_design_id, t.design_id):
                if design_id is None or design_id not in self.streams or design_id in needed:
                    continue
                waiting = True
                self.streams.cancel(design_id)
        if not waiting:
            m.reason = m.reason or "cancelled by request"
            move(s, m, MissionState.cancelled, "cancelled")
            dispatch.cancel_unneeded(s, self.streams)

    _ADVANCE = {MissionState.running: _advance_working, MissionState.refining: _advance_working,
                MissionState.solving_fleet: _advance_solving, MissionState.cancelling: _advance_cancelling}

    # ---- dispatch and streams ----------------------------------------------------------
    def _launch(self, design_id: int, mission_id: int, spec: dict[str, Any]) -> None:
        with self.db.read_session() as s:
            d = s.get(DesignRow, design_id)
            mass, depth, stage, d_inputs = d.mass_limit_kg, d.depth_m, d.stage, d.key_inputs
            if stage == "refine":
                own, donors = planner.refine_inputs(s.get(MissionRow, mission_id), d)
                searched = planner.searched(d.base)
            else:  # meshes and a picture only for a search that is some cell's final design
                artifacts = planner.is_final(s, design_id)
        retries, render = self.settings.task_max_retries, self.settings.render_images
        try:
            if stage == "refine":
                rounds = (d_inputs or {}).get("local_rounds")
                generator = self._refine_task.options(max_retries=retries, name=f"refine {mass:g}kg {depth:g}m") \
                    .remote(spec, mass, depth, own, donors, render, rounds, searched)
            else:
                generator = self._task.options(max_retries=retries, name=f"design {mass:g}kg {depth:g}m") \
                    .remote(spec, mass, depth, render, artifacts)
        except Exception as exc:
            log.exception("design %s: could not submit its Ray task", design_id)
            self._finish(design_id, DesignStatus.failed, f"could not submit the Ray task: {short_reason(exc)}")
            return
        self.streams.add(design_id, generator)

    def _read(self, timeout_s: float) -> bool:
        """Store the streams' ready messages and the ends; True if any stream ended."""
        ended = self.streams.read(timeout_s, self._apply)
        for e in ended:
            # shutting down: an interrupted search is left for stop() to mark pending (resumed later)
            if self._stop.is_set() and e.status not in (DesignStatus.succeeded, DesignStatus.infeasible):
                continue
            error = one_line(e.error) if e.error else e.error
            try:
                self._finish(e.design_id, e.status, error)
            except Exception as exc:  # written by the next step that can write
                log.error("design %s: could not store its end (%s): %s", e.design_id, e.status, short_reason(exc))
                self._unwritten[e.design_id] = (e.status, error)
        return bool(ended)

    def _apply(self, design_id: int, messages: list[WorkerMessage]) -> None:
        self._write(lambda s: store.apply_messages(s, design_id, messages))

    def _finish(self, design_id: int, status: str, error: str | None) -> None:
        self._write(lambda s: store.finish_design(s, design_id, status, error))
