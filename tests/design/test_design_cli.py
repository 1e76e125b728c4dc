"""`auvfleet design` end to end (a one-topology search)."""
from __future__ import annotations

import json

from services.cli.main import main


def test_design_cli_writes_the_best_design(tmp_path, capsys):
    out = tmp_path / "design.json"
    rc = main(["design", "--mission", "examples/paper_mission.yaml", "--mass", "500", "--depth", "600",
               "--topologies", "1", "--slsqp-max-iter", "150", "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert "1/1 topologies" in err and "ETA" in err and "best survey rate" in err
    d = json.loads(out.read_text())
    assert d["candidate"]["depth_m"] == 600 and d["candidate"]["mass_kg"] <= 500
    assert d["theta"] and d["metrics"]["t_survey_s"] > 0


def test_design_cli_impossible_mission_exits_nonzero(tmp_path, capsys):
    rc = main(["design", "--mission", "examples/paper_mission.yaml", "--mass", "5", "--depth", "1000",
               "-o", str(tmp_path / "x.json")])
    assert rc == 2
    assert "cannot carry a 1000 m hull" in capsys.readouterr().err
    assert not (tmp_path / "x.json").exists()


def test_design_cli_bad_mission_field(tmp_path, capsys):
    bad = tmp_path / "m.yaml"
    bad.write_text(open("examples/paper_mission.yaml").read() + "\ncolour: red\n")
    rc = main(["design", "--mission", str(bad), "--mass", "500", "--depth", "600", "-o", str(tmp_path / "x.json")])
    assert rc == 2 and "colour" in capsys.readouterr().err
