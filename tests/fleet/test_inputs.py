"""Bad input gives one clear error naming the field; impossible missions say why."""
from __future__ import annotations

import json
import math

import pytest

from core.errors import InfeasibleError, InputError
from core.fleet import Candidate, load_library, parse_library, solve_fleet
from core.fleet.homogeneous import homogeneous_table
from core.mission.spec import DepthBin

DAY = 86400.0
BINS = [DepthBin(200, 400, 1e9), DepthBin(400, 600, 1e9)]


def cand(i="a", **kw):
    base = dict(id=i, mass_kg=300.0, depth_m=600.0, survey_rate_m2s=200.0, t_survey_s=2 * DAY, t_transit_s=DAY)
    base.update(kw)
    return base


def test_empty_library():
    with pytest.raises(InputError, match="empty"):
        solve_fleet([], BINS, 1000, DAY)
    with pytest.raises(InputError, match="library: is empty"):
        parse_library([])


def test_no_full_depth_candidate():
    with pytest.raises(InfeasibleError, match=r"no candidate is rated for the deepest bin \(400-600 m\).*400 m"):
        solve_fleet([Candidate(**cand(depth_m=400.0))], BINS, 1000, DAY)


def test_budget_below_the_lightest_vehicle():
    with pytest.raises(InfeasibleError, match=r"budget 100 kg is below the lightest candidate \('a', 300 kg\)"):
        solve_fleet([Candidate(**cand())], BINS, 100, DAY)


def test_full_depth_vehicle_too_heavy():
    lib = [Candidate(**cand("light", depth_m=400.0, mass_kg=100.0)), Candidate(**cand("deep", mass_kg=900.0))]
    with pytest.raises(InfeasibleError, match=r"lightest full-depth candidate 'deep' weighs 900 kg"):
        solve_fleet(lib, BINS, 500, DAY)


def test_full_depth_vehicle_cannot_survey():
    lib = [Candidate(**cand("shallow", depth_m=400.0)), Candidate(**cand("deep", t_survey_s=-5.0))]
    with pytest.raises(InfeasibleError, match=r"no usable candidate is rated for the deepest bin.*t_survey_s = -5"):
        solve_fleet(lib, BINS, 1000, DAY)


@pytest.mark.parametrize("field", ["mass_kg", "depth_m", "survey_rate_m2s", "t_survey_s", "t_transit_s"])
def test_nan_fields(field):
    with pytest.raises(InputError, match=rf"library\[1\] \(id 'b'\)\.{field}: must be a finite number"):
        parse_library([cand("a"), cand("b", **{field: math.nan})])
    with pytest.raises(InputError, match=field):
        Candidate(**cand(**{field: math.inf}))


@pytest.mark.parametrize("entry, match", [
    ({k: v for k, v in cand().items() if k != "depth_m"}, r"library\[0\] \(id 'a'\)\.depth_m: missing"),
    (cand(mass_kg=-1.0), r"mass_kg: must be > 0, got -1"),
    (cand(mass_kg="heavy"), r"mass_kg: must be a number"),
    (cand(t_transit_s=-1.0), r"t_transit_s: must be >= 0"),
    (cand(id=""), r"library\[0\]\.id: must be a non-empty string"),
    ("not an object", r"library\[0\]\.candidate: must be an object"),
])
def test_malformed_entries(entry, match):
    with pytest.raises(InputError, match=match):
        parse_library([entry])


def test_duplicate_id_and_bad_files(tmp_path):
    with pytest.raises(InputError, match=r"library\[1\] \(id 'a'\)\.id: duplicate id 'a' \(also library\[0\]\)"):
        parse_library([cand("a"), cand("a")])
    p = tmp_path / "lib.json"
    p.write_text("{not json")
    with pytest.raises(InputError, match="not valid JSON"):
        load_library(p)
    p.write_text(json.dumps({"id": "a"}))
    with pytest.raises(InputError, match="must be a JSON list"):
        load_library(p)
    with pytest.raises(InputError, match="cannot read"):
        load_library(tmp_path / "missing.json")


def test_extra_fields_are_allowed(tmp_path):
    p = tmp_path / "lib.json"
    p.write_text(json.dumps([dict(cand(), v_survey=1.2, battery_wh=5000)]))
    assert load_library(p)[0].mass_kg == 300.0


@pytest.mark.parametrize("kwargs, match", [
    (dict(mass_budget_kg=math.nan), "mass_budget_kg: must be a finite number"),
    (dict(mass_budget_kg=-5.0), "mass_budget_kg: must be > 0"),
    (dict(charge_time_s=-1.0), "charge_time_s: must be >= 0"),
    (dict(bins=[]), "bins: is empty"),
    (dict(bins=[DepthBin(200, 400, -1.0)]), r"bins\[0\]\.area_m2: must be >= 0"),
    (dict(bins=[DepthBin(400, 600, 1e9), DepthBin(200, 400, 1e9)]), "sorted shallowest first"),
    (dict(bins=[DepthBin(200, 400, math.nan)]), r"bins\[0\]\.area_m2: must be a finite number"),
    (dict(bins=[DepthBin(200, 400, 0.0)]), "total area must be > 0"),
])
def test_bad_problem_arguments(kwargs, match):
    args = dict(candidates=[Candidate(**cand())], bins=BINS, mass_budget_kg=1000.0, charge_time_s=DAY)
    args.update(kwargs)
    with pytest.raises(InputError, match=match):
        solve_fleet(**args)


def test_unusable_candidates_are_excluded_with_reasons():
    lib = [Candidate(**cand("ok")), Candidate(**cand("shallow", depth_m=150.0)),
           Candidate(**cand("flat", t_survey_s=0.0)), Candidate(**cand("huge", mass_kg=5000.0)),
           Candidate(**cand("idle", survey_rate_m2s=0.0))]
    sol = solve_fleet(lib, BINS, 1000, DAY)
    reasons = {x.design_id: x.reason for x in sol.excluded}
    assert set(reasons) == {"shallow", "flat", "huge", "idle"}
    assert "shallower than the shallowest bin (200-400 m)" in reasons["shallow"]
    assert "t_survey_s = 0 <= 0" in reasons["flat"]
    assert "exceeds the fleet budget 1000 kg" in reasons["huge"]
    assert "surveys nothing" in reasons["idle"]
    assert set(sol.counts) == {"ok"}


def test_homogeneous_table_rows_explain_infeasible_designs():
    deep = Candidate(**cand("deep", mass_kg=490.0))
    shallow = Candidate(**cand("shallow", depth_m=400.0, mass_kg=240.0))
    fat = Candidate(**cand("fat", mass_kg=400.0))
    rows = homogeneous_table({2: deep, 4: shallow, 3: fat, 5: None}, BINS, 1000, DAY)
    assert [r.n for r in rows] == [2, 3, 4, 5]
    assert rows[0].mission_time_s is not None
    assert "weighs 400 kg > 333.333 kg" in rows[1].reason
    assert "not full depth" in rows[2].reason
    assert rows[3].reason == "no design for this mass"
    with pytest.raises(InputError, match="keys must be vehicle counts"):
        homogeneous_table({0: deep}, BINS, 1000, DAY)


def test_mappings_are_accepted_like_records():
    """The service passes candidate records from design JSON (dicts with extra keys)."""
    entries = [dict(cand("a"), v_survey=1.0), dict(cand("b", depth_m=400.0, mass_kg=150.0), battery_wh=1.0)]
    bins = [{"lo_m": b.lo_m, "hi_m": b.hi_m, "area_m2": b.area_m2} for b in BINS]
    from_dicts = solve_fleet(entries, bins, 1000, DAY)
    from_records = solve_fleet([Candidate.from_mapping(e) for e in entries], BINS, 1000, DAY)
    assert from_dicts.mission_time_s == from_records.mission_time_s
    assert from_dicts.counts == from_records.counts


def test_too_many_candidates_is_refused_not_hung():
    lib = [Candidate(**cand(f"c{i}")) for i in range(5001)]
    with pytest.raises(InputError, match="at most 5000 candidates"):
        solve_fleet(lib, BINS, 1000, DAY)
