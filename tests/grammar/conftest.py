from __future__ import annotations

import pytest

from core.grammar import sample_design

N_SAMPLES = 1000

# The paper's Fig. 2: a propeller-driven AUV in 7 rule applications.
FIG2_STEPS = [
    ("make_vehicle", 0),   # VEHICLE -> nose(1) -> BODY(2) -> TAIL(3)
    ("end_body", 2),       # BODY -> HULL(4)
    ("hull_segment", 4),   # HULL -> hull(5) contains SLOT(6)
    ("add_battery", 6),    # SLOT -> battery(7), SLOT(8)
    ("add_bay", 8),        # SLOT -> bay(9), SLOT(10)
    ("end_contents", 10),  # SLOT -> nothing
    ("main_t200", 3),      # TAIL -> tail(11) mount thruster(12)
]


@pytest.fixture
def fig2() -> list[tuple[str, int]]:
    return list(FIG2_STEPS)


@pytest.fixture(scope="session")
def samples():
    return [sample_design(seed) for seed in range(N_SAMPLES)]
