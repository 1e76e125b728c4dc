"""The paper's published figures (ICRA 2022, §V and Table II), for side-by-side comparison."""
from __future__ import annotations

HETEROGENEOUS_DAYS = 39.0
BEST_HOMOGENEOUS_DAYS = 44.0
BEST_HOMOGENEOUS = "10 × 400 kg"
LIGHTEST_1000M_HULL_KG = 145.0
SECONDS_PER_TOPOLOGY = 8.0  # on a 24-core Google Cloud N2, one core per search
FLEET_SOLVER_S = 1.0  # "less than a second"
LIBRARY_HOURS = 5.0  # "less than 5 hours on the 24-core machine"

# Table II: N -> (mass per vehicle kg, mission time days)
TABLE_II: dict[int, tuple[float, float]] = {
    1: (4000, 187.5), 2: (2000, 97.6), 3: (1333, 72.3), 4: (1000, 59.8), 5: (800, 49.5),
    6: (666, 49.0), 7: (571, 46.9), 8: (500, 45.3), 10: (400, 44.0), 12: (333, 49.2),
    14: (285, 49.1), 16: (250, 54.4), 18: (222, 57.5), 20: (200, 62.5), 22: (181, 68.3),
    24: (166, 76.1),
}
