"""The CLI's marginal cost per topology: `auvfleet design` with 40 topologies minus 10, over 30
(the evolve children and the local search included, as the command runs them), against a fixed
single-core Python workload timed in the same run (benchmarks/_workload.py).

    .venv/bin/python benchmarks/bench_cli_marginal.py [--mass 500] [--depth 600] [--repeats 2]

Each command runs pinned to one core; the two sizes alternate, `--repeats` times, and the
medians are used. Target (issue 25): marginal ≤ 0.3 × the workload (aim 0.1 ×).
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _one_core import pin_to_one_core
from _workload import workload_s

ROOT = Path(__file__).resolve().parents[1]


def design_s(n: int, mass: float, depth: float, tmp: str) -> float:
    out = Path(tmp, f"d{n}.json")
    cmd = [sys.executable, "-m", "services.cli.main", "design", "--mission", str(ROOT / "examples/paper_mission.yaml"),
           "--mass", str(mass), "--depth", str(depth), "--topologies", str(n), "--quiet", "-o", str(out)]
    t = time.perf_counter()
    subprocess.run(cmd, check=True, cwd=tmp, stdout=subprocess.DEVNULL,
                   env={**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)})
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mass", type=float, default=500.0)
    ap.add_argument("--depth", type=float, default=600.0)
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args()
    pin_to_one_core()  # inherited by the commands
    with tempfile.TemporaryDirectory() as tmp:
        small, large, work = [], [], []
        for _ in range(args.repeats):
            work.append(workload_s())
            small.append(design_s(10, args.mass, args.depth, tmp))
            large.append(design_s(40, args.mass, args.depth, tmp))
    w, t10, t40 = statistics.median(work), statistics.median(small), statistics.median(large)
    marginal = (t40 - t10) / 30
    print(f"auvfleet design: 10 topologies {t10:.2f} s, 40 topologies {t40:.2f} s (medians of {args.repeats})")
    print(f"marginal per topology: {marginal:.3f} s; fixed cost ≈ {t10 - 10 * marginal:.2f} s")
    print(f"workload: {w:.3f} s; marginal / workload = {marginal / w:.3f} (target ≤ 0.3, aim 0.1)")


if __name__ == "__main__":
    main()
