"""Catalog: the packaged data validates, holds the documented figures, and bad files fail clearly."""
from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml
from pydantic import ValidationError

from core.catalog import DEFAULT_CATALOG_PATH, CatalogError, load_catalog
from core.errors import InputError


def _raw() -> dict:
    return yaml.safe_load(DEFAULT_CATALOG_PATH.read_text())


def _write(tmp_path: Path, data: dict, name: str = "cat.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data))
    return p


def test_default_catalog_figures():
    c = load_catalog()
    t200 = c.thruster("t200")
    assert t200.max_forward_n == pytest.approx(51, abs=1.5)
    assert t200.max_reverse_n == pytest.approx(40, abs=1.5)
    assert t200.max_power_w == pytest.approx(390)
    assert t200.mass_kg == pytest.approx(0.34, abs=0.01)
    assert t200.prop_diameter_m == pytest.approx(0.076)
    assert t200.disk_area_m2 == pytest.approx(math.pi * 0.038**2)
    assert len(c.thrusters) >= 2
    big = max(c.thrusters.values(), key=lambda t: t.max_forward_n)
    assert big.max_forward_n > 2 * t200.max_forward_n and big.mass_kg > t200.mass_kg
    bat = c.battery()
    assert bat.specific_energy_wh_per_kg == pytest.approx(180)
    al = c.hull_material()
    assert (al.density_kg_m3, al.yield_strength_pa, al.youngs_modulus_pa, al.poisson_ratio) == (
        2700.0, 276e6, 68.9e9, 0.33)
    assert "ti6al4v" in c.hull_materials
    assert c.fairing_material().thickness_m > 0
    bay = c.bay()
    assert bay.volume_m3 <= math.pi * (bay.diameter_m / 2) ** 2 * bay.length_m * (1 + 1e-6)


def test_every_entry_documents_its_source():
    c = load_catalog()
    for table in (c.thrusters, c.batteries, c.bays, c.hull_materials, c.fairing_materials):
        for entry in table.values():
            assert entry.source.strip() and entry.description.strip()


def test_catalog_is_frozen():
    c = load_catalog()
    with pytest.raises(ValidationError):
        c.thrusters["t200"].mass_kg = 1.0  # type: ignore[misc]


def test_version_is_a_content_hash(tmp_path):
    c = load_catalog()
    assert len(c.version) == 64 and int(c.version, 16) >= 0
    # Same content, different formatting/comments -> same version.
    same = load_catalog(_write(tmp_path, _raw(), "same.yaml"))
    assert same.version == c.version
    changed = _raw()
    changed["thrusters"]["t200"]["mass_kg"] = 0.35
    assert load_catalog(_write(tmp_path, changed, "changed.yaml")).version != c.version


@pytest.mark.parametrize(
    "table,entry,field,value",
    [
        ("thrusters", "t200", "mass_kg", -0.3),
        ("thrusters", "t500", "max_forward_n", 0.0),
        ("batteries", "li_ion", "density_kg_m3", float("nan")),
        ("hull_materials", "al6061_t6", "poisson_ratio", 0.6),
        ("fairing_materials", "gfrp", "thickness_m", "thick"),
        ("bays", "electronics_sonar", "diameter_m", -1),
    ],
)
def test_bad_value_names_file_entry_field(tmp_path, table, entry, field, value):
    data = _raw()
    data[table][entry][field] = value
    p = _write(tmp_path, data)
    with pytest.raises(CatalogError) as ei:
        load_catalog(p)
    msg = str(ei.value)
    assert str(p) in msg and f"{table}.{entry}" in msg and field in msg
    assert isinstance(ei.value, InputError) and isinstance(ei.value, ValueError)
    assert ei.value.entry == f"{table}.{entry}" and ei.value.catalog_field == field


def test_unknown_field_is_rejected(tmp_path):
    data = _raw()
    data["thrusters"]["t200"]["colour"] = "blue"
    p = _write(tmp_path, data)
    with pytest.raises(CatalogError, match=r"thrusters\.t200.*colour"):
        load_catalog(p)


def test_missing_field_is_rejected(tmp_path):
    data = _raw()
    del data["batteries"]["li_ion"]["specific_energy_wh_per_kg"]
    with pytest.raises(CatalogError, match=r"batteries\.li_ion.*specific_energy_wh_per_kg"):
        load_catalog(_write(tmp_path, data))


def test_inconsistent_entries_are_rejected(tmp_path):
    data = _raw()
    data["thrusters"]["t200"]["prop_diameter_m"] = 0.2  # bigger than its nozzle
    with pytest.raises(CatalogError, match=r"thrusters\.t200.*prop_diameter_m"):
        load_catalog(_write(tmp_path, data, "a.yaml"))
    data = _raw()
    data["bays"]["electronics_sonar"]["volume_m3"] = 1.0  # cannot fit its cylinder
    with pytest.raises(CatalogError, match=r"bays\.electronics_sonar.*volume"):
        load_catalog(_write(tmp_path, data, "b.yaml"))


def test_dangling_default_is_rejected(tmp_path):
    data = _raw()
    data["defaults"]["main_thruster"] = "t9000"
    with pytest.raises(CatalogError, match=r"t9000"):
        load_catalog(_write(tmp_path, data))


def test_unreadable_or_malformed_file(tmp_path):
    with pytest.raises(CatalogError, match="cannot read"):
        load_catalog(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("thrusters: [unclosed\n")
    with pytest.raises(CatalogError, match="YAML"):
        load_catalog(bad)
    scalar = tmp_path / "scalar.yaml"
    scalar.write_text("42\n")
    with pytest.raises(CatalogError, match="mapping"):
        load_catalog(scalar)


def test_unknown_model_lookup():
    with pytest.raises(InputError, match=r"t9000.*t200"):
        load_catalog().thruster("t9000")
