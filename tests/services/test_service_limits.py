"""Bounded work per request (issue 14): mission ranges, strict types, names, short 422s,
deep JSON, and the per-client limit on active missions (429 + Retry-After), through a
real uvicorn server whose controller is paused (missions stay queued, no search runs)."""
from __future__ import annotations

import os
import sqlite3
import subprocess
import sys

import pytest
import yaml
from _service_missions import ROOT, tiny_mission
from _service_server import Server
from _service_server import error_body as _error
from sqlalchemy import text

from services.db.engine import open_database
from services.db.migrate import current_revision, downgrade, head_revision, upgrade

pytestmark = pytest.mark.timeout(300)
LIMIT = 3


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("limits")
    srv = Server(tmp / "limits.db", tmp / "server.log", paused="true",
                 max_active_missions_per_client=LIMIT).start()
    yield srv
    srv.stop()


@pytest.fixture()
def client(server):
    with server.client() as c:
        yield c


def _rows(server: Server, table: str) -> int:
    with sqlite3.connect(server.db_path) as conn:
        return conn.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0]


def test_500_design_cells_are_422_naming_the_field(client):
    spec = tiny_mission(depth_cutoffs_m=[300, 400, 600, 800, 1000], mass_limits_kg=list(range(10, 1010, 10)))
    err = _error(client.post("/v1/missions", json=spec), 422)
    assert err["field"] == "mass_limits_kg"
    assert "100 masses × 5 depths = 500 design cells" in err["message"] and "[1, 100]" in err["message"]


def test_ten_thousand_cell_grid_never_reaches_the_controller(server, client):
    # 100 masses × 100 depths (200 m + 8 m steps up to 1000 m)
    spec = tiny_mission(depth_cutoffs_m=[200 + 8 * (i + 1) for i in range(100)], mass_limits_kg=list(range(1, 101)))
    err = _error(client.post("/v1/missions", json=spec), 422)
    assert err["field"] == "mass_limits_kg" and "10000 design cells" in err["message"]
    assert _rows(server, "missions") == 0 and _rows(server, "designs") == 0
    assert client.get("/v1/missions").json()["items"] == []


@pytest.mark.parametrize("topologies", [9223372036854775808, 10**9, 0])
def test_huge_topology_budgets_are_422(client, topologies):
    spec = tiny_mission(search={"topologies": topologies, "seed": 0, "slsqp_max_iter": 10})
    err = _error(client.post("/v1/missions", json=spec), 422)
    assert err["field"] == "search.topologies" and "allowed range [1, 10000]" in err["message"]


def test_total_work_is_bounded(client):
    # 100 cells + 1 homogeneous design, 1000 topologies each: 101 000 > 100 000 evaluations
    spec = tiny_mission(depth_cutoffs_m=[200 + 80 * (i + 1) for i in range(10)],
                        mass_limits_kg=[100 * (i + 1) for i in range(10)], homogeneous_counts=[4],
                        search={"topologies": 1000, "seed": 0, "slsqp_max_iter": 10})
    err = _error(client.post("/v1/missions", json=spec), 422)
    assert err["field"] == "search" and "101000 topology evaluations" in err["message"]
    assert "<= 100000" in err["message"]


@pytest.mark.parametrize(("field", "value", "needle"), [
    ("fleet_mass_kg", True, "must be a number, got a boolean (true)"),
    ("fleet_mass_kg", "1e5", "must be a number, got the string '1e5'"),
    ("survey_area_km2", 1e308, "allowed range (0, 1000000] km²"),
    ("seawater_density_kg_m3", 1e308, "allowed range [900, 1100] kg/m³"),
    ("sonar_power_w", 0, "must be > 0 (allowed range (0, 10000] W), got 0"),
    ("mass_limits_kg", [500, True], "must be a number, got a boolean"),
])
def test_numbers_are_strict_and_in_range(client, field, value, needle):
    err = _error(client.post("/v1/missions", json={**tiny_mission(), field: value}), 422)
    assert err["field"].split(".")[0] == field and needle in err["message"]


def test_seed_must_be_below_two_to_the_63(client):
    spec = tiny_mission(search={"topologies": 1, "seed": 2**63, "slsqp_max_iter": 10})
    err = _error(client.post("/v1/missions", json=spec), 422)
    assert err["field"] == "search.seed" and "9223372036854775807" in err["message"]


@pytest.mark.parametrize(("name", "needle"), [
    ("x" * 100_000, "must be 1 to 100 characters long, got 100000"),
    ("nul\x00here", "U+0000"),
    ("evil\u202etxt.exe", "U+202E (RIGHT-TO-LEFT OVERRIDE, a format character)"),
    ("", "must be 1 to 100 characters"),
])
def test_bad_names_are_422(server, client, name, needle):
    r = client.post("/v1/missions", json={**tiny_mission(), "name": name})
    err = _error(r, 422)
    assert err["field"] == "name" and needle in err["message"]
    assert len(r.content) < 1000 and "\u202e" not in r.text and "\x00" not in r.text
    assert _rows(server, "missions") == 0


def test_a_huge_list_gets_a_short_422(client):
    r = client.post("/v1/missions", json={**tiny_mission(), "mass_limits_kg": list(range(100_000))})
    err = _error(r, 422)
    assert err["field"] == "mass_limits_kg" and "at most 100 values, got 100000" in err["message"]
    assert len(r.content) < 1000


def test_a_long_value_is_quoted_by_a_short_prefix(client):
    r = client.post("/v1/missions", json={**tiny_mission(), "fleet_mass_kg": "9" * 100_000})
    err = _error(r, 422)
    assert err["field"] == "fleet_mass_kg" and "'999" in err["message"] and "…" in err["message"]
    assert len(err["message"]) < 300 and len(r.content) < 1500
    # A not-increasing list of 100 depths quotes a prefix and the count.
    cutoffs = [1000.0] + [300.0 + i for i in range(99)]
    err = _error(client.post("/v1/missions", json={**tiny_mission(), "depth_cutoffs_m": cutoffs}), 422)
    assert "strictly increasing" in err["message"] and "… (100 items)" in err["message"]
    assert len(err["message"]) < 300
    # So does an unknown key of 100 000 characters (it is the field).
    r = client.post("/v1/missions", json={**tiny_mission(), "k" * 100_000: 1})
    err = _error(r, 422)
    assert err["field"].startswith("kkk") and err["field"].endswith("…") and len(err["field"]) <= 80
    assert len(r.content) < 1500


@pytest.mark.parametrize("depth", [10_000, 100_000])
def test_deeply_nested_json_gets_a_clear_422(client, depth):
    for body in ("[" * depth + "]" * depth, '{"name": ' + "[" * depth + "]" * depth + "}"):
        err = _error(client.post("/v1/missions", content=body, headers={"content-type": "application/json"}), 422)
        assert err["field"] == "body" and "nested too deeply" in err["message"]
    assert client.get("/healthz").status_code == 200


def test_an_integer_of_many_digits_is_a_clear_422(client):
    body = '{"search": {"topologies": ' + "9" * 5000 + "}}"
    err = _error(client.post("/v1/missions", content=body, headers={"content-type": "application/json"}), 422)
    assert "too many digits" in err["message"]


def test_nothing_invalid_was_stored(server):
    """Every request above was refused before the controller: no mission, no design."""
    assert _rows(server, "missions") == 0 and _rows(server, "designs") == 0
    assert "Traceback" not in server.log()


def test_active_mission_limit_is_429_with_retry_after_and_survives_a_restart(tmp_path):
    srv = Server(tmp_path / "limit.db", tmp_path / "server.log", paused="true",
                 max_active_missions_per_client=LIMIT).start()
    try:
        with srv.client() as c:
            first = c.post("/v1/missions", json=tiny_mission("lim-0"), headers={"Idempotency-Key": "lim-0"})
            assert first.status_code == 202, first.text
            ids = [first.json()["id"]]
            for i in range(1, LIMIT):
                r = c.post("/v1/missions", json=tiny_mission(f"lim-{i}"))
                assert r.status_code == 202, r.text
                ids.append(r.json()["id"])
            over = c.post("/v1/missions", json=tiny_mission("lim-over"))
            err = _error(over, 429)
            assert int(over.headers["retry-after"]) > 0
            assert f"the limit is {LIMIT} per client" in err["message"]
            assert "AUVFLEET_MAX_ACTIVE_MISSIONS_PER_CLIENT" in err["message"]
            assert err["details"] == [{"limit": LIMIT, "active": LIMIT}]
            # An idempotent replay of an existing mission is not a new mission: not refused.
            replay = c.post("/v1/missions", json=tiny_mission("lim-0"), headers={"Idempotency-Key": "lim-0"})
            assert replay.status_code == 202 and replay.json()["id"] == ids[0]
            assert replay.headers.get("idempotent-replayed") == "true"
        with sqlite3.connect(srv.db_path) as conn:
            clients = conn.execute("SELECT DISTINCT client FROM missions").fetchall()
            assert clients == [("127.0.0.1",)]
            assert conn.execute("SELECT COUNT(*) FROM missions").fetchone()[0] == LIMIT
        # The count comes from the database: still refused after a restart.
        srv.stop()
        srv.start()
        with srv.client() as c:
            _error(c.post("/v1/missions", json=tiny_mission("lim-after-restart")), 429)
            # A cancelled mission is no longer active: room for one more.
            assert c.post(f"/v1/missions/{ids[1]}/cancel").json()["state"] == "cancelled"
            assert c.post("/v1/missions", json=tiny_mission("lim-after-cancel")).status_code == 202
            _error(c.post("/v1/missions", json=tiny_mission("lim-over-again")), 429)
    finally:
        srv.stop()


def test_migration_adds_the_client_column_to_an_existing_database(tmp_path):
    db = open_database(f"sqlite:///{tmp_path / 'old.db'}")
    upgrade(db, "0001")
    with db.writer.begin() as conn:
        conn.execute(text(
            "INSERT INTO missions (name, spec, spec_hash, state, created_at, updated_at) "
            "VALUES ('old', '{}', 'h', 'queued', '2026-01-01', '2026-01-01')"))
    upgrade(db)
    assert current_revision(db) == head_revision()
    with db.reader.connect() as conn:
        assert conn.execute(text("SELECT name, client FROM missions")).all() == [("old", None)]
    downgrade(db, "0001")
    with db.reader.connect() as conn:
        assert conn.execute(text("SELECT name FROM missions")).all() == [("old",)]
    db.dispose()


def test_cli_run_with_a_yaml_1e5_exits_2_with_one_line(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(tiny_mission()).replace("fleet_mass_kg: 4000", "fleet_mass_kg: 1e5"))
    assert yaml.safe_load(path.read_text())["fleet_mass_kg"] == "1e5"  # YAML reads it as a string
    env = {k: v for k, v in os.environ.items() if not k.startswith("AUVFLEET_") and k != "RAY_ADDRESS"}
    r = subprocess.run([sys.executable, "-m", "services.cli.main", "run", str(path), "--db", str(tmp_path / "x.db")],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert r.stderr.count("\n") == 1 and "fleet_mass_kg: must be a number, got the string '1e5'" in r.stderr
    assert not (tmp_path / "x.db").exists()  # refused before the database (and Ray) was touched
