"""Mission specs for the service tests: the paper's mission, and a tiny-budget one."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[2]


def paper_mission() -> dict[str, Any]:
    return yaml.safe_load((ROOT / "examples" / "paper_mission.yaml").read_text())


def tiny_mission(name: str = "tiny", *, topologies: int = 2, seed: int = 0, slsqp_max_iter: int = 100,
                 homogeneous_counts: list[int] | None = None, refine_top_k: int | None = None,
                 **overrides: Any) -> dict[str, Any]:
    """2 masses × 2 depths, a few topologies, few SLSQP iterations; the monotone-library step
    at the mission default unless `refine_top_k` is given (0 = no refine stage)."""
    m = paper_mission()
    m.update(
        name=name,
        depth_cutoffs_m=[600, 1000],
        mass_limits_kg=[500, 1000],
        homogeneous_counts=[4] if homogeneous_counts is None else homogeneous_counts,
        search={"topologies": topologies, "seed": seed, "slsqp_max_iter": slsqp_max_iter,
                **({} if refine_top_k is None else {"refine_top_k": refine_top_k})},
    )
    m.update(overrides)
    return m
