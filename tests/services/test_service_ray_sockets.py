"""The embedded Ray of `auvfleet serve` and `auvfleet run` listens on loopback only and
refuses a driver without its token (issue 14: anyone on the network could run code).

The listening TCP sockets of the whole process tree (the server, Ray's GCS, raylet,
agents and the worker running a design search) are read from /proc while a mission runs.
"""
from __future__ import annotations

import ipaddress
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from _service_missions import tiny_mission
from _service_server import ROOT, Server

pytestmark = [pytest.mark.timeout(300),
              pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux /proc")]

# Long enough to still be running while the sockets are read; cancelled or killed after.
LONG = {"topologies": 60, "homogeneous_counts": []}


def _tree(root: int) -> set[int]:
    """`root`, its descendants and every process of its session (Ray may re-parent)."""
    parent: dict[int, int] = {}
    session: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()  # after "pid (comm) "
        parent[int(entry)], session[int(entry)] = int(fields[1]), int(fields[3])
    tree = {root} | {pid for pid, sid in session.items() if sid == root}
    grew = True
    while grew:
        more = {pid for pid, ppid in parent.items() if ppid in tree} - tree
        tree |= more
        grew = bool(more)
    return tree


def _listening() -> dict[int, tuple[str, int]]:
    """Socket inode -> (address, port) of every TCP socket in LISTEN state."""
    found: dict[int, tuple[str, int]] = {}
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            cols = line.split()
            if cols[3] != "0A":  # TCP_LISTEN
                continue
            hex_ip, hex_port = cols[1].split(":")
            # Each 32-bit word is in host (little-endian) byte order.
            raw = b"".join(bytes.fromhex(hex_ip[i:i + 8])[::-1] for i in range(0, len(hex_ip), 8))
            found[int(cols[9])] = (str(ipaddress.ip_address(raw)), int(hex_port, 16))
    return found


def listeners(root: int) -> list[tuple[int, str, str, int]]:
    """(pid, command, address, port) of every listening TCP socket of `root`'s process tree."""
    sockets = _listening()
    out = []
    for pid in _tree(root):
        try:
            comm = Path(f"/proc/{pid}/comm").read_text().strip()
            fds = os.listdir(f"/proc/{pid}/fd")
        except OSError:
            continue  # exited meanwhile
        for fd in fds:
            try:
                link = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if link.startswith("socket:[") and int(link[8:-1]) in sockets:
                out.append((pid, comm, *sockets[int(link[8:-1])]))
    return out


def is_loopback(address: str) -> bool:
    ip = ipaddress.ip_address(address)
    mapped = getattr(ip, "ipv4_mapped", None)  # ::ffff:127.0.0.1 (a dual-stack socket)
    return (mapped or ip).is_loopback


def test_loopback_check_itself():
    assert is_loopback("127.0.0.1") and is_loopback("::1") and is_loopback("::ffff:127.0.0.1")
    assert not any(map(is_loopback, ("0.0.0.0", "::", "192.0.2.2", "::ffff:192.0.2.2")))
    with __import__("socket").socket() as s:  # the /proc reader sees a socket of this process
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        assert (os.getpid(), "127.0.0.1", port) in {(p, a, n) for p, _, a, n in listeners(os.getpid())}


def _running_worker(db_path: Path, mission_id: int | None = None) -> int | None:
    """The pid of a Ray worker running a design search of the mission, if any yet."""
    try:
        with sqlite3.connect(f"file:{db_path}?mode=ro", uri=True, timeout=5) as db:
            row = db.execute(
                "SELECT d.worker_pid FROM designs d JOIN design_tasks t ON d.id IN (t.design_id, t.search_design_id) "
                "WHERE (? IS NULL OR t.mission_id = ?) AND d.status = 'running' "
                "AND d.worker_pid IS NOT NULL", (mission_id, mission_id)).fetchone()
    except sqlite3.OperationalError:  # not created / migrated yet
        return None
    return row[0] if row else None


def _sample_while_a_design_runs(root: int, db_path: Path, mission_id: int | None, alive,
                                timeout_s: float = 180) -> tuple[list, int]:
    """Every listener seen until a design worker is running and listening (then once more)."""
    seen: set[tuple[int, str, str, int]] = set()
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and alive():
        seen |= set(listeners(root))
        worker = _running_worker(db_path, mission_id)
        if worker is not None and any(pid == worker for pid, *_ in seen):
            seen |= set(listeners(root))
            return sorted(seen), worker
        time.sleep(0.3)
    raise AssertionError(f"no design worker seen listening within {timeout_s} s; seen {sorted(seen)}")


def _check(seen: list, worker: int, extra_ports: tuple[int, ...] = ()) -> int:
    """Everything on loopback; the GCS, the raylet and the worker among them. -> GCS port."""
    exposed = [s for s in seen if not is_loopback(s[2])]
    assert not exposed, f"listening on a non-loopback address: {exposed}"
    commands = {comm for _, comm, _, _ in seen}
    assert {"gcs_server", "raylet"} <= commands, seen
    assert any(pid == worker for pid, *_ in seen), f"worker {worker} has no listener: {seen}"
    ports = {port for *_, port in seen}
    assert set(extra_ports) <= ports, (extra_ports, seen)
    return next(port for _, comm, _, port in seen if comm == "gcs_server")


def _intruder_is_refused(gcs_port: int) -> None:
    """A driver without the instance's token cannot join it, even from this machine."""
    # Single-machine mode, else ray.init rewrites 127.0.0.1 to this host's network IP.
    env = {**{k: v for k, v in os.environ.items() if not k.startswith("RAY_")},
           "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0"}
    for mode in ({"RAY_AUTH_MODE": "disabled"}, {"RAY_AUTH_MODE": "token", "RAY_AUTH_TOKEN": "0" * 64}):
        code = (f"import ray; ray.init(address='127.0.0.1:{gcs_port}', log_to_driver=False); "
                "print('JOINED', ray.cluster_resources())")
        r = subprocess.run([sys.executable, "-c", code], env={**env, **mode}, cwd=ROOT,
                           capture_output=True, text=True, timeout=90)
        assert r.returncode != 0 and "JOINED" not in r.stdout, (mode, r.stdout[-500:])
        assert "auth" in (r.stdout + r.stderr).lower(), (mode, r.stderr[-1500:])


def test_serve_embedded_ray_listens_on_loopback_only_and_needs_its_token(tmp_path):
    srv = Server(tmp_path / "sockets.db", tmp_path / "server.log").start()
    try:
        with srv.client() as c:
            r = c.post("/v1/missions", json=tiny_mission("sockets", seed=5, **LONG))
            assert r.status_code == 202, r.text
            mission_id = r.json()["id"]
            seen, worker = _sample_while_a_design_runs(
                srv.proc.pid, srv.db_path, mission_id, alive=lambda: srv.proc.poll() is None)
            gcs_port = _check(seen, worker, extra_ports=(srv.port,))
            _intruder_is_refused(gcs_port)
            c.post(f"/v1/missions/{mission_id}/cancel")
    finally:
        srv.stop()


def test_run_embedded_ray_listens_on_loopback_only(tmp_path):
    path = tmp_path / "long.yaml"
    path.write_text(yaml.safe_dump(tiny_mission("sockets-run", seed=6, **LONG)))
    db_path = tmp_path / "run.db"
    env = {k: v for k, v in os.environ.items() if not k.startswith(("AUVFLEET_", "RAY_"))}
    with open(tmp_path / "run.log", "wb") as log:
        proc = subprocess.Popen(
            [sys.executable, "-m", "services.cli.main", "run", str(path), "--db", str(db_path), "--no-report"],
            cwd=ROOT, env={**env, "AUVFLEET_RAY_NUM_CPUS": "2"}, stdout=log, stderr=subprocess.STDOUT,
            start_new_session=True)
    try:
        seen, worker = _sample_while_a_design_runs(proc.pid, db_path, None, alive=lambda: proc.poll() is None)
        _check(seen, worker)
    finally:
        for pid in _tree(proc.pid):  # `run`, its Ray daemons and workers
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        proc.wait(30)
