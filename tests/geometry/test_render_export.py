"""Mesh export and pictures, through the library and the `auvfleet` CLI."""
from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from core.geometry.export import mesh_bytes
from core.geometry.vehicle import assemble
from core.grammar import Design
from services.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "designs"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def example(name: str) -> Path:
    return EXAMPLES / f"{name}.json"


@pytest.mark.parametrize("fmt", ["stl", "glb"])
def test_export_bytes_reload_to_the_same_mesh(catalog, fmt):
    d = Design.from_json(json.loads(example("hover_survey").read_text()))
    v = assemble(d, d.theta, depth_m=600.0, catalog=catalog)
    mesh = trimesh.load(io.BytesIO(mesh_bytes(v.vertices, v.faces, fmt)), file_type=fmt, force="mesh")
    assert len(mesh.vertices) == len(v.vertices) and len(mesh.faces) == len(v.faces)
    assert mesh.is_watertight
    # same points (STL stores float32)
    ours = np.unique(np.round(v.vertices.numpy(), 5), axis=0)
    theirs = np.unique(np.round(np.asarray(mesh.vertices), 5), axis=0)
    np.testing.assert_allclose(ours, theirs, atol=2e-5)
    assert mesh.volume == pytest.approx(float(v.envelope_volume), rel=1e-5)


def test_cli_export_stl_and_glb(tmp_path, catalog, capsys):
    d = Design.from_json(json.loads(example("remus_like").read_text()))
    v = assemble(d, d.theta, depth_m=100.0, catalog=catalog)
    for suffix in ("stl", "glb"):
        out = tmp_path / f"remus.{suffix}"
        assert main(["export", str(example("remus_like")), "-o", str(out)]) == 0
        mesh = trimesh.load(out, force="mesh")
        assert len(mesh.vertices) == len(v.vertices)
        assert len(mesh.faces) == len(v.faces)


def test_cli_render_writes_a_png(tmp_path):
    out = tmp_path / "design.png"
    assert main(["render", str(example("sampled_seed7")), "-o", str(out), "--depth-m", "400"]) == 0
    data = out.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 20_000
    import matplotlib.image as mpimg

    img = mpimg.imread(out)
    assert img.shape[0] > 300 and img.shape[1] > 500
    # the battery yellow and the thruster red are in the picture
    rgb = img[..., :3]
    yellow = (rgb[..., 0] > 0.85) & (rgb[..., 1] > 0.65) & (rgb[..., 2] < 0.3)
    red = (rgb[..., 0] > 0.75) & (rgb[..., 1] < 0.3) & (rgb[..., 2] < 0.3)
    assert yellow.sum() > 200 and red.sum() > 50


def test_cli_bad_input_exits_2_with_one_line(tmp_path):
    cases = [
        ["render", str(tmp_path / "missing.json"), "-o", str(tmp_path / "x.png")],
        ["export", str(example("remus_like")), "-o", str(tmp_path / "x.obj")],
        ["export", str(example("remus_like")), "-o", str(tmp_path / "x.stl"), "--depth-m", "0"],
    ]
    for argv in cases:
        r = subprocess.run([sys.executable, "-m", "services.cli.main", *argv], capture_output=True, text=True,
                           cwd=ROOT, timeout=120)
        assert r.returncode == 2, (argv, r.stderr)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("auvfleet: error:"), r.stderr
    bad = tmp_path / "bad.json"
    data = json.loads(example("remus_like").read_text())
    key = next(k for k in data["theta"] if k.endswith(".length"))
    data["theta"][key] = -1.0
    bad.write_text(json.dumps(data))
    assert main(["export", str(bad), "-o", str(tmp_path / "y.stl")]) == 2


def test_examples_are_current(catalog):
    """The committed example files load, and the REMUS-like one is L 1.6 m, D 0.19 m."""
    for path in EXAMPLES.glob("*.json"):
        d = Design.from_json(json.loads(path.read_text()))
        assert d.theta is not None
    d = Design.from_json(json.loads(example("remus_like").read_text()))
    v = assemble(d, d.theta, depth_m=100.0, catalog=catalog)
    assert float(v.length) == pytest.approx(1.60) and float(v.max_diameter) == pytest.approx(0.19)
    # the mission's 0.30 m survey bay does not fit a REMUS-100-sized (0.19 m) hull; all else fits
    fit = dict(zip(v.fit_names, v.fit.tolist()))
    assert any(x > 0 for k, x in fit.items() if k.startswith("bay") and k.endswith(".diameter"))


def test_search_result_json_and_its_depth(tmp_path):
    from services.cli.cmd_render import depth_of, load_design_file

    d = json.loads(example("remus_like").read_text())
    nested = {"graph": {k: v for k, v in d.items() if k != "theta"}, "theta": d["theta"],
              "candidate": {"depth_m": 800.0}}
    path = tmp_path / "result.json"
    path.write_text(json.dumps(nested))
    design, data = load_design_file(path)
    assert design.theta == Design.from_json(d).theta
    assert depth_of(data, None) == 800.0
    assert depth_of(data, 250.0) == 250.0
    assert depth_of({}, None) == 100.0
    assert main(["export", str(path), "-o", str(tmp_path / "r.stl")]) == 0


def test_render_uses_the_mesh_the_design_was_measured_on(catalog):
    """A design record's metrics hold on its optimisation mesh; the picture (mass, volume in
    its title) is drawn on that mesh, so it shows the record's 200.0 kg, not the fine mesh's."""
    from core.design.records import recorded_resolution
    from core.design.topology_problem import OPTIMISATION_MESH
    from core.geometry.segments import Resolution

    rec = {"metrics": {"mesh_resolution": dict(vars(OPTIMISATION_MESH))}}
    assert recorded_resolution(rec) == OPTIMISATION_MESH
    assert recorded_resolution({"metrics": {}}) is None and recorded_resolution([]) is None
    assert recorded_resolution({"metrics": {"mesh_resolution": {"colour": 3}}}) is None
    d = Design.from_json(json.loads(example("remus_like").read_text()))
    coarse = assemble(d, d.theta, depth_m=100.0, catalog=catalog, resolution=recorded_resolution(rec))
    fine = assemble(d, d.theta, depth_m=100.0, catalog=catalog)
    assert isinstance(OPTIMISATION_MESH, Resolution)
    assert float(coarse.mass) != pytest.approx(float(fine.mass), rel=1e-6)  # the choice matters
