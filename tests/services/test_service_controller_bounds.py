"""A controller that one bad mission cannot stop (issue 14): per-mission planning, the
per-mission design bound, bounded dispatch and stream consumers, and /healthz.

Real Controller, real SQLite file, the session's real Ray. The design search is a tiny
real Ray streaming task (one topology record, then "infeasible") behind a wrapper that
records every submission; the fleet solver is injected, so a mission's outcome depends on
the controller only."""
from __future__ import annotations

import os
import sqlite3
import threading
import time

import pytest
from _service_missions import paper_mission, tiny_mission
from fastapi import FastAPI
from sqlalchemy import func, select
from starlette.testclient import TestClient

from core.fleet.record import FleetRecord, FleetResult, SolverWork
from core.mission.spec import Mission as MissionSpec
from services.api import health
from services.controller import FAILING_AFTER_STEPS, Controller, plan_size, plan_tasks, spec_hash
from services.db import repository as repo
from services.db.engine import open_database
from services.db.migrate import upgrade
from services.db.tables import DesignRow, DesignTaskRow, MissionRow
from services.settings import Settings

pytestmark = pytest.mark.timeout(400)

_SOLUTION = FleetRecord(mission_time_days=1.0 / 86_400, fleet=[], excluded=[], bins=[],
                        solver=SolverWork(nodes_expanded=0, seconds=0.0), mission_time_s=1.0, lower_bound_s=1.0,
                        total_mass_kg=0.0, fleet_entries=[])
FLEET = FleetResult(mission_time_s=1.0, mission_time_days=1.0 / 86_400, counts={}, sorties={}, schedule=[],
                    solution=_SOLUTION, candidates=[], homogeneous=[], excluded=[])


def fake_fleet(spec, pairs):
    return FLEET


@pytest.fixture(scope="module")
def tiny_task(ray_cluster):
    @ray_cluster.remote(num_cpus=1, max_retries=0, num_returns="streaming")
    def tiny_search(spec, mass, depth, render=False, gate=None):
        from core.design.records import TopologyRecord
        from workers.messages import EndMessage, TopologyMessage

        where = {"pid": os.getpid(), "node": "test"}
        while gate is not None and os.path.exists(gate):  # held until the test opens the gate
            time.sleep(0.01)
        record = TopologyRecord(index=0, topology_hash="0" * 64, explanation="tiny", feasible=False, budget=1,
                                wall_s=0.01, reason="tiny task")
        yield TopologyMessage(record=record, **where)
        yield EndMessage(status="infeasible", reason="tiny task", **where)

    class Recording:
        """The controller's task interface (.options(...).remote(...)); records submissions."""

        def __init__(self, gate: str | None = None) -> None:
            self.submitted: list[tuple[float, float]] = []
            self.gate = gate

        def options(self, **kwargs):
            inner = tiny_search.options(**{**kwargs, "max_retries": 0})
            submitted, gate = self.submitted, self.gate

            class _Bound:
                def remote(self, spec, mass, depth, render, artifacts=True):
                    submitted.append((mass, depth))
                    return inner.remote(spec, mass, depth, render, gate)

            return _Bound()

    return Recording


def _controller(tmp_path, task, background: bool = False, **settings) -> Controller:
    settings = Settings(db_path=tmp_path / "c.db", render_images=False, **settings)
    db = open_database(settings.database_url)
    upgrade(db)
    controller = Controller(db, settings, task=task, solver=fake_fleet)
    controller.start(background=background)
    return controller


def _insert(controller: Controller, spec: dict) -> int:
    """A queued mission written straight into the database, bypassing the API's validation
    (as an old or corrupted row would be)."""
    with controller.db.write_session.begin() as s:
        row = MissionRow(name=spec["name"], spec=spec, spec_hash=spec_hash(spec), state="queued")
        s.add(row)
        s.flush()
        return row.id


def _mission(controller: Controller, mission_id: int) -> MissionRow:
    with controller.db.read_session() as s:
        return s.get(MissionRow, mission_id)


def _count(controller: Controller, query) -> int:
    with controller.db.read_session() as s:
        return int(s.scalar(query) or 0)


def test_an_unplannable_mission_fails_alone_and_the_other_succeeds(tmp_path, tiny_task):
    task = tiny_task()
    controller = _controller(tmp_path, task)
    huge = tiny_mission("huge-budget", homogeneous_counts=[])
    huge["search"]["topologies"] = 9223372036854775808  # 2**63: no SQLite INTEGER holds it
    huge_id = _insert(controller, huge)
    normal_id, _ = controller.submit(tiny_mission("normal", homogeneous_counts=[]))

    controller.step()
    # In the same step: the bad mission failed, the normal one was planned and dispatched.
    bad = _mission(controller, huge_id)
    assert bad.state == "failed"
    assert bad.reason.startswith("could not be planned: ")
    assert "OverflowError" in bad.reason or "topologies" in bad.reason, bad.reason
    assert len(bad.reason) <= 300 and "\n" not in bad.reason and "INSERT" not in bad.reason
    assert _mission(controller, normal_id).state == "running"
    assert controller.consecutive_failures == 0 and controller.last_error is None
    assert _count(controller, select(func.count(DesignTaskRow.id)).where(DesignTaskRow.mission_id == huge_id)) == 0

    assert controller.run_until_done(normal_id, timeout_s=300) == "succeeded"
    assert len(task.submitted) == 4  # the normal mission's 2 × 2 grid, nothing of the bad one
    assert _mission(controller, huge_id).state == "failed"
    controller.db.dispose()


def test_plan_size_counts_the_plan_without_building_it():
    spec = paper_mission()
    assert plan_size(spec) == len(plan_tasks(MissionSpec.model_validate(spec))) == 24 + 16
    assert plan_size(spec, [2, 4]) == 26 and plan_size(spec, []) == 24
    assert plan_size({**spec, "mass_limits_kg": list(range(1, 10**5 + 1))}) == 4 * 10**5 + 16
    assert plan_size({"mass_limits_kg": "x"}) == 0


def test_a_mission_of_ten_thousand_cells_never_reaches_ray(tmp_path, tiny_task):
    task = tiny_task()
    controller = _controller(tmp_path, task)
    big = tiny_mission("10k-cells", homogeneous_counts=[],
                       mass_limits_kg=[100.0 + i for i in range(5000)], depth_cutoffs_m=[600, 1000])
    big_id = _insert(controller, big)
    controller.step()
    m = _mission(controller, big_id)
    assert m.state == "failed"
    assert m.reason == "the mission needs 10000 design searches; at most 200 are allowed per mission"
    assert task.submitted == []
    assert _count(controller, select(func.count(DesignRow.id))) == 0
    assert _count(controller, select(func.count(DesignTaskRow.id))) == 0
    controller.db.dispose()


def _threads() -> tuple[int, int]:
    """(Python threads, OS threads of this process)."""
    return threading.active_count(), len(os.listdir("/proc/self/task"))


def test_dispatch_and_stream_threads_stay_bounded_on_a_100_cell_mission(tmp_path, tiny_task):
    gate = tmp_path / "gate"
    task = tiny_task(str(gate))
    controller = _controller(tmp_path, task, dispatch_queue=2)
    capacity = controller.parallelism + 2
    assert capacity == controller.capacity and controller.parallelism == 2  # the session's Ray
    # Warm up Ray's own threads with one stream, then take the baseline.
    warm_id, _ = controller.submit(tiny_mission("warm-up", homogeneous_counts=[], mass_limits_kg=[50],
                                                depth_cutoffs_m=[1000]))
    assert controller.run_until_done(warm_id, timeout_s=300) == "succeeded"
    base_py, base_os = _threads()
    task.submitted.clear()
    gate.touch()  # the searches wait until the first sample is taken

    masses = [100.0 + 10 * i for i in range(50)]
    # one search row per cell (no refine stage): the counts below are of searches
    big_id, _ = controller.submit(tiny_mission("100-cells", homogeneous_counts=[], mass_limits_kg=masses,
                                               refine_top_k=0))
    late_id, _ = controller.submit(tiny_mission("late", homogeneous_counts=[], mass_limits_kg=[7000, 7100],
                                                depth_cutoffs_m=[1000], refine_top_k=0))
    samples: list[dict] = []

    def sample() -> None:
        py, ost = _threads()
        with controller.db.read_session() as s:
            by_status = select(DesignRow.status, func.count(DesignRow.id)).group_by(DesignRow.status)
            statuses = dict(s.execute(by_status).all())
            detail = repo.mission_detail(s, s.get(MissionRow, big_id), controller.parallelism)
        samples.append({"py": py, "os": ost, "streams": controller.open_streams,
                        "running": statuses.get("running", 0), "pending": statuses.get("pending", 0),
                        "shown": [d["status"] for d in detail["progress"]["designs"]]})
        gate.unlink(missing_ok=True)

    assert controller.run_until_done(big_id, on_progress=sample, timeout_s=300) == "succeeded"
    assert controller.run_until_done(late_id, timeout_s=300) == "succeeded"

    assert len(samples) > 1
    first = samples[0]
    # After the first step: `capacity` searches submitted, the other 96 wait in the database
    # and the mission's progress shows them as pending.
    assert first["running"] == capacity and first["pending"] == 100 + 2 - capacity
    assert first["shown"].count("pending") == 100 - capacity and first["shown"].count("running") == capacity
    assert max(x["running"] for x in samples) <= capacity
    assert max(x["streams"] for x in samples) <= capacity
    # No thread per open stream: the controller reads them all with ray.wait (+2: slack for Ray's own helper threads).
    assert max(x["py"] for x in samples) <= base_py + 2, (base_py, samples)
    assert max(x["os"] for x in samples) <= base_os + capacity + 8, (base_os, samples)
    # Each design submitted once; the older mission's designs all went first.
    assert len(task.submitted) == 102 and len(set(task.submitted)) == 102
    assert {m for m, _ in task.submitted[-2:]} == {7000.0, 7100.0}
    controller.db.dispose()


def test_a_fleet_that_cannot_be_stored_fails_its_mission_only(tmp_path, tiny_task):
    task = tiny_task()
    settings = Settings(db_path=tmp_path / "c.db", render_images=False)
    db = open_database(settings.database_url)
    upgrade(db)

    class Unstorable(FleetResult):  # a fleet whose row cannot be built (as a schema drift would)
        def model_dump(self, **kwargs):
            return {**super().model_dump(**kwargs), "no_such_column": 1}

    def solver(spec, pairs):
        return Unstorable(**dict(FLEET)) if spec.name == "bad" else FLEET

    controller = Controller(db, settings, task=task, solver=solver)
    controller.start(background=False)
    bad, _ = controller.submit(tiny_mission("bad", homogeneous_counts=[], depth_cutoffs_m=[1000]))
    good, _ = controller.submit(tiny_mission("good", homogeneous_counts=[], depth_cutoffs_m=[1000],
                                             mass_limits_kg=[600, 1100]))
    assert controller.run_until_done(good, timeout_s=300) == "succeeded"
    assert controller.run_until_done(bad, timeout_s=300) == "failed"
    reason = _mission(controller, bad).reason
    assert reason.startswith("could not store the fleet: TypeError") and "no_such_column" in reason
    db.dispose()


def test_cancelling_a_mission_cancels_its_waiting_designs_without_launching_them(tmp_path, tiny_task):
    gate = tmp_path / "gate"
    gate.touch()  # the submitted searches hold until cancelled
    task = tiny_task(str(gate))
    controller = _controller(tmp_path, task, cancel_grace_s=5.0)
    mission_id, _ = controller.submit(tiny_mission("cancel-queue", homogeneous_counts=[],
                                                   mass_limits_kg=[100.0 + i for i in range(5)]))
    controller.step()
    assert len(task.submitted) == controller.capacity < 10
    assert controller.cancel(mission_id) == "cancelling"
    try:
        assert controller.run_until_done(mission_id, timeout_s=120) == "cancelled"
    finally:
        gate.unlink(missing_ok=True)
    assert len(task.submitted) == controller.capacity, "a waiting design was launched after the cancel"
    with controller.db.read_session() as s:
        assert set(s.scalars(select(DesignRow.status))) == {"cancelled"}
    assert not controller.open_streams
    controller.db.dispose()


class _CancelWhilePlanning(Controller):
    """Cancels the mission from another thread while its plan is being computed."""

    def _compute_plan(self, mission_id, spec):
        plan = super()._compute_plan(mission_id, spec)
        result: list[str] = []
        other = threading.Thread(target=lambda: result.append(self.cancel(mission_id)))
        other.start()
        other.join(60)  # would block for ever if planning held the controller lock
        self.cancel_result = result
        return plan


def test_a_mission_cancelled_while_being_planned_ends_cancelled(tmp_path, tiny_task):
    task = tiny_task()
    settings = Settings(db_path=tmp_path / "c.db", render_images=False)
    db = open_database(settings.database_url)
    upgrade(db)
    controller = _CancelWhilePlanning(db, settings, task=task, solver=fake_fleet)
    controller.start(background=False)
    mission_id, _ = controller.submit(tiny_mission("cancel-me", homogeneous_counts=[]))
    controller.step()
    assert controller.cancel_result == ["cancelled"], "cancel could not run while the plan was computed"
    m = _mission(controller, mission_id)
    assert m.state == "cancelled" and m.reason == "cancelled before it started"
    assert _count(controller, select(func.count(DesignTaskRow.id))) == 0 and task.submitted == []
    db.dispose()


def test_two_missions_planned_in_one_step_share_the_design_rows(tmp_path, tiny_task):
    task = tiny_task()
    controller = _controller(tmp_path, task)
    a, _ = controller.submit(tiny_mission("a", homogeneous_counts=[]))
    b, _ = controller.submit(tiny_mission("b", homogeneous_counts=[], fleet_mass_kg=5000))
    controller.step()
    with controller.db.read_session() as s:
        tasks = s.execute(
            select(DesignTaskRow.mission_id, DesignTaskRow.design_id, DesignTaskRow.search_design_id)).all()
        stages = dict(s.execute(select(DesignRow.stage, func.count(DesignRow.id)).group_by(DesignRow.stage)).all())
        assert stages == {"search": 4, "refine": 4}  # one search and one refine row per cell, shared
    assert sorted(row[1:] for row in tasks if row[0] == a) == sorted(row[1:] for row in tasks if row[0] == b)
    assert controller.run_until_done(b, timeout_s=300) == "succeeded"
    assert controller.run_until_done(a, timeout_s=300) == "succeeded"
    assert len(task.submitted) == 4  # searches (the refine stage is a task of its own)
    controller.db.dispose()


def test_failing_counts_consecutive_failed_steps(tmp_path, tiny_task):
    controller = _controller(tmp_path, tiny_task())
    db_file = tmp_path / "c.db"
    with sqlite3.connect(db_file) as raw:
        raw.execute("ALTER TABLE missions RENAME TO missions_away")
    for n in range(1, FAILING_AFTER_STEPS + 1):
        assert not controller.failing
        with pytest.raises(Exception, match="no such table"):
            controller.step()
        assert controller.consecutive_failures == n and "no such table" in controller.last_error
    assert controller.failing
    with sqlite3.connect(db_file) as raw:
        raw.execute("ALTER TABLE missions_away RENAME TO missions")
    controller.step()
    assert not controller.failing and controller.last_error is None
    controller.db.dispose()


def _wait(predicate, what: str, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)


def test_healthz_is_503_while_the_controller_fails_and_200_after_it_recovers(tmp_path, tiny_task):
    controller = _controller(tmp_path, tiny_task(), background=True)
    app = FastAPI()
    app.include_router(health.router)
    app.state.db, app.state.controller, app.state.settings = controller.db, controller, controller.settings
    db_file = tmp_path / "c.db"
    try:
        with TestClient(app) as client:
            assert client.get("/healthz").status_code == 200
            with sqlite3.connect(db_file) as raw:
                raw.execute("ALTER TABLE missions RENAME TO missions_away")
            _wait(lambda: controller.failing, "failed steps")
            r = client.get("/healthz")
            assert r.status_code == 503 and r.json()["status"] == "degraded"
            with sqlite3.connect(db_file) as raw:
                raw.execute("ALTER TABLE missions_away RENAME TO missions")
            _wait(lambda: controller.consecutive_failures == 0, "a successful step")
            r = client.get("/healthz")
            assert r.status_code == 200 and r.json()["status"] == "ok"
    finally:
        controller.stop()
        controller.db.dispose()
