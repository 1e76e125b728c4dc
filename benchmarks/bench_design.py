"""Time per topology of the continuous optimisation (SLSQP, up to 1000 iterations), one core,
on three paths side by side in one process:

    cpp     the native evaluation with the SLSQP loop in C++ (the default since issue 25);
    native  the native evaluation with the Python driver (core.design.slsqp.minimize: the
            default before issue 25, the reference driver);
    torch   the torch model with the Python driver (the reference model).

    .venv/bin/python benchmarks/bench_design.py [--topologies 20] [--max-iter 1000] [--mass 500] [--depth 600]
                                                [--paths cpp,native,torch] [--physics paper|engineering]
                                                [--quality]

Topologies: the grammar sampler's designs for seeds 0..N-1 (fixed). Each topology is run
on each selected path in turn, the order rotating with the seed, so every path sees the
same machine load and none gains from going first.
Per topology the wall time is split into
  set-up:  TopologyProblem(design, task) (template, layout, per-topology preparation);
  start:   initial_theta (the starting point);
  eval:    time inside prob.evaluate (every call: SLSQP's, the projection's, the re-check's; on
           the cpp path the loop's own timer, as the loop never calls prob.evaluate);
           on the torch path split further into C++ (the extension's hydro_wrench, timed by
           a wrapper around the module) and torch (the rest of the model, forward and backward);
  NLopt:   the rest of optimize_topology (SLSQP itself, the driver, projection, metrics).
Per evaluation: the median of every prob.evaluate call, with gradients and values only.
Ratios against the first path are per topology (their median) and of the medians. cpp and
native stop at the same point (tests/design/test_native_driver.py); torch may part from
them at roundoff level, so its iteration counts, and hence the per-topology ratio, can
differ by more than the per-evaluation ratio; the survey rates should agree closely.

A topology's SLSQP iteration count is a chaotic function of small details, so the
median of 10 topologies moves by ±20 % with any change to the model; the default is
20, and the median of the first 10 is printed too (the set of the first session).
The paper's figure is 8 s per topology; issue 12's target is a median ≤ 0.1 s on the
native path and ≥ 15× the torch path measured in the same run; issue 25's, cpp ≤ 0.3 ×
native (what stands in the way: NLopt's own SLSQP work, printed as "NLopt + driver").

--quality also re-runs every topology with the driver's stall rule off (SLSQP to its own
tolerances or the evaluation limit) and prints how much survey rate the rule gives up.
"""
from __future__ import annotations

import argparse
import os
import statistics
import time
from dataclasses import dataclass, field

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np
import torch
from _one_core import pin_to_one_core

from core.catalog import load_catalog
from core.design import continuous
from core.design.continuous import optimize_topology
from core.design.initial import initial_theta
from core.design.slsqp import Evaluation, OptimizeResult
from core.design.topology_problem import DesignTask, TopologyProblem
from core.grammar import Design, sample_design
from core.physics import PRESETS, physics_preset
from core.sim import hydro

PATHS = {"cpp": dict(evaluator="native", driver="native"), "native": dict(evaluator="native", driver="python"),
         "torch": dict(evaluator="torch", driver="python")}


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


@dataclass
class Run:
    """One topology on one path."""

    res: OptimizeResult
    wall: float  # set-up + start + optimize_topology
    setup: float
    start: float
    eval: float
    cpp: float  # hydro_wrench (torch path only)
    hydro_calls: int
    grad_times: list[float] = field(default_factory=list)
    value_times: list[float] = field(default_factory=list)

    @property
    def nlopt(self) -> float:
        return self.wall - self.setup - self.start - self.eval

    @property
    def rate(self) -> float | None:
        return self.res.metrics.get("sortie_rate_m2s") if self.res.success else None


def run_topology(design: Design, task: DesignTask, max_iter: int, timed: TimedNative | None) -> Run:
    """optimize_topology as the search runs it, with every prob.evaluate call timed."""
    grad_times: list[float] = []
    value_times: list[float] = []
    c0, n0 = (timed.seconds, timed.calls) if timed is not None else (0.0, 0)
    t0 = time.perf_counter()
    prob = TopologyProblem(design, task)
    t1 = time.perf_counter()
    theta0 = initial_theta(prob, power=task.physics.propulsion.power)  # as optimize_topology does
    t2 = time.perf_counter()
    evaluate, clock = prob.evaluate, time.perf_counter

    def timed_evaluate(x: np.ndarray, need_grad: bool) -> Evaluation:
        t = clock()
        try:
            return evaluate(x, need_grad)
        finally:
            (grad_times if need_grad else value_times).append(clock() - t)

    prob.evaluate = timed_evaluate  # type: ignore[method-assign]  # optimize_topology calls prob.evaluate
    res = optimize_topology(design, task, max_iter=max_iter, theta0=theta0, problem=prob)
    t3 = time.perf_counter()
    cpp, calls = (timed.seconds - c0, timed.calls - n0) if timed is not None else (0.0, 0)
    in_loop = res.eval_s if task.driver == "native" and prob.native is not None else 0.0  # the C++ loop's timer
    return Run(res, t3 - t0, t1 - t0, t2 - t1, in_loop + sum(grad_times) + sum(value_times), cpp, calls,
               grad_times, value_times)


def median_or_nan(values: list[float]) -> float:
    return statistics.median(values) if values else float("nan")


def summary(name: str, runs: list[Run], args: argparse.Namespace) -> None:
    walls = [r.wall for r in runs]
    grads = [t for r in runs for t in r.grad_times]
    values = [t for r in runs for t in r.value_times]
    tot = sum(walls)
    parts = {"set-up": sum(r.setup for r in runs), "start": sum(r.start for r in runs),
             "eval": sum(r.eval for r in runs), "NLopt + driver": sum(r.nlopt for r in runs)}
    print(f"\n[{name}] median per topology: {statistics.median(walls):.3f} s (mean {statistics.mean(walls):.3f} s, "
          f"{len(runs)} topologies, {args.mass:g} kg, {args.depth:g} m, {args.physics} physics, "
          f"up to {args.max_iter} SLSQP evaluations)")
    if len(runs) > 10:
        print(f"[{name}] median of seeds 0-9 alone: {statistics.median(walls[:10]):.3f} s")
    print(f"[{name}] median per evaluation: {1e3 * median_or_nan(grads):.3f} ms with gradients ({len(grads)} calls), "
          f"{1e3 * median_or_nan(values):.3f} ms values only ({len(values)} calls)")
    split = ", ".join(f"{k} {100 * v / tot:.1f} %" for k, v in parts.items())
    print(f"[{name}] split of the total {tot:.2f} s: {split}")
    if name == "torch":
        cpp = sum(r.cpp for r in runs)
        print(f"[{name}] of which inside eval: C++ hydro {100 * cpp / tot:.1f} %, "
              f"torch {100 * (parts['eval'] - cpp) / tot:.1f} % "
              f"({sum(r.hydro_calls for r in runs)} hydro_wrench calls)")
    print(f"[{name}] median SLSQP iterations (gradient evaluations): "
          f"{statistics.median(r.res.nit for r in runs):.0f}, "
          f"feasible {sum(r.res.success for r in runs)}/{len(runs)}")


def quality(name: str, designs: list[Design], task: DesignTask, runs: list[Run], max_iter: int) -> None:
    stall = continuous.STALL_ITERS
    continuous.STALL_ITERS = 10**9  # off
    losses = []
    print(f"\n[{name}] without the stall rule ({stall} gradient evaluations without gain):")
    try:
        for seed, (design, r) in enumerate(zip(designs, runs)):
            full = optimize_topology(design, task, max_iter=max_iter)
            if r.rate is None or not full.success:
                print(f"{seed:>4}  (infeasible in one of the two runs: skipped)")
                continue
            rate = full.metrics["sortie_rate_m2s"]
            losses.append(r.rate / rate - 1.0)
            print(f"{seed:>4} {full.wall_s:>7.3f} s {full.nit:>5} iters  rate {rate:>7.2f} m2/s  "
                  f"stall rule {100 * losses[-1]:+.2f} %")
    finally:
        continuous.STALL_ITERS = stall
    if losses:
        print(f"[{name}] survey rate given up by the stall rule: mean {100 * statistics.mean(losses):+.2f} %, "
              f"worst {100 * min(losses):+.2f} %")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--topologies", type=int, default=20)
    ap.add_argument("--max-iter", type=int, default=1000)
    ap.add_argument("--mass", type=float, default=500.0)
    ap.add_argument("--depth", type=float, default=600.0)
    ap.add_argument("--paths", default="cpp,native,torch",
                    help="comma-separated, of cpp, native, torch (ratios are against the first)")
    ap.add_argument("--physics", choices=sorted(PRESETS), default="paper")
    ap.add_argument("--quality", action="store_true", help="compare with runs without the stall rule")
    args = ap.parse_args()
    torch.set_num_threads(1)
    pin_to_one_core()
    cat = load_catalog()
    paths = tuple(p.strip() for p in args.paths.split(",") if p.strip())
    if not paths or any(p not in PATHS for p in paths) or len(set(paths)) != len(paths):
        ap.error(f"--paths: distinct names of {', '.join(PATHS)}, got {args.paths!r}")
    tasks = {p: DesignTask(args.mass, args.depth, catalog=cat, physics=physics_preset(args.physics), **PATHS[p])
             for p in paths}
    designs = [sample_design(seed, catalog=cat) for seed in range(args.topologies)]
    runs: dict[str, list[Run]] = {p: [] for p in paths}
    real = hydro._native
    head = "".join(f" | {p + ' s':>9} {'iters':>5} {'rate':>7}" for p in paths)
    base = paths[0]
    ratio_head = "".join(f" | {p + '/' + base:>13} {'d rate':>8}" for p in paths[1:])
    print(f"{'seed':>4}{head}{ratio_head}  topology")
    for seed, design in enumerate(designs):
        row = f"{seed:>4}"
        done: dict[str, Run] = {}
        k = seed % len(paths)
        for p in paths[k:] + paths[:k]:  # rotate which path goes first
            timed = TimedNative(real) if p == "torch" else None
            hydro._native = timed if timed is not None else real
            try:
                done[p] = run_topology(design, tasks[p], args.max_iter, timed)
            finally:
                hydro._native = real
        for p in paths:
            r = done[p]
            runs[p].append(r)
            rate = f"{r.rate:>7.2f}" if r.rate is not None else f"{'infeas.':>7}"
            row += f" | {r.wall:>9.3f} {r.res.nit:>5} {rate}"
        for p in paths[1:]:
            n, t = runs[base][-1], runs[p][-1]
            d = (f"{100 * (n.rate / t.rate - 1.0):>+7.3f}%" if n.rate is not None and t.rate is not None
                 else f"{'-':>8}")
            row += f" | {t.wall / n.wall:>13.2f} {d}"
        print(f"{row}  {design.explain()[:50]}")
    if args.quality:
        for p in paths:
            quality(p, designs, tasks[p], runs[p], args.max_iter)
    for p in paths:
        summary(p, runs[p], args)
    for p in paths[1:]:
        n, t = runs[base], runs[p]
        per_topology = statistics.median(b.wall / a.wall for a, b in zip(n, t))
        of_medians = statistics.median(b.wall for b in t) / statistics.median(a.wall for a in n)
        line = (f"\n{p} / {base}: per topology {per_topology:.2f}x (median of the ratios), "
                f"of the medians {of_medians:.2f}x; {base} / {p} = {1 / of_medians:.2f}x")
        ng, tg = (median_or_nan([x for r in rs for x in r.grad_times]) for rs in (n, t))
        nv, tv = (median_or_nan([x for r in rs for x in r.value_times]) for rs in (n, t))
        if ng == ng and tg == tg:  # both paths timed their evaluations one by one
            line += f"; per evaluation {tg / ng:.2f}x with gradients, {tv / nv:.2f}x values only"
        print(line)
        both = [(a.rate, b.rate) for a, b in zip(n, t) if a.rate is not None and b.rate is not None]
        if both:
            mean_n, mean_t = (statistics.mean(x[i] for x in both) for i in (0, 1))
            worst = max(abs(a / b - 1.0) for a, b in both)
            print(f"survey rate, {base} vs {p} on the {len(both)} topologies feasible on both: mean "
                  f"{mean_n:.4f} vs {mean_t:.4f} m2/s ({100 * (mean_n / mean_t - 1.0):+.3f} %), "
                  f"largest difference {100 * worst:.3f} %")
        infeasible = [i for i, (a, b) in enumerate(zip(n, t)) if a.res.success != b.res.success]
        if infeasible:
            print(f"feasible on one path only: seeds {infeasible}")
    print("targets: native median ≤ 0.1 s per topology and ≥ 15x torch (issue 12); cpp ≤ 0.3x native (issue 25); "
          "paper 8 s")


if __name__ == "__main__":
    main()
