"""End to end through a real uvicorn server, local Ray and a temp SQLite file, with the real
design search on a tiny budget: results, consistency, cache, cancellation, worker death, CLI."""
from __future__ import annotations

import io
import math
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest
import trimesh
from _service_missions import tiny_mission
from _service_server import Server, wait_for

from core.fleet import Candidate, solve_fleet
from core.mission.spec import Mission

pytestmark = pytest.mark.timeout(600)
DONE = ("succeeded", "failed", "cancelled")


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("e2e")
    # 20 concurrent submits from one address: above the default per-client limit of 8
    srv = Server(tmp / "e2e.db", tmp / "server.log", log_level="info", max_active_missions_per_client=100).start()
    yield srv
    srv.stop()


@pytest.fixture(scope="module")
def finished(server):
    """The tiny mission, run to the end once for the tests below."""
    with server.client() as c:
        r = c.post("/v1/missions", json=tiny_mission("e2e"))
        assert r.status_code == 202, r.text
        snapshots, deadline = [], time.monotonic() + 400
        while time.monotonic() < deadline:  # every progress report on the way, for the tests below
            detail = c.get(f"/v1/missions/{r.json()['id']}").json()
            snapshots.append(detail)
            if detail["state"] in DONE:
                break
            time.sleep(0.25)
    assert detail["state"] == "succeeded", (detail.get("reason"), server.log())
    return {**detail, "snapshots": snapshots}


def _db(server) -> sqlite3.Connection:
    return sqlite3.connect(f"file:{server.db_path}?mode=ro", uri=True, timeout=30)


def _cpu_ticks(pid: int) -> int | None:
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except (FileNotFoundError, ProcessLookupError):
        return None
    return int(fields[11]) + int(fields[12])  # utime + stime


def test_mission_succeeds_and_results_agree(server, finished):
    mission_id = finished["id"]
    progress = finished["progress"]
    assert progress["designs_total"] == 4  # N=4 → 1000 kg at full depth is a library design
    assert all(d["status"] in ("succeeded", "infeasible") for d in progress["designs"])
    # both stages: the search's 2 topologies, then the refine stage's warm starts and floors
    assert all(2 <= d["topologies_done"] <= d["topologies_budget"] for d in progress["designs"])
    assert all(d["stage"] == "refine" and d["search_design_id"] is not None for d in progress["designs"])
    with server.client() as c:
        designs = c.get(f"/v1/missions/{mission_id}/designs").json()["items"]
        fleet = c.get(f"/v1/missions/{mission_id}/fleet").json()
        stored = {d["design"]["id"]: c.get(f"/v1/designs/{d['design']['id']}").json() for d in designs}
        # Every design of the fleet exists, succeeded, and belongs to this mission.
        library_ids = {str(d["design"]["id"]) for d in designs if d["kind"] == "library"}
        assert fleet["counts"] and set(fleet["counts"]) <= library_ids
        for design_id, count in fleet["counts"].items():
            d = stored[int(design_id)]
            assert count >= 1 and d["status"] == "succeeded" and d["candidate"]
            assert d["has_mesh"] and d["has_image"]
            assert d["survey_rate_m2s"] == pytest.approx(d["candidate"]["survey_rate_m2s"])
            assert d["stage"] == "refine" and d["base_id"] is not None
            searched = c.get(f"/v1/designs/{d['base_id']}").json()  # its search: 2 topologies
            assert searched["stage"] == "search" and max(e["index"] for e in searched["evaluations"]) < 2
            # a search a refine row follows renders nothing: the final design's meshes are the refine row's
            assert not searched["has_mesh"] and not searched["has_image"]
            assert d["topologies_done"] == d["topologies_budget"] == len(d["evaluations"])

        # The mission time is the solver's answer on the stored candidate records.
        spec = Mission.model_validate(finished["spec"])
        # (a design adopted from a deeper cell keeps its own depth rating: its candidate's)
        candidates = [Candidate.from_mapping({"depth_m": d["depth_m"], **d["candidate"], "id": str(i)})
                      for i, d in stored.items()
                      if d["status"] == "succeeded" and str(i) in library_ids]
        again = solve_fleet(candidates, spec.depth_bins(), spec.fleet_mass_kg, spec.charge_time_s)
        assert fleet["mission_time_s"] == pytest.approx(again.mission_time_s, rel=1e-9)
        assert fleet["counts"] == {e.design_id: e.count for e in again.fleet}
        assert fleet["mission_time_days"] == pytest.approx(fleet["mission_time_s"] / 86400)
        mass = sum(n * stored[int(i)]["candidate"]["mass_kg"] for i, n in fleet["counts"].items())
        assert mass <= spec.fleet_mass_kg + 1e-6

        # Table II row for N = 4: four identical 1000 kg / 1000 m vehicles.
        (row,) = fleet["homogeneous"]
        assert row["vehicle_count"] == 4 and row["mass_per_vehicle_kg"] == pytest.approx(1000.0)
        homo = stored[int(row["design_id"])]
        if homo["status"] == "succeeded":
            one = Candidate.from_mapping({"depth_m": homo["depth_m"], **homo["candidate"], "id": "h"})
            t = solve_fleet([one], spec.depth_bins(), 4 * one.mass_kg * (1 + 1e-9), spec.charge_time_s)
            assert row["mission_time_s"] == pytest.approx(t.mission_time_s, rel=1e-9)
            assert row["mission_time_s"] >= fleet["mission_time_s"] * (1 - 1e-9)

        # Mesh and picture of a fleet design.
        design_id = int(next(iter(fleet["counts"])))
        stl = c.get(f"/v1/designs/{design_id}/mesh", params={"format": "stl"})
        assert stl.status_code == 200 and stl.headers["content-type"] == "model/stl"
        mesh = trimesh.load(io.BytesIO(stl.content), file_type="stl")
        assert mesh.is_watertight and mesh.volume > 0
        glb = c.get(f"/v1/designs/{design_id}/mesh", params={"format": "glb"})
        assert glb.status_code == 200 and glb.content[:4] == b"glTF"
        png = c.get(f"/v1/designs/{design_id}/image")
        assert png.status_code == 200 and png.headers["content-type"] == "image/png"
        assert png.content[:8] == b"\x89PNG\r\n\x1a\n" and len(png.content) > 1000

        # The library query finds the designs by range, sorted.
        page = c.get("/v1/designs", params={"mass_limit_min": 600, "sort": "-survey_rate_m2s"}).json()
        assert page["items"] and all(d["mass_limit_kg"] >= 600 for d in page["items"])
        rates = [d["survey_rate_m2s"] for d in page["items"]]
        assert rates == sorted(rates, reverse=True)
        deep = c.get("/v1/designs", params={"depth_min": 1000, "depth_max": 1000}).json()
        assert {d["depth_m"] for d in deep["items"]} == {1000.0}


def test_progress_is_honest_all_the_way(finished):
    """Every report of the running mission: totals never below the work done (each stage's,
    each task's), the work done and each task's best sortie rate never go down, the stages
    come in order, and the ETA is unknown (None) rather than negative."""
    snaps = [s for s in finished["snapshots"] if s["state"] not in ("queued",)]
    assert len(snaps) >= 5, len(snaps)
    order = {"search": 0, "refine": 1, "fleet": 2, None: 3}
    last_stage, last_done, best = 0, 0, {}
    for snap in snaps:
        p = snap["progress"]
        assert p["topologies_budget"] >= p["topologies_done"] >= last_done
        last_done = p["topologies_done"]
        assert sum(st["done"] for st in p["stages"] if st["stage"] != "fleet") == p["topologies_done"]
        for st in p["stages"]:
            assert st["total"] >= st["done"] >= 0
        assert p["eta_s"] is None or p["eta_s"] >= 0
        if snap["state"] in ("running", "refining", "solving_fleet"):
            assert order[p["stage"]] >= last_stage
            last_stage = order[p["stage"]]
        for d in p["designs"]:
            assert d["topologies_budget"] >= d["topologies_done"]
            b = d["best_sortie_rate_m2s"]
            if d["task_id"] in best and best[d["task_id"]] is not None:
                assert b is not None and b >= best[d["task_id"]], (d, best[d["task_id"]])
            best[d["task_id"]] = b
    assert last_stage >= 1, "the refine stage was never reported"
    # at the end every total is exact and equals the work done, in every stage
    p = finished["progress"]
    assert p["topologies_exact"] and p["eta_s"] == 0.0 and p["stage"] is None
    assert all(st["exact"] and st["total"] == st["done"] for st in p["stages"])
    # while the refine stage was ahead, its total was an estimate, and said so
    assert any(not s["progress"]["topologies_exact"] for s in snaps if s["state"] == "running")


def test_the_library_answers_the_obvious_questions(server, finished):
    mission_id = finished["id"]
    with server.client() as c:
        tasks = c.get(f"/v1/missions/{mission_id}/designs").json()
        assert tasks["total"] == len(tasks["items"]) == 5 and tasks["offset"] == 0  # 4 cells + N=4
        final_ids = {t["design"]["id"] for t in tasks["items"] if t["kind"] == "library"}
        final = c.get("/v1/designs", params={"mission_id": mission_id, "stage": "final"}).json()
        assert {d["id"] for d in final["items"]} == final_ids and final["total"] == len(final_ids)
        # sorted by sortie rate by default, the sortie rate is the candidate record's
        rates = [d["sortie_rate_m2s"] for d in final["items"]]
        assert rates == sorted(rates, reverse=True)
        assert all(d["sortie_rate_m2s"] == pytest.approx(d["candidate"]["sortie_rate_m2s"]) for d in final["items"])
        searches = c.get("/v1/designs", params={"mission_id": mission_id, "stage": "search"}).json()
        assert searches["items"] and all(d["stage"] == "search" for d in searches["items"])
        assert {d["base_id"] for d in final["items"]} <= {d["id"] for d in searches["items"]}
        # the vehicle's mass, not the cell's limit
        masses = sorted(d["mass_kg"] for d in final["items"])
        cut = (masses[0] + masses[-1]) / 2
        light = c.get("/v1/designs", params={"mission_id": mission_id, "stage": "final", "mass_max": cut}).json()
        assert {d["id"] for d in light["items"]} == {d["id"] for d in final["items"] if d["mass_kg"] <= cut}
        assert c.get("/v1/designs", params={"mission_id": mission_id, "physics": "engineering"}).json()["total"] == 0
        assert c.get("/v1/designs", params={"mission_id": mission_id, "physics": "paper"}).json()["total"] >= 4
        # CSV: the same page, a row per design with its candidate record's columns
        csv = c.get("/v1/designs", params={"mission_id": mission_id, "stage": "final"},
                    headers={"Accept": "text/csv"})
        assert csv.headers["content-type"].startswith("text/csv")
        rows = list(__import__("csv").DictReader(io.StringIO(csv.text)))
        assert [int(r["id"]) for r in rows] == [d["id"] for d in final["items"]]
        assert all(float(r["v_survey"]) == pytest.approx(d["candidate"]["v_survey"])
                   for r, d in zip(rows, final["items"]))
        mine = c.get(f"/v1/missions/{mission_id}/designs", params={"format": "csv"})
        table = list(__import__("csv").DictReader(io.StringIO(mine.text)))
        assert [int(r["task_id"]) for r in table] == [t["task_id"] for t in tasks["items"]]
        assert {r["kind"] for r in table} == {"library", "homogeneous"} and all(r["sortie_rate_m2s"] for r in table)


def test_the_event_log_tells_the_mission_story(server, finished):
    mission_id = finished["id"]
    with server.client() as c:
        log = c.get(f"/v1/missions/{mission_id}/events").json()
        again = c.get(f"/v1/missions/{mission_id}/events", params={"offset": 2, "limit": 2}).json()
    messages = [e["message"] for e in log["items"]]
    assert log["total"] == len(messages) and log["state"] == "succeeded"
    assert messages[0].startswith("started: 4 library cells and 1 homogeneous design,")
    assert messages[-1].startswith("succeeded: the fleet of")
    assert any(m.startswith("every search is finished") for m in messages)
    assert any(m.startswith("every design is finished: solving the fleet") for m in messages)
    ends = [e for e in log["items"] if " succeeded after " in e["message"] or " infeasible" in e["message"]]
    assert {e["stage"] for e in ends} == {"search", "refine"}
    assert len(ends) == len(set(e["message"] for e in ends)) == 2 * 4  # each design row once (5 tasks, 4 rows)
    assert "refining 4 cells" in " ".join(messages)
    assert [e["seq"] for e in log["items"]] == list(range(log["total"]))
    assert again["items"] == log["items"][2:4] and again["total"] == log["total"]
    assert f"mission {mission_id}: started: 4 library cells" in server.log_path.read_text()
    assert f"mission {mission_id}: succeeded: the fleet of" in server.log_path.read_text()


def _doc_queries() -> dict[str, str]:
    """The `-- example: NAME` SQL blocks of docs/database.md."""
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "database.md").read_text()
    blocks = re.findall(r"```sql\n(.*?)```", text, re.S)
    return {re.match(r"-- example: (\w+)", b).group(1): b for b in blocks}


def test_the_documented_sql_examples_answer_what_they_say(server, finished):
    mission_id = finished["id"]
    queries = _doc_queries()
    assert set(queries) == {"best_per_depth", "within_budget", "cell_candidates"}
    with server.client() as c:
        final = c.get("/v1/designs", params={"mission_id": mission_id, "stage": "final", "limit": 500}).json()["items"]
        tasks = c.get(f"/v1/missions/{mission_id}/designs").json()["items"]
    cells = {(t["mass_limit_kg"], t["depth_m"]): t["design"] for t in tasks if t["kind"] == "library"}
    with _db(server) as db:
        db.row_factory = sqlite3.Row
        best = [dict(r) for r in db.execute(queries["best_per_depth"], {"mission_id": mission_id})]
        for depth in {d for _, d in cells}:
            top = max((d for (m, dd), d in cells.items() if dd == depth and d["status"] == "succeeded"),
                      key=lambda d: d["sortie_rate_m2s"])
            assert [r["design_id"] for r in best if r["depth_m"] == depth] == [top["id"]]
        budget = [dict(r) for r in db.execute(queries["within_budget"], {
            "mission_id": mission_id, "max_mass_kg": 800.0, "min_depth_m": 1000.0})]
        expect = sorted((d for d in final if d["mass_kg"] <= 800 and d["candidate"]["depth_m"] >= 1000),
                        key=lambda d: -d["sortie_rate_m2s"])
        assert [r["design_id"] for r in budget] == [d["id"] for d in expect] and budget
        mass, depth = next(iter(cells))
        rows = [dict(r) for r in db.execute(queries["cell_candidates"], {
            "mission_id": mission_id, "mass_limit_kg": mass, "depth_m": depth})]
    final_row = cells[(mass, depth)]
    with server.client() as c:
        refine = c.get(f"/v1/designs/{final_row['id']}").json()
        search = c.get(f"/v1/designs/{final_row['base_id']}").json()
    expected = [("search", e["index"]) for e in search["evaluations"]] + \
        [("refine", e["index"]) for e in refine["evaluations"]]
    assert [(r["stage"], r["index"]) for r in rows] == expected
    assert all(r["sortie_rate_m2s"] is None or r["sortie_rate_m2s"] > 0 for r in rows)


def test_identical_mission_reuses_every_design(server, finished):
    with _db(server) as db:
        before = dict(db.execute("SELECT id, submissions FROM designs"))
    with server.client() as c:
        t = time.monotonic()
        r = c.post("/v1/missions", json=tiny_mission("e2e-again"))  # the name is not a design input
        detail = wait_for(c, r.json()["id"], DONE, timeout_s=60)
        elapsed = time.monotonic() - t
        assert detail["state"] == "succeeded"
        assert all(d["cached"] for d in detail["progress"]["designs"])
        first = {d["design_id"] for d in finished["progress"]["designs"]}
        assert {d["design_id"] for d in detail["progress"]["designs"]} == first
        f1 = c.get(f"/v1/missions/{finished['id']}/fleet").json()
        f2 = c.get(f"/v1/missions/{detail['id']}/fleet").json()
    with _db(server) as db:
        after = dict(db.execute("SELECT id, submissions FROM designs"))
    assert after == before, "no design task may run for an identical mission"
    assert f2["mission_time_s"] == f1["mission_time_s"] and f2["counts"] == f1["counts"]
    assert elapsed < 20


def test_cancel_mid_run_stops_the_tasks(server):
    with server.client() as c:
        r = c.post("/v1/missions", json=tiny_mission("to-cancel", seed=11, topologies=60,
                                                      homogeneous_counts=[]))
        mission_id = r.json()["id"]
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            detail = c.get(f"/v1/missions/{mission_id}").json()
            if any(d["topologies_done"] >= 1 for d in detail["progress"]["designs"]):
                break
            time.sleep(0.3)
        with _db(server) as db:
            pids = [p for (p,) in db.execute(
                "SELECT DISTINCT d.worker_pid FROM designs d "
                "JOIN design_tasks t ON d.id IN (t.design_id, t.search_design_id) "
                "WHERE t.mission_id = ? AND d.status = 'running' AND d.worker_pid IS NOT NULL", (mission_id,))]
        assert pids, "a design should be running"
        t = time.monotonic()
        assert c.post(f"/v1/missions/{mission_id}/cancel").json()["state"] in ("cancelling", "cancelled")
        detail = wait_for(c, mission_id, ("cancelled",), timeout_s=30)
        stopped_after = time.monotonic() - t
        assert all(d["status"] == "cancelled" for d in detail["progress"]["designs"])
        assert c.post(f"/v1/missions/{mission_id}/cancel").status_code == 409

    # The workers stop computing (their CPU time stops growing) ...
    time.sleep(0.5)
    ticks = {p: _cpu_ticks(p) for p in pids}
    time.sleep(2.0)
    for pid, before in ticks.items():
        now = _cpu_ticks(pid)
        assert before is None or now is None or now - before <= 10, f"worker {pid} still busy"
    # ... and no further rows appear.
    with _db(server) as db:
        q = ("SELECT COUNT(*) FROM topology_evaluations e "
             "JOIN design_tasks t ON e.design_id IN (t.design_id, t.search_design_id) "
             "WHERE t.mission_id = ?")
        rows = db.execute(q, (mission_id,)).fetchone()[0]
        time.sleep(2.0)
        assert db.execute(q, (mission_id,)).fetchone()[0] == rows
    assert stopped_after < 30


def test_worker_death_is_retried(server):
    with server.client() as c:
        # enough topologies that the kill lands mid-search (a native search does one in ~0.05 s)
        r = c.post("/v1/missions", json=tiny_mission("worker-death", seed=23, topologies=40,
                                                      homogeneous_counts=[]))
        mission_id = r.json()["id"]
        victim = None
        deadline = time.monotonic() + 180
        while victim is None and time.monotonic() < deadline:
            with _db(server) as db:
                victim = db.execute(
                    "SELECT d.id, d.worker_pid FROM designs d "
                    "JOIN design_tasks t ON d.id IN (t.design_id, t.search_design_id) "
                    "WHERE t.mission_id = ? AND d.status = 'running' AND d.worker_pid IS NOT NULL "
                    "AND d.stage = 'search' AND d.topologies_done >= 1 AND d.topologies_done < d.budget - 10",
                    (mission_id,)).fetchone()
            time.sleep(0.2)
        assert victim is not None, "no design was caught mid-search"
        design_id, pid = victim
        os.kill(pid, signal.SIGKILL)
        detail = wait_for(c, mission_id, DONE, timeout_s=300)
        assert detail["state"] == "succeeded", detail.get("reason")
        d = c.get(f"/v1/designs/{design_id}").json()
    assert d["status"] in ("succeeded", "infeasible")
    assert d["submissions"] == 1, "Ray retried the task; the controller did not resubmit it"
    indices = [e["index"] for e in d["evaluations"]]
    assert indices == list(range(len(indices))) and len(indices) == d["topologies_done"]
    with _db(server) as db:
        (new_pid,) = db.execute("SELECT worker_pid FROM designs WHERE id = ?", (design_id,)).fetchone()
    assert new_pid != pid


def test_cli_submit_status_fleet_of(server, finished, tmp_path):
    import yaml

    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(tiny_mission("e2e")))
    cli = [sys.executable, "-m", "services.cli.main"]
    env = {**os.environ, "AUVFLEET_SERVER": server.url}
    out = subprocess.run([*cli, "submit", str(path), "--wait", "--poll", "0.3"], env=env,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "succeeded" in out.stdout and "mission time" in out.stdout
    assert "topologies" in out.stderr  # the progress bar
    mission_id = out.stdout.split()[1]
    status = subprocess.run([*cli, "status", mission_id], env=env, capture_output=True, text=True, timeout=60)
    assert status.returncode == 0 and "succeeded" in status.stdout and "library" in status.stdout
    fleet = subprocess.run([*cli, "fleet-of", mission_id], env=env, capture_output=True, text=True, timeout=60)
    assert fleet.returncode == 0 and "Mission time" in fleet.stdout and "TABLE II" in fleet.stdout
    with server.client() as c:  # designs named by their cell, the database id only in the link
        api_fleet = c.get(f"/v1/missions/{mission_id}/fleet").json()
        cells = {str(d["design"]["id"]): f"{d['design']['mass_limit_kg']:.0f} kg / {d['design']['depth_m']:.0f} m"
                 for d in c.get(f"/v1/missions/{mission_id}/designs").json()["items"] if d["kind"] == "library"}
    rows = fleet.stdout.split("Fleet:")[1].split("total mass")[0].strip().splitlines()[1:]
    used = {i: n for i, n in api_fleet["counts"].items() if n}
    assert len(rows) == len(used) >= 1 and "nan" not in fleet.stdout, fleet.stdout  # the sortie rates shown
    for design_id, count in used.items():
        row = next(r for r in rows if r.rstrip().endswith(f"/v1/designs/{design_id}"))
        assert row.strip().startswith(cells[design_id]) and f" {count} " in row, (row, cells)
    assert '{"' not in out.stdout and all(cells[i] in out.stdout for i in used), out.stdout  # submit --wait too
    days = float(fleet.stdout.split("Mission time:")[1].split()[0])
    with server.client() as c:
        assert math.isclose(days, c.get(f"/v1/missions/{mission_id}/fleet").json()["mission_time_days"],
                            abs_tol=0.05)
    missing = subprocess.run([*cli, "status", "987654"], env=env, capture_output=True, text=True, timeout=60)
    assert missing.returncode == 3 and "not found" in missing.stderr and missing.stderr.count("\n") == 1


def test_cli_list_designs_logs_and_cancel(server, finished):
    import csv

    cli = [sys.executable, "-m", "services.cli.main"]
    env = {**os.environ, "AUVFLEET_SERVER": server.url}

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([*cli, *args], env=env, capture_output=True, text=True, timeout=120)

    mission_id = str(finished["id"])
    listed = run("list", "--state", "succeeded")
    assert listed.returncode == 0, listed.stderr
    assert any(line.split()[:2] == [mission_id, "succeeded"] for line in listed.stdout.splitlines())
    assert "missions 1-" in listed.stdout
    with server.client() as c:
        final = c.get("/v1/designs", params={"mission_id": finished["id"], "stage": "final"}).json()
    table = run("designs", "--mission-id", mission_id, "--stage", "final")
    assert table.returncode == 0, table.stderr
    ids = [int(line.split()[0]) for line in table.stdout.splitlines()[1:-1]]
    assert ids == [d["id"] for d in final["items"]]  # best sortie rate first, as the API
    assert f"of {final['total']}" in table.stdout.splitlines()[-1]
    as_csv = run("designs", "--mission-id", mission_id, "--stage", "final", "--csv", "--sort", "mass_kg")
    rows = list(csv.DictReader(io.StringIO(as_csv.stdout)))
    assert [float(r["mass_kg"]) for r in rows] == sorted(d["mass_kg"] for d in final["items"])
    logs = run("logs", mission_id)
    assert logs.returncode == 0 and "[search] started: 4 library cells" in logs.stdout
    assert logs.stdout.rstrip().splitlines()[-1].split(" ", 1)[1].startswith("[fleet] succeeded: the fleet of")
    # follow a new mission from its start to its end, then cancel one
    with server.client() as c:
        follow_id = c.post("/v1/missions", json=tiny_mission("e2e-follow", seed=5, refine_top_k=0)).json()["id"]
        followed = run("logs", str(follow_id), "--follow", "--poll", "0.3")
        assert followed.returncode == 0 and c.get(f"/v1/missions/{follow_id}").json()["state"] in DONE
        assert "started" in followed.stdout.splitlines()[0] and len(followed.stdout.splitlines()) >= 4
        cancel_id = c.post("/v1/missions", json=tiny_mission("e2e-cancel", seed=6, topologies=40)).json()["id"]
        cancelled = run("cancel", str(cancel_id))
        assert cancelled.returncode == 0 and f"mission {cancel_id} " in cancelled.stdout
        assert wait_for(c, cancel_id, DONE, timeout_s=60)["state"] == "cancelled"
        again = run("cancel", str(cancel_id))
        assert again.returncode != 0 and "already cancelled" in again.stderr and again.stderr.count("\n") == 1


def test_concurrent_submits_and_polls_while_the_controller_writes(server, finished):
    """20 parallel submits (all served from the design cache, so the controller plans, solves
    and writes fleets meanwhile) and 200 parallel polls: no error, no lost mission."""
    from concurrent.futures import ThreadPoolExecutor

    def submit(i: int):
        with server.client() as c:
            return c.post("/v1/missions", json=tiny_mission(f"burst-{i}"))

    def poll(mission_id: int):
        with server.client() as c:
            return c.get(f"/v1/missions/{mission_id}")

    with ThreadPoolExecutor(20) as pool:
        submitted = list(pool.map(submit, range(20)))
    assert [r.status_code for r in submitted] == [202] * 20
    ids = [r.json()["id"] for r in submitted]
    with ThreadPoolExecutor(50) as pool:
        polled = list(pool.map(poll, [ids[i % 20] for i in range(200)]))
    assert all(r.status_code == 200 for r in polled), [r.text[:200] for r in polled if r.status_code != 200]
    with server.client() as c:
        final = [wait_for(c, i, DONE, timeout_s=120) for i in ids]
    assert [d["state"] for d in final] == ["succeeded"] * 20
    assert sorted(d["name"] for d in final) == sorted(f"burst-{i}" for i in range(20))
    assert "database is locked" not in server.log() and "Traceback" not in server.log()
