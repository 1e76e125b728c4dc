"""Mission spec (Table I) and, in energy.py, the per-vehicle mission model."""
from core.mission.spec import (
    BinDemand,
    DepthBin,
    Mission,
    SearchBudget,
    load_mission,
    mission_from_dict,
)

__all__ = ["BinDemand", "DepthBin", "Mission", "SearchBudget", "load_mission", "mission_from_dict"]
