"""Time per topology of the continuous optimisation (SLSQP, up to 1000 iterations), one core.

    .venv/bin/python benchmarks/bench_design.py [--topologies 20] [--max-iter 1000] [--mass 500] [--depth 600]
                                                [--quality]

Topologies: the grammar sampler's designs for seeds 0..N-1 (fixed). Split of the
time: C++ (the extension's hydro_wrench, timed by a wrapper around the module),
torch (the rest of the model: geometry, trim, energy, forward and backward) and
NLopt + driver (the rest of the wall time: SLSQP itself, initial point, bookkeeping).
The paper's figure is 8 s per topology; the target here is a median ≤ 0.5 s.
A topology's SLSQP iteration count is a chaotic function of small details, so the
median of 10 topologies moves by ±20 % with any change to the model; the default is
20, and the median of the first 10 is printed too (the set of the first session).

--quality also re-runs every topology with the driver's stall rule off (SLSQP to its own
tolerances or the evaluation limit) and prints how much survey rate the rule gives up.
"""
from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import torch  # noqa: E402

from core.catalog import load_catalog  # noqa: E402
from core.design import continuous  # noqa: E402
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
    ap.add_argument("--topologies", type=int, default=20)
    ap.add_argument("--max-iter", type=int, default=1000)
    ap.add_argument("--mass", type=float, default=500.0)
    ap.add_argument("--depth", type=float, default=600.0)
    ap.add_argument("--quality", action="store_true", help="compare with runs without the stall rule")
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
        rate = res.metrics.get("sortie_rate_m2s", float("nan"))
        rows.append((res.wall_s, cpp, torch_s, nlopt_s, res.iterations, rate if res.feasible else None))
        print(f"{seed:>4} {res.wall_s:>7.2f} {cpp:>6.3f} {torch_s:>7.2f} {nlopt_s:>7.2f} {res.iterations:>5} "
              f"{res.evaluations:>5} {str(res.feasible):>8} {rate:>9.2f}  {design.explain()[:60]}"
              f"  [{timed.calls - n0} hydro calls]")
    if args.quality:
        stall = continuous.STALL_ITERS
        continuous.STALL_ITERS = 10**9  # off
        losses = []
        print(f"\nwithout the stall rule ({stall} gradient evaluations without gain):")
        for seed, r in enumerate(rows):
            design = sample_design(seed, catalog=cat)
            full = optimize_topology(design, task, max_iter=args.max_iter)
            if not (r[5] is not None and full.feasible):
                print(f"{seed:>4}  (infeasible in one of the two runs: skipped)")
                continue
            rate = full.metrics["sortie_rate_m2s"]
            losses.append(r[5] / rate - 1.0)
            print(f"{seed:>4} {full.wall_s:>7.2f} s {full.iterations:>5} iters  rate {rate:>7.2f} m2/s  "
                  f"stall rule {100 * losses[-1]:+.2f} %")
        continuous.STALL_ITERS = stall
        if losses:
            print(f"survey rate given up by the stall rule: mean {100 * statistics.mean(losses):+.2f} %, "
                  f"worst {100 * min(losses):+.2f} %")
    walls = [r[0] for r in rows]
    tot = [sum(r[i] for r in rows) for i in range(4)]
    print(f"\nmedian per topology: {statistics.median(walls):.2f} s (mean {statistics.mean(walls):.2f} s, "
          f"{len(rows)} topologies, {args.mass:g} kg, {args.depth:g} m, up to {args.max_iter} SLSQP evaluations)")
    if len(rows) > 10:
        print(f"median of seeds 0-9 alone: {statistics.median(walls[:10]):.2f} s")
    print(f"split of the total {tot[0]:.1f} s: C++ {100 * tot[1] / tot[0]:.1f} %, torch {100 * tot[2] / tot[0]:.1f} %, "
          f"NLopt + driver {100 * tot[3] / tot[0]:.1f} %")
    print(f"median SLSQP iterations (gradient evaluations): {statistics.median(r[4] for r in rows):.0f}; "
          f"target 0.5 s, paper 8 s")


if __name__ == "__main__":
    main()
