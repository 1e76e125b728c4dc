"""Records the design search yields (one per evaluated topology)."""
from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict


class TopologyRecord(BaseModel):
    """The outcome of optimising one topology.

    `design` is set only when this topology is a new best feasible design: it is
    the full design JSON (graph, θ, metrics, candidate record).
    """

    model_config = ConfigDict(frozen=True)

    index: int  # 0-based, in evaluation order
    budget: int  # topologies the search will evaluate at most
    topology_hash: str
    explanation: str  # e.g. "nose, 2 × hull, battery, bay, tail, main thruster t200"
    feasible: bool
    survey_rate_m2s: float | None = None
    objective: float | None = None
    max_violation: float | None = None
    iterations: int = 0
    nlopt_code: int | None = None
    wall_s: float = 0.0
    reason: str | None = None  # why infeasible, or the error
    best_so_far_m2s: float | None = None
    design: dict[str, Any] | None = None
    # Optional (design search): survey_rate_m2s above is r_survey, the area rate while
    # surveying (the fleet solver's rate); these are a_sortie / t_sortie (eq. 14's L_rate,
    # the paper's Fig. 3 "survey rate"), of this topology and of the best so far.
    sortie_rate_m2s: float | None = None
    best_sortie_rate_m2s: float | None = None
    # The design JSON of every feasible topology (not only a new best): the monotone-library
    # step (core.design.dominance) warm-starts from a cell's best K; workers keep those, not all.
    feasible_design: dict[str, Any] | None = None


def recorded_resolution(design_json: Any):  # noqa: ANN201
    """The mesh a design record's metrics hold on (`metrics.mesh_resolution` of the design
    JSON), so pictures and exported meshes match the record; None (the default mesh) if the
    record does not say."""
    from core.geometry.segments import Resolution

    metrics = design_json.get("metrics") if isinstance(design_json, dict) else None
    res = metrics.get("mesh_resolution") if isinstance(metrics, dict) else None
    if not isinstance(res, dict):
        return None
    try:
        return Resolution(**res)
    except (TypeError, ValueError):
        return None


def recorded_hull_rules(design_json: Any):  # noqa: ANN201
    """The hull rules a design record was sized with (`physics.hull` of the design JSON), so
    meshes, pictures and masses match the record; the paper preset's (long tube, flat caps,
    the rules of records made before the presets) if the record does not say."""
    from core.errors import InputError
    from core.physics import PAPER, HullRules

    physics = design_json.get("physics") if isinstance(design_json, dict) else None
    hull = physics.get("hull") if isinstance(physics, dict) else None
    if not isinstance(hull, dict):
        return PAPER.hull
    try:
        return HullRules(**hull)
    except (TypeError, InputError):
        return PAPER.hull
