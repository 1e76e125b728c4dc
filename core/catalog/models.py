"""The component catalog as validated records (pydantic v2, frozen, no extra fields)."""
from __future__ import annotations

import hashlib
import json
import math
from functools import cached_property
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, model_validator

from core.errors import InputError

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
Fraction = Annotated[float, Field(gt=0, le=1, allow_inf_nan=False)]


class _Record(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class _Entry(_Record):
    description: str = Field(min_length=1)
    source: str = Field(min_length=1)


class ThrusterModel(_Entry):
    """A thruster class: mass, displacement, disk and thrust limits."""

    mass_kg: Positive
    volume_m3: Positive  # displaced volume
    prop_diameter_m: Positive
    body_length_m: Positive
    body_diameter_m: Positive
    max_forward_n: Positive
    max_reverse_n: Positive  # magnitude; reverse thrust is −max_reverse_n
    max_power_w: Positive
    voltage_v: Positive

    @property
    def disk_area_m2(self) -> float:
        return math.pi * (self.prop_diameter_m / 2.0) ** 2

    @model_validator(mode="after")
    def _propeller_inside_body(self) -> ThrusterModel:
        if self.prop_diameter_m > self.body_diameter_m:
            raise ValueError("prop_diameter_m must not exceed body_diameter_m")
        return self


class BatteryModel(_Entry):
    """A parametric battery module: pack-level specific energy and density."""

    specific_energy_wh_per_kg: Positive
    density_kg_m3: Positive
    diameter_fraction: Fraction  # module diameter / smaller inner diameter of its segment


class BayModel(_Entry):
    """The electronics + sonar bay (a rigid cylinder of fixed size)."""

    mass_kg: Positive
    volume_m3: Positive
    length_m: Positive
    diameter_m: Positive

    @model_validator(mode="after")
    def _volume_fits_envelope(self) -> BayModel:
        envelope = math.pi * (self.diameter_m / 2.0) ** 2 * self.length_m
        if self.volume_m3 > envelope * (1.0 + 1e-6):
            raise ValueError(
                f"volume_m3 {self.volume_m3:g} exceeds the cylinder envelope "
                f"pi (d/2)^2 L = {envelope:g} m^3"
            )
        return self


class HullMaterial(_Entry):
    """Pressure-hull material (docs/model.md §Pressure hull)."""

    density_kg_m3: Positive
    yield_strength_pa: Positive
    youngs_modulus_pa: Positive
    poisson_ratio: Annotated[float, Field(gt=0, lt=0.5, allow_inf_nan=False)]


class FairingMaterial(_Entry):
    """Free-flooding nose/tail fairing: a shell of fixed thickness."""

    density_kg_m3: Positive
    thickness_m: Positive


class CatalogDefaults(_Record):
    hull_material: str
    fairing_material: str
    battery: str
    bay: str
    main_thruster: str


class Catalog(_Record):
    """Every component the grammar can place, plus materials."""

    thrusters: dict[str, ThrusterModel] = Field(min_length=1)
    batteries: dict[str, BatteryModel] = Field(min_length=1)
    bays: dict[str, BayModel] = Field(min_length=1)
    hull_materials: dict[str, HullMaterial] = Field(min_length=1)
    fairing_materials: dict[str, FairingMaterial] = Field(min_length=1)
    defaults: CatalogDefaults

    @model_validator(mode="after")
    def _defaults_exist(self) -> Catalog:
        d = self.defaults
        for field, table in (
            ("hull_material", self.hull_materials),
            ("fairing_material", self.fairing_materials),
            ("battery", self.batteries),
            ("bay", self.bays),
            ("main_thruster", self.thrusters),
        ):
            value = getattr(d, field)
            if value not in table:
                raise ValueError(
                    f"defaults.{field} = {value!r} is not one of {sorted(table)}"
                )
        return self

    @cached_property
    def version(self) -> str:
        """sha256 hex of the catalog content (comments and key order ignored)."""
        blob = json.dumps(self.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()

    # Convenience look-ups naming the missing id and the allowed ones.
    def thruster(self, model: str) -> ThrusterModel:
        return _lookup(self.thrusters, model, "thruster model")

    def battery(self, model: str | None = None) -> BatteryModel:
        return _lookup(self.batteries, model or self.defaults.battery, "battery model")

    def bay(self, model: str | None = None) -> BayModel:
        return _lookup(self.bays, model or self.defaults.bay, "bay model")

    def hull_material(self, name: str | None = None) -> HullMaterial:
        return _lookup(self.hull_materials, name or self.defaults.hull_material, "hull material")

    def fairing_material(self, name: str | None = None) -> FairingMaterial:
        return _lookup(
            self.fairing_materials, name or self.defaults.fairing_material, "fairing material"
        )


def _lookup(table: dict, key: str, what: str):
    try:
        return table[key]
    except KeyError:
        raise InputError(what, f"unknown {what} {key!r}; allowed: {sorted(table)}") from None
