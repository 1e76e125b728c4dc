"""Fleet solver (Alg. 1, exact) against brute force on the same instances.

    .venv/bin/python benchmarks/bench_fleet.py [--random N] [--repeat R] [--seed S]

1. the paper-like instance: examples/library_example.json (24 designs) × the Table I
   mission (4 bins);
2. N random 24-candidate × 4-bin instances from a first-order vehicle model;
3. 200 candidates × 10 bins, solver only (brute force is out of reach).
Solver times are the best of R runs; brute force runs once.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from core.fleet import Candidate, load_library, solve_fleet
from core.fleet.brute import brute_force
from core.mission import load_mission
from core.mission.spec import DepthBin

ROOT = Path(__file__).resolve().parents[1]
DAY = 86400.0


def model_candidate(cid: str, mass: float, depth: float, rng: np.random.Generator) -> Candidate:
    """A plausible design: hull mass grows with depth, the rest is battery (150 Wh/kg)."""
    hull = 145 * (mass / 200) ** (2 / 3) * (depth / 1000) ** 0.9
    battery_wh = 150 * (mass - hull - 15 - 0.04 * mass) * rng.uniform(0.85, 1.15)
    drag = 0.5 * 1027 * 0.8 * 0.06 * (mass / 200) ** (2 / 3) / 0.5  # W/(m/s)^3
    v_s, v_t = rng.uniform(0.9, 1.6), rng.uniform(0.9, 1.8)
    t_transit = 2 * 100e3 / v_t
    e_survey = 0.8 * battery_wh * 3600 - (drag * v_t**3 + 8) * t_transit
    return Candidate(cid, mass, depth, v_s * 400 * 0.5, e_survey / (drag * v_s**3 + 78), t_transit)


def random_instance(seed: int, n: int, k: int):
    """n designs at random masses (log-uniform 150-2000 kg) and ratings (the k cutoffs)."""
    rng = np.random.default_rng(seed)
    his = np.linspace(200 + 800 / k, 1000, k)
    edges = np.concatenate([[200.0], his])
    bins = [DepthBin(a, b, 4e9 / k) for a, b in zip(edges, edges[1:])]
    masses = np.exp(rng.uniform(np.log(150), np.log(2000), n))
    depths = np.concatenate([his, rng.choice(his, n - k)])  # every cutoff has a design
    cands = [model_candidate(f"c{i}", float(m), float(d), rng) for i, (m, d) in enumerate(zip(masses, depths))]
    return cands, bins, 4000.0, DAY


def time_solver(args, repeat: int):
    best, sol = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        sol = solve_fleet(*args)
        best = min(best, time.perf_counter() - t)
    return best, sol


def compare(name: str, args, repeat: int) -> None:
    t_s, sol = time_solver(args, repeat)
    t0 = time.perf_counter()
    ref = brute_force(*args)
    t_b = time.perf_counter() - t0
    same = abs(sol.mission_time_s - ref.time_s) <= 3e-9 * ref.time_s
    print(f"{name:<28} T* {sol.mission_time_days:8.3f} d  brute {ref.time_s / DAY:8.3f} d  "
          f"{'equal' if same else 'DIFFERENT'}  solver {t_s * 1e3:7.1f} ms ({sol.nodes_expanded} nodes)  "
          f"brute {t_b:6.2f} s ({ref.vectors} fleets)  ratio {t_b / t_s:7.0f}x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--random", type=int, default=3, help="random 24-candidate instances (default 3)")
    ap.add_argument("--repeat", type=int, default=5, help="solver runs per instance; best time kept")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()

    mission = load_mission(ROOT / "examples/paper_mission.yaml")
    library = load_library(ROOT / "examples/library_example.json")
    solve_fleet(library, mission.depth_bins(), mission.fleet_mass_kg, mission.charge_time_s)  # warm-up
    print("fleet solver vs brute force (same instances, one run)")
    compare("paper-like 24 x 4", (library, mission.depth_bins(), mission.fleet_mass_kg, mission.charge_time_s),
            a.repeat)
    for s in range(a.random):
        compare(f"random 24 x 4 (seed {a.seed + s})", random_instance(a.seed + s, 24, 4), a.repeat)
    for s in range(3):
        t_s, sol = time_solver(random_instance(a.seed + 100 + s, 200, 10), a.repeat)
        print(f"{f'200 x 10 (seed {a.seed + 100 + s})':<28} T* {sol.mission_time_days:8.3f} d  "
              f"solver {t_s * 1e3:7.1f} ms ({sol.nodes_expanded} nodes, {sol.feasibility_checks} tests, "
              f"{len(sol.fleet)} designs)  brute force: not run")


if __name__ == "__main__":
    main()
