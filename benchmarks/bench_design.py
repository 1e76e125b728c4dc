"""Time per topology of the continuous optimisation (SLSQP, up to 1000 iterations), one core.

    .venv/bin/python benchmarks/bench_design.py [--topologies 10] [--max-iter 1000] [--mass 500] [--depth 600]

Topologies: the grammar sampler's designs for seeds 0..N-1 (fixed). Split of the
time: C++ (the extension's hydro_wrench, timed by a wrapper around the module),
torch (the rest of the model: geometry, trim, energy, forward and backward) and
NLopt + driver (the rest of the wall time: SLSQP itself, initial point, bookkeeping).
The paper's figure is 8 s per topology; the target here is a median ≤ 0.5 s.
"""
from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import torch  # noqa: E402

from core.catalog import load_catalog  # noqa: E402
from core.design.continuous import optimize_topology  # noqa: E402
from core.design.problem import DesignTask  # noqa: E402
from core.grammar import sample_design  # noqa: E402
from core.sim import hydro  # noqa: E402


class TimedNative:
    """Forwards to core.sim._native, accumulating the time spent in hydro_wrench."""

    def __init__(self, native):
        self._native = native
        self.seconds = 0.0
        self.calls = 0

    def __getattr__(self, name):
        return getattr(self._native, name)

    def hydro_wrench(self, *args):
        t = time.perf_counter()
        try:
            return self._native.hydro_wrench(*args)
        finally:
            self.seconds += time.perf_counter() - t
            self.calls += 1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--topologies", type=int, default=10)
    ap.add_argument("--max-iter", type=int, default=1000)
    ap.add_argument("--mass", type=float, default=500.0)
    ap.add_argument("--depth", type=float, default=600.0)
    args = ap.parse_args()
    torch.set_num_threads(1)
    try:
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    except (AttributeError, OSError):
        pass
    cat = load_catalog()
    task = DesignTask(args.mass, args.depth, catalog=cat)
    timed = TimedNative(hydro._native)
    hydro._native = timed
    rows = []
    print(f"{'seed':>4} {'wall s':>7} {'C++ s':>6} {'torch s':>7} {'NLopt s':>7} {'iters':>5} {'evals':>5} "
          f"{'feasible':>8} {'rate m2/s':>9}  topology")
    for seed in range(args.topologies):
        design = sample_design(seed, catalog=cat)
        c0, n0 = timed.seconds, timed.calls
        res = optimize_topology(design, task, max_iter=args.max_iter)
        cpp = timed.seconds - c0
        torch_s = res.eval_s - cpp
        nlopt_s = res.wall_s - res.eval_s
        rows.append((res.wall_s, cpp, torch_s, nlopt_s, res.iterations))
        rate = res.metrics.get("sortie_rate_m2s", float("nan"))
        print(f"{seed:>4} {res.wall_s:>7.2f} {cpp:>6.3f} {torch_s:>7.2f} {nlopt_s:>7.2f} {res.iterations:>5} "
              f"{res.evaluations:>5} {str(res.feasible):>8} {rate:>9.2f}  {design.explain()[:60]}"
              f"  [{timed.calls - n0} hydro calls]")
    walls = [r[0] for r in rows]
    tot = [sum(r[i] for r in rows) for i in range(4)]
    print(f"\nmedian per topology: {statistics.median(walls):.2f} s (mean {statistics.mean(walls):.2f} s, "
          f"{len(rows)} topologies, {args.mass:g} kg, {args.depth:g} m, up to {args.max_iter} SLSQP evaluations)")
    print(f"split of the total {tot[0]:.1f} s: C++ {100 * tot[1] / tot[0]:.1f} %, torch {100 * tot[2] / tot[0]:.1f} %, "
          f"NLopt + driver {100 * tot[3] / tot[0]:.1f} %")
    print(f"median SLSQP iterations (gradient evaluations): {statistics.median(r[4] for r in rows):.0f}; "
          f"target 0.5 s, paper 8 s")


if __name__ == "__main__":
    main()
