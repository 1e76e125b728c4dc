"""The survey mission: Table I constants, the design-library grid and the depth demand.

A mission is read from YAML (or JSON) with `load_mission`. Units follow the field
names (km, h, km² at the edge); the helpers below give SI values.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from core.errors import InputError

# Relative tolerance when comparing depths and area totals given in the file.
_REL_TOL = 1e-9


@dataclass(frozen=True)
class DepthBin:
    """Seafloor area between two depths (SI): the demand Â_k of eq. (20)."""

    lo_m: float
    hi_m: float
    area_m2: float


def _subject(what: str) -> str:
    return f"{what} " if what else ""


def _finite(value: float, what: str = "") -> float:
    if not math.isfinite(value):
        raise ValueError(f"{_subject(what)}must be a finite number, got {value}")
    return value


def _positive(value: float, what: str = "") -> float:
    _finite(value, what)
    if value <= 0:
        raise ValueError(f"{_subject(what)}must be > 0, got {value}")
    return value


def _non_negative(value: float, what: str = "") -> float:
    _finite(value, what)
    if value < 0:
        raise ValueError(f"{_subject(what)}must be >= 0, got {value}")
    return value


class SearchBudget(BaseModel):
    """Budget of the random topology search (one per library design)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    topologies: int = Field(ge=1, description="topologies evaluated per design, >= 1")
    seed: int = Field(ge=0, description="mission seed, >= 0")
    slsqp_max_iter: int = Field(ge=1, description="SLSQP iterations per topology, >= 1")
    wall_time_s: float | None = Field(default=None, description="optional wall-clock budget per design (s), > 0")

    @field_validator("wall_time_s")
    @classmethod
    def _wall_time(cls, v: float | None) -> float | None:
        return None if v is None else _positive(v)


class BinDemand(BaseModel):
    """One bar of a bathymetry histogram: area between lo_m and hi_m."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    lo_m: float
    hi_m: float
    area_km2: float

    @field_validator("lo_m")
    @classmethod
    def _lo(cls, v: float) -> float:
        return _non_negative(v)

    @field_validator("hi_m")
    @classmethod
    def _hi(cls, v: float, info) -> float:
        _positive(v)
        lo = info.data.get("lo_m")
        if lo is not None and v <= lo:
            raise ValueError(f"must be > lo_m ({lo}), got {v}")
        return v

    @field_validator("area_km2")
    @classmethod
    def _area(cls, v: float) -> float:
        return _non_negative(v)


class Mission(BaseModel):
    """Table I of the paper plus the library grid (issue 4 item 1)."""

    model_config = ConfigDict(
        frozen=True, extra="forbid", validate_by_name=True, validate_by_alias=True, serialize_by_alias=True
    )

    name: str = Field(min_length=1)
    seawater_density_kg_m3: float
    survey_area_km2: float
    depth_range_m: tuple[float, float]
    depth_cutoffs_m: tuple[float, ...]
    fleet_mass_kg: float
    transit_distance_km: float
    charge_time_h: float
    propulsion_efficiency: float
    core_power_w: float
    sonar_power_w: float
    sonar_swath_m: float
    swath_overlap: float
    usable_battery_fraction: float
    mass_limits_kg: tuple[float, ...]
    homogeneous_counts: tuple[int, ...]
    search: SearchBudget
    drag_model: Literal["paper", "calibrated"] = "paper"
    # A bathymetry histogram replacing the uniform slope; YAML key `depth_bins`
    # (the attribute has another name because `depth_bins()` is the method below).
    bin_demand: tuple[BinDemand, ...] | None = Field(default=None, alias="depth_bins")

    # --- validators (fields are validated in declaration order) -------------
    @field_validator("seawater_density_kg_m3", "survey_area_km2", "fleet_mass_kg", "sonar_swath_m")
    @classmethod
    def _positive_fields(cls, v: float, info) -> float:
        return _positive(v)

    @field_validator("transit_distance_km", "charge_time_h", "core_power_w", "sonar_power_w")
    @classmethod
    def _non_negative_fields(cls, v: float, info) -> float:
        return _non_negative(v)

    @field_validator("propulsion_efficiency", "usable_battery_fraction")
    @classmethod
    def _fraction(cls, v: float, info) -> float:
        _finite(v)
        if not 0 < v <= 1:
            raise ValueError(f"must be in (0, 1], got {v}")
        return v

    @field_validator("swath_overlap")
    @classmethod
    def _overlap(cls, v: float) -> float:
        _finite(v)
        if not 0 <= v < 1:
            raise ValueError(f"must be in [0, 1), got {v}")
        return v

    @field_validator("depth_range_m")
    @classmethod
    def _depth_range(cls, v: tuple[float, float]) -> tuple[float, float]:
        lo, hi = v
        _non_negative(lo, "depth_range_m[0]")
        _positive(hi, "depth_range_m[1]")
        if hi <= lo:
            raise ValueError(f"must be [shallow, deep] with shallow < deep, got {list(v)}")
        return v

    @field_validator("depth_cutoffs_m")
    @classmethod
    def _cutoffs(cls, v: tuple[float, ...], info) -> tuple[float, ...]:
        if not v:
            raise ValueError("must list at least one depth")
        for c in v:
            _finite(c, "each cutoff")
        if any(b <= a for a, b in zip(v, v[1:])):
            raise ValueError(f"must be strictly increasing, got {list(v)}")
        rng = info.data.get("depth_range_m")
        if rng is not None:
            lo, hi = rng
            if v[0] <= lo or v[-1] > hi:
                raise ValueError(f"must lie in ({lo}, {hi}], got {list(v)}")
            if not math.isclose(v[-1], hi, rel_tol=_REL_TOL):
                raise ValueError(f"the last cutoff must equal depth_range_m[1] = {hi}, got {v[-1]}")
        return v

    @field_validator("mass_limits_kg")
    @classmethod
    def _mass_limits(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if not v:
            raise ValueError("must list at least one mass")
        for m in v:
            _positive(m, "each mass limit")
        if any(b <= a for a, b in zip(v, v[1:])):
            raise ValueError(f"must be strictly increasing, got {list(v)}")
        return v

    @field_validator("homogeneous_counts")
    @classmethod
    def _counts(cls, v: tuple[int, ...]) -> tuple[int, ...]:
        if any(n < 1 for n in v):
            raise ValueError(f"must be integers >= 1, got {list(v)}")
        if any(b <= a for a, b in zip(v, v[1:])):
            raise ValueError(f"must be strictly increasing, got {list(v)}")
        return v

    @field_validator("bin_demand")
    @classmethod
    def _bins(cls, v: tuple[BinDemand, ...] | None, info) -> tuple[BinDemand, ...] | None:
        if v is None:
            return v
        if not v:
            raise ValueError("when given, must list at least one bin")
        if any(b.lo_m < a.hi_m for a, b in zip(v, v[1:])):
            raise ValueError("must be sorted by depth and must not overlap")
        rng = info.data.get("depth_range_m")
        if rng is not None:
            lo, hi = rng
            if v[0].lo_m < lo or v[-1].hi_m > hi * (1 + _REL_TOL):
                raise ValueError(f"must lie inside depth_range_m [{lo}, {hi}]")
        total = sum(b.area_km2 for b in v)
        area = info.data.get("survey_area_km2")
        if area is not None and not math.isclose(total, area, rel_tol=1e-6):
            raise ValueError(f"areas sum to {total} km2 but survey_area_km2 is {area}")
        return v

    # --- SI helpers ----------------------------------------------------------
    @property
    def charge_time_s(self) -> float:
        return self.charge_time_h * 3600.0

    @property
    def transit_distance_m(self) -> float:
        return self.transit_distance_km * 1000.0

    @property
    def survey_area_m2(self) -> float:
        return self.survey_area_km2 * 1e6

    @property
    def full_depth_m(self) -> float:
        """Depth rating a vehicle needs to reach every bin."""
        return self.depth_bins()[-1].hi_m

    def depth_bins(self) -> list[DepthBin]:
        """Demand per depth bin, shallowest first.

        Default: a uniform slope over depth_range_m cut at depth_cutoffs_m, so each
        bin's area is proportional to its depth interval (paper §IV-B: 1000 km² each).
        """
        if self.bin_demand is not None:
            return [DepthBin(b.lo_m, b.hi_m, b.area_km2 * 1e6) for b in self.bin_demand]
        lo, hi = self.depth_range_m
        edges = (lo, *self.depth_cutoffs_m)
        return [
            DepthBin(a, b, self.survey_area_m2 * (b - a) / (hi - lo))
            for a, b in zip(edges, edges[1:])
        ]

    def library_grid(self) -> list[tuple[float, float]]:
        """(mass limit kg, depth rating m) of every library design."""
        return [(m, d) for d in self.depth_cutoffs_m for m in self.mass_limits_kg]

    def homogeneous_grid(self) -> list[tuple[int, float, float]]:
        """(N, mass per vehicle kg, depth m) of the Table II baseline designs."""
        return [(n, self.fleet_mass_kg / n, self.full_depth_m) for n in self.homogeneous_counts]


def _location(err: dict[str, Any]) -> str:
    parts = [str(p) for p in err.get("loc", ())]
    return ".".join(parts) or "mission"


def mission_from_dict(data: Any, source: str | None = None) -> Mission:
    """Validate a mapping as a Mission; errors are InputError naming the field."""
    where = f"{source}: " if source else ""
    if not isinstance(data, dict):
        raise InputError(f"{where}mission", "must be a mapping of Table I fields")
    try:
        return Mission.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        msg = str(err.get("msg", "invalid")).removeprefix("Value error, ")
        raise InputError(f"{where}{_location(err)}", msg) from None


def load_mission(path: str | Path) -> Mission:
    """Read a mission from a YAML or JSON file."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise InputError("mission", f"cannot read {p}: {exc.strerror or exc}") from None
    try:
        data = json.loads(text) if p.suffix.lower() == ".json" else yaml.safe_load(text)
    except (yaml.YAMLError, json.JSONDecodeError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else "parse error"
        raise InputError(str(p), f"not valid {'JSON' if p.suffix.lower() == '.json' else 'YAML'}: {first}") from None
    return mission_from_dict(data, source=str(p))
