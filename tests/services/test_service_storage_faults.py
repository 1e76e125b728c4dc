"""Issue 21 F2/F3: storage faults injected into a real server (real uvicorn, real Ray, SQLite).

The database lives on a small ext4 loop mount made by the test (root only; skipped otherwise), so the
filesystem can be filled for real. Each fault hits while a design search streams its
topologies into the database: the server answers POST with 503 and Retry-After and /healthz
with 503 and a reason; the streaming design ends failed with a one-line reason and frees its
slot; once the fault is gone the next mission succeeds, with no mission lost and no row
duplicated. A deleted database file stops every write until a restart. `auvfleet run` on a
disk that fills up exits non-zero with one line instead of hanging."""
from __future__ import annotations

import errno
import os
import sqlite3
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest
import yaml
from _service_missions import tiny_mission
from _service_server import ROOT, Server, wait_for

pytestmark = pytest.mark.timeout(600)
ENDED = ("succeeded", "failed", "cancelled")


def _one_cell(name: str, seed: int, topologies: int) -> dict:
    return tiny_mission(name, seed=seed, topologies=topologies, refine_top_k=0, homogeneous_counts=[],
                        mass_limits_kg=[1000], depth_cutoffs_m=[1000])


@contextmanager
def small_fs(path: Path, size_mb: int):
    """A small ext4 filesystem on a loop device, mounted at `path` (root only; else skip).
    ext4, not tmpfs: `chattr +i` there also refuses writes to files already open."""
    image = path.with_suffix(".img")
    path.mkdir()
    subprocess.run(["truncate", "-s", f"{size_mb}M", str(image)], check=True)
    made = subprocess.run(["mkfs.ext4", "-q", "-F", "-m", "0", str(image)], capture_output=True, text=True)
    r = made if made.returncode else subprocess.run(["mount", "-o", "loop", str(image), str(path)],
                                                    capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot make and mount a small filesystem here: {r.stderr.strip()}")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], capture_output=True)
        image.unlink(missing_ok=True)


@contextmanager
def full(folder: Path):
    """Fill the filesystem of `folder` to the last block, for the duration."""
    filler = folder / "filler"
    fd = os.open(filler, os.O_WRONLY | os.O_CREAT, 0o600)
    try:
        for chunk in (1 << 20, 1 << 12, 1 << 9, 1):
            try:
                while os.write(fd, b"\0" * chunk):
                    pass
            except OSError as exc:
                assert exc.errno == errno.ENOSPC, exc
    finally:
        os.close(fd)
    try:
        yield
    finally:
        filler.unlink()


@contextmanager
def immutable(*paths: Path):
    """`chattr +i` the files: every write to them fails (even root's), for the duration."""
    r = subprocess.run(["chattr", "+i", *map(str, paths)], capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"chattr +i is not available here: {r.stderr.strip()}")
    try:
        yield
    finally:
        subprocess.run(["chattr", "-i", *map(str, paths)], check=True)


def _wait(predicate, what: str, timeout_s: float = 120.0):
    deadline = time.monotonic() + timeout_s
    while True:
        value = predicate()
        if value:
            return value
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.2)


def _rows(db_path: Path, sql: str) -> list[tuple]:
    with sqlite3.connect(f"file:{db_path}?mode=ro", uri=True, timeout=30) as db:
        return db.execute(sql).fetchall()


def _streaming(db_path: Path, mission_id: int) -> bool:
    """A design of the mission is running and has stored at least one topology."""
    return bool(_rows(db_path, "SELECT 1 FROM designs d JOIN design_tasks t ON t.design_id = d.id "
                               f"WHERE t.mission_id = {mission_id} AND d.status = 'running' "
                               "AND d.topologies_done >= 1"))


def _no_duplicates(db_path: Path) -> None:
    assert not _rows(db_path, "SELECT design_id, \"index\" FROM topology_evaluations "
                              "GROUP BY design_id, \"index\" HAVING count(*) > 1")
    assert not _rows(db_path, "SELECT cache_key FROM designs GROUP BY cache_key HAVING count(*) > 1")
    assert not _rows(db_path, "SELECT mission_id FROM fleets GROUP BY mission_id HAVING count(*) > 1")


@pytest.fixture(scope="module")
def disk(tmp_path_factory):
    with small_fs(tmp_path_factory.mktemp("faults") / "disk", 48) as folder:
        yield folder


@pytest.fixture(scope="module")
def server(disk, tmp_path_factory):
    srv = Server(disk / "faults.db", tmp_path_factory.mktemp("faults-log") / "server.log",
                 render_images="false").start()
    yield srv
    srv.stop()


def _fault_mid_stream(server: Server, fault, seed: int) -> None:
    db_path = server.db_path
    with server.client() as c:
        before = {m["id"] for m in c.get("/v1/missions").json()["items"]}
        # 200 topologies (about 20 ms each): still streaming when the fault strikes
        mission_id = c.post("/v1/missions", json=_one_cell(f"during-{seed}", seed, topologies=200)).json()["id"]
        _wait(lambda: _streaming(db_path, mission_id), "a design streaming its topologies")
        with fault():
            refused = _wait(lambda: (r := c.post("/v1/missions", json=_one_cell("refused", seed + 1, 1)))
                            .status_code == 503 and r, "POST to answer 503")
            assert int(refused.headers["retry-after"]) > 0
            assert "database cannot be written" in refused.json()["error"]["message"]
            health = _wait(lambda: (h := c.get("/healthz")).status_code == 503 and h, "/healthz to answer 503")
            assert "cannot be written" in health.json()["reason"], health.json()
            # the streaming design gives up after its retries: the slot is freed
            _wait(lambda: c.get("/healthz").json()["controller"]["detail"]["streams"] == 0, "the stream to end")
        detail = wait_for(c, mission_id, ENDED, timeout_s=120)
        design = detail["progress"]["designs"][0]
        assert design["status"] == "failed", design
        assert design["error"].startswith("the database could not be written") and "\n" not in design["error"]
        assert detail["state"] == "failed" and "\n" not in detail["reason"]
        assert str(server.db_path.parent) not in detail["reason"] + design["error"], "a file path in a reason"

        _wait(lambda: c.get("/healthz").status_code == 200, "/healthz to recover")
        after = c.post("/v1/missions", json=_one_cell(f"after-{seed}", seed + 2, topologies=1))
        assert after.status_code == 202, after.text
        ok = wait_for(c, after.json()["id"], ENDED, timeout_s=180)
        assert ok["state"] == "succeeded", ok["reason"]
        ids = {m["id"] for m in c.get("/v1/missions").json()["items"]}
    assert ids - before == {mission_id, after.json()["id"]}, "a refused POST stored a mission, or one was lost"
    _no_duplicates(db_path)


def test_full_filesystem_mid_stream(server, disk):
    _fault_mid_stream(server, lambda: full(disk), seed=10)


def test_read_only_database_mid_stream(server):
    files = [server.db_path, server.db_path.with_name(server.db_path.name + "-wal")]
    # (not -shm: SQLite maps it into memory, and a mapping it cannot grow kills the process)
    _fault_mid_stream(server, lambda: immutable(*files), seed=20)


def test_deleted_database_stops_writes_until_a_restart(server):
    """Last on this server: it deletes the database and restarts the server on a new one."""
    with server.client() as c:
        running = c.post("/v1/missions", json=_one_cell("orphaned", 30, topologies=200)).json()["id"]
        _wait(lambda: _streaming(server.db_path, running), "a design streaming its topologies")
        for suffix in ("", "-wal", "-shm"):
            Path(f"{server.db_path}{suffix}").unlink(missing_ok=True)
        health = _wait(lambda: (h := c.get("/healthz")).status_code == 503 and h, "/healthz to answer 503")
        assert "was deleted" in health.json()["reason"], health.json()
        refused = c.post("/v1/missions", json=_one_cell("refused", 31, 1))
        assert refused.status_code == 503 and "was deleted" in refused.json()["error"]["message"]
        assert "retry-after" in refused.headers
        # its Ray task is stopped: nothing would see what it stores
        _wait(lambda: c.get("/healthz").json()["controller"]["detail"]["streams"] == 0, "the stream to stop")
        assert not server.db_path.exists(), "the server wrote a new file no one asked for"
    server.stop()
    server.start()
    with server.client() as c:
        mission = c.post("/v1/missions", json=_one_cell("fresh", 32, topologies=1))
        assert mission.status_code == 202
        assert wait_for(c, mission.json()["id"], ENDED, timeout_s=180)["state"] == "succeeded"


def test_run_exits_with_one_line_when_the_disk_fills(tmp_path):
    with small_fs(tmp_path / "disk", 24) as folder:
        spec = tmp_path / "m.yaml"
        spec.write_text(yaml.safe_dump(_one_cell("run-full", 40, topologies=12)))
        db_path = folder / "run.db"
        env = {k: v for k, v in os.environ.items() if not k.startswith(("AUVFLEET_", "RAY_"))}
        env["AUVFLEET_RENDER_IMAGES"] = "false"
        proc = subprocess.Popen([sys.executable, "-m", "services.cli.main", "run", str(spec), "--db", str(db_path),
                                 "--no-report"], cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True, start_new_session=True)
        try:
            def stored() -> bool:
                try:
                    return bool(_rows(db_path, "SELECT 1 FROM designs WHERE topologies_done >= 1"))
                except sqlite3.OperationalError:  # not created or migrated yet
                    return False

            _wait(lambda: stored() or proc.poll() is not None, "a topology stored")
            assert proc.poll() is None, proc.communicate()[1][-2000:]
            with full(folder):
                out, err = proc.communicate(timeout=180)  # never hangs
            assert proc.returncode == 1, err[-2000:]  # exit 1: the database cannot be written
            lines = [line for line in err.strip().splitlines() if line.strip()]
            assert lines[-1].startswith("auvfleet: error: the database cannot be written"), err[-2000:]
            assert "full" in lines[-1] and "Traceback" not in err
            assert _rows(db_path, "PRAGMA integrity_check") == [("ok",)]
            state = _rows(db_path, "SELECT state FROM missions")
            assert state == [("running",)], state  # consistent: a later run resumes it
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, 9)
                proc.wait()

