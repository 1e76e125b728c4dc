"""Settings, the planner and the design cache key (no Ray, no server)."""
from __future__ import annotations

import pytest
from _service_missions import paper_mission, tiny_mission
from pydantic import ValidationError

from core.mission.spec import Mission
from services.controller import plan_tasks
from services.design_key import FLEET_ONLY_FIELDS, design_inputs, design_key
from services.settings import Settings


def test_settings_from_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("AUVFLEET_DB_PATH", str(tmp_path / "x.db"))
    monkeypatch.setenv("AUVFLEET_PORT", "9123")
    monkeypatch.setenv("AUVFLEET_HOMOGENEOUS_COUNTS", "2,4")
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    s = Settings()
    assert s.database_url == f"sqlite:///{tmp_path / 'x.db'}" and s.port == 9123
    assert s.homogeneous_counts == [2, 4] and s.effective_ray_address is None
    monkeypatch.setenv("AUVFLEET_HOMOGENEOUS_COUNTS", "[]")
    assert Settings().homogeneous_counts == []
    monkeypatch.setenv("RAY_ADDRESS", "head:6379")
    assert Settings().effective_ray_address == "head:6379"
    monkeypatch.setenv("AUVFLEET_PORT", "70000")
    with pytest.raises(ValidationError, match="port"):
        Settings()


def test_plan_is_the_library_grid_plus_the_homogeneous_designs():
    m = Mission.model_validate(paper_mission())
    plan = plan_tasks(m)
    library = [p for p in plan if p.kind == "library"]
    homo = [p for p in plan if p.kind == "homogeneous"]
    assert len(library) == 24
    assert {(p.mass_limit_kg, p.depth_m) for p in library} == {
        (mass, depth) for mass in (200, 300, 500, 1000, 1500, 2000) for depth in (400, 600, 800, 1000)}
    assert [p.vehicle_count for p in homo] == [1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 14, 16, 18, 20, 22, 24]
    assert all(p.depth_m == 1000 and p.mass_limit_kg == pytest.approx(4000 / p.vehicle_count) for p in homo)
    assert [p.vehicle_count for p in plan_tasks(m, [3, 5]) if p.kind == "homogeneous"] == [3, 5]
    assert not [p for p in plan_tasks(m, []) if p.kind == "homogeneous"]


def test_cache_key_follows_the_design_inputs_only():
    base = tiny_mission()
    key = lambda spec, mass=500.0, depth=600.0: design_key(  # noqa: E731
        design_inputs(Mission.model_validate(spec).model_dump(mode="json"), mass, depth))
    k0 = key(base)
    assert k0 == key(dict(base)) and len(k0) == 64
    # Fleet-level fields do not change a design ...
    assert key({**base, "name": "other", "fleet_mass_kg": 9000, "survey_area_km2": 10}) == k0
    assert key({**base, "homogeneous_counts": [2]}) == k0
    # ... everything that reaches the search does.
    for change in ({"charge_time_h": 12}, {"sonar_power_w": 71}, {"physics": "engineering"},
                   {"search": {**base["search"], "seed": 1}},
                   {"search": {**base["search"], "topologies": 3}},
                   {"search": {**base["search"], "slsqp_max_iter": 26}}):
        assert key({**base, **change}) != k0, change
    assert key(base, mass=1000.0) != k0 and key(base, depth=1000.0) != k0
    assert {"name", "fleet_mass_kg"} <= FLEET_ONLY_FIELDS
    inputs = design_inputs(Mission.model_validate(base).model_dump(mode="json"), 500.0, 600.0)
    assert inputs["catalog_version"] and len(inputs["code_version"]) == 64


def test_cache_key_records_the_physics_preset_and_its_version(monkeypatch):
    import dataclasses

    import core.physics as physics

    spec = Mission.model_validate(tiny_mission()).model_dump(mode="json")
    inputs = design_inputs(spec, 500.0, 600.0)
    assert inputs["physics"]["name"] == "paper" and inputs["physics"]["version"] == physics.PAPER.version
    k0 = design_key(inputs)
    bumped = dataclasses.replace(physics.PAPER, version=physics.PAPER.version + 1)
    monkeypatch.setitem(physics.PRESETS, "paper", bumped)
    assert design_key(design_inputs(spec, 500.0, 600.0)) != k0, "a new preset version must miss the cache"


def test_a_search_makes_artifacts_only_as_a_final_design(tmp_path):
    """Issue 25: a search row renders meshes only if some task ends on it (`is_final`); a
    succeeded search stored without them (`lacks_artifacts`) runs again where it is final."""
    from services.controller import planner
    from services.db.engine import open_database
    from services.db.migrate import upgrade
    from services.db.tables import DesignRow, DesignTaskRow, MissionRow

    db = open_database(f"sqlite:///{tmp_path / 'a.db'}")
    upgrade(db)
    try:
        with db.write_session.begin() as s:
            searched = DesignRow(cache_key="s", mass_limit_kg=300.0, depth_m=800.0, key_inputs={}, stage="search",
                                 status="succeeded")
            refined = DesignRow(cache_key="r", mass_limit_kg=300.0, depth_m=800.0, key_inputs={}, stage="refine",
                                status="pending", base=searched)
            m = MissionRow(name="m", spec={}, spec_hash="h")
            s.add_all([searched, refined, m])
            s.flush()
            s.add(DesignTaskRow(mission=m, design=refined, search_design=searched, kind="library",
                                mass_limit_kg=300.0, depth_m=800.0))
            s.flush()
            assert not planner.is_final(s, searched.id) and planner.is_final(s, refined.id)
            assert planner.lacks_artifacts(s, searched)
            assert not planner.lacks_artifacts(s, refined)  # a refine row always makes its own
            searched.mesh_stl = b"solid"
            s.flush()
            assert not planner.lacks_artifacts(s, searched)
            searched.mesh_stl, searched.status = None, "infeasible"
            s.flush()
            assert not planner.lacks_artifacts(s, searched)  # nothing to render
    finally:
        db.dispose()
