"""The failed-design policy, in-process (controller + session Ray + the real search).

A fault-injecting Ray task wraps the real design-search stream and raises for chosen
(mass, depth) cells, as a crashing search would."""
from __future__ import annotations

import pytest
from _service_missions import tiny_mission

from services.api.schemas import FleetOut
from services.controller import Controller
from services.db import repository as repo
from services.db.engine import open_database
from services.db.migrate import upgrade
from services.settings import Settings

pytestmark = pytest.mark.timeout(400)


@pytest.fixture(scope="module")
def failing_task(ray_cluster):
    from workers.tasks import search_messages

    @ray_cluster.remote(num_cpus=1, max_retries=0, num_returns="streaming")
    def design_search_failing_at(spec, mass, depth, render=True, fail=()):
        if (mass, depth) in fail or depth in fail:
            raise RuntimeError(f"injected failure at {mass:g} kg / {depth:g} m")
        yield from search_messages(spec, mass, depth, render=False)

    class Task:
        """The controller's task interface (.options(...).remote(...)) with a fault list."""

        def __init__(self, fail):
            self.fail = tuple(fail)

        def options(self, **kwargs):
            inner = design_search_failing_at.options(**{**kwargs, "max_retries": 0})
            fail = self.fail

            class _Bound:
                def remote(self, spec, mass, depth, render, artifacts=True):
                    return inner.remote(spec, mass, depth, render, fail)

            return _Bound()

    return Task


def _run(tmp_path, task, spec) -> dict:
    settings = Settings(db_path=tmp_path / "f.db", render_images=False)
    db = open_database(settings.database_url)
    upgrade(db)
    controller = Controller(db, settings, task=task)
    controller.start(background=False)
    mission_id, _ = controller.submit(spec)
    state = controller.run_until_done(mission_id, timeout_s=300)
    with db.read_session() as s:
        m = repo.get_mission(s, mission_id)
        out = {"state": state, "reason": m.reason, "detail": repo.mission_detail(s, m),
               "fleet": FleetOut.model_validate(m.fleet).model_dump(mode="json") if m.fleet else None}
    db.dispose()
    return out


def test_mission_succeeds_without_a_failed_design_when_the_fleet_is_feasible(tmp_path, failing_task):
    out = _run(tmp_path, failing_task([(1000.0, 600.0)]), tiny_mission("one-fails", homogeneous_counts=[]))
    assert out["state"] == "succeeded"
    failed = [d for d in out["detail"]["progress"]["designs"] if d["status"] == "failed"]
    assert [(d["mass_limit_kg"], d["depth_m"]) for d in failed] == [(1000.0, 600.0)]
    assert "injected failure at 1000 kg / 600 m" in failed[0]["error"]
    assert "succeeded without 1 design" in out["reason"] and "1000 kg / 600 m" in out["reason"]
    excluded = out["fleet"]["excluded"]
    assert any(e["status"] == "failed" and e["design_id"] == str(failed[0]["design_id"]) for e in excluded)
    assert str(failed[0]["design_id"]) not in out["fleet"]["counts"]
    assert {c["id"] for c in out["fleet"]["candidates"]} == {
        str(d["design_id"]) for d in out["detail"]["progress"]["designs"] if d["status"] == "succeeded"}


def test_mission_fails_with_the_reason_when_no_full_depth_design_is_left(tmp_path, failing_task):
    out = _run(tmp_path, failing_task([1000.0]), tiny_mission("deep-fails", seed=9, homogeneous_counts=[]))
    assert out["state"] == "failed" and out["fleet"] is None
    assert out["reason"].startswith("no feasible fleet")
    assert "1000" in out["reason"] and "failed" in out["reason"] and "injected failure" in out["reason"]
