"""One value for each physical and unit constant (docs/model.md §Constants)."""
from __future__ import annotations

G = 9.80665  # m/s², standard gravity
SEAWATER_DENSITY = 1027.0  # kg/m³, Table I's ρ: the default (a mission gives its own)
SEAWATER_KINEMATIC_VISCOSITY = 1.19e-6  # m²/s, 15 °C, 35 g/kg (ITTC 2011 fresh/sea water tables)
DAY_S = 86_400.0  # s per day
MAX_DEPTH_M = 11_000.0  # deepest depth rating accepted (Challenger Deep is about 10 935 m)

__all__ = ["DAY_S", "G", "MAX_DEPTH_M", "SEAWATER_DENSITY", "SEAWATER_KINEMATIC_VISCOSITY"]
