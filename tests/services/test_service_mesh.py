"""One mesh of a stored design (core.design.record_vehicle): what GET /v1/designs/{id}/mesh
serves (made by the worker) and what `auvfleet export` writes from the same design JSON are
the same bytes, STL and GLB (same depth rating, mesh resolution, hull rules and writer)."""
from __future__ import annotations

import json

import pytest
from _service_missions import tiny_mission
from _service_server import Server, wait_for

from core.design.record_vehicle import RecordedVehicle
from core.design.records import DesignRecord
from services.cli.main import main

pytestmark = pytest.mark.timeout(600)
DONE = ("succeeded", "failed", "cancelled")


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("mesh")
    srv = Server(tmp / "mesh.db", tmp / "server.log").start()
    yield srv
    srv.stop()


def test_the_served_mesh_is_the_exported_mesh(server, tmp_path, capsys):
    with server.client() as c:
        r = c.post("/v1/missions", json=tiny_mission("mesh"))
        assert r.status_code == 202, r.text
        detail = wait_for(c, r.json()["id"], DONE, timeout_s=400)
        assert detail["state"] == "succeeded", (detail.get("reason"), server.log())
        items = c.get(f"/v1/missions/{detail['id']}/designs").json()["items"]
        ids = sorted({d["design"]["id"] for d in items})
        stored = {i: c.get(f"/v1/designs/{i}").json() for i in ids}
        served = {(i, fmt): c.get(f"/v1/designs/{i}/mesh", params={"format": fmt})
                  for i in ids for fmt in ("stl", "glb") if stored[i]["status"] == "succeeded"}
    assert served, "the tiny mission should store at least one design"
    for (i, fmt), response in served.items():
        assert response.status_code == 200, response.text
        path = tmp_path / f"design-{i}.json"
        path.write_text(json.dumps(stored[i]["design"]))
        out = tmp_path / f"design-{i}.{fmt}"
        assert main(["export", str(path), "-o", str(out)]) == 0
        assert out.read_bytes() == response.content, (i, fmt)
        record = DesignRecord.model_validate(stored[i]["design"])
        assert RecordedVehicle.of(record).mesh(fmt) == response.content
        assert record.candidate.depth_m == stored[i]["depth_m"] or record.inherited_from is not None
    capsys.readouterr()
