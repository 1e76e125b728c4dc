"""One design evaluation, values plus Jacobians and values only: the native path against the
torch reference (TopologyProblem.evaluate with DesignTask(evaluator="native" | "torch")).

    .venv/bin/python benchmarks/bench_eval.py [--seeds 3 8 10] [--physics paper engineering]

Designs: the grammar sampler's for fixed seeds, by default ~400-460-triangle designs
(seed 8: 456 triangles, 40 parameters, with extra thrusters). The point: the design's
starting θ (initial_theta), nudged by a different 1e-6 step on every call, so no cache
in either path can answer a repeated call. Both paths in the same process, one thread
(torch.set_num_threads(1), OMP_NUM_THREADS=1, pinned to one core), taking turns call by
call so that both see the same load; each time is the median of repeated runs. \
Also printed: the one-off set-up of TopologyProblem (per
topology) and how far the two paths' numbers at the same point are apart: the largest
|Δ| of the values (scaled as NLopt sees them, O(1)) and of the Jacobian entries relative
to the largest entry of their row. Issue 12's target: ≤ 0.3 ms per evaluation with Jacobians.
"""
from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np
import torch
from _one_core import pin_to_one_core

from core.catalog import load_catalog
from core.design.initial import initial_theta
from core.design.slsqp import Evaluation
from core.design.topology_problem import DesignTask, TopologyProblem
from core.grammar import sample_design
from core.physics import PRESETS, physics_preset

PATHS = ("native", "torch")
POINTS = 16  # distinct points cycled through


def median_times(fns: dict[str, Callable[[int], object]], min_runs: int = 9,
                 min_seconds: float = 0.5) -> dict[str, float]:
    """Median time of each fn(k), k = 0, 1, ...; the fns take turns (alternating which goes first)
    so that both see the same machine load."""
    for fn in fns.values():
        fn(0)  # warm-up
    times: dict[str, list[float]] = {name: [] for name in fns}
    order = list(fns)
    start = time.perf_counter()
    k = 0
    while k < min_runs or time.perf_counter() - start < min_seconds:
        for name in order if k % 2 == 0 else order[::-1]:
            t0 = time.perf_counter()
            fns[name](k)
            times[name].append(time.perf_counter() - t0)
        k += 1
    return {name: statistics.median(t) for name, t in times.items()}


def rows(ev: Evaluation) -> tuple[np.ndarray, np.ndarray]:
    """[f, eq..., ineq...] and their Jacobian rows."""
    values = np.concatenate([[ev.f], ev.eq, ev.ineq])
    jac = np.vstack([ev.df[None, :], ev.deq, ev.dineq]) if ev.df is not None else np.zeros((0, values.size))
    return values, jac


def differences(a: Evaluation, b: Evaluation) -> tuple[float, float]:
    """Largest |Δ| of the values, and of the Jacobian entries relative to their row's largest entry."""
    (va, ja), (vb, jb) = rows(a), rows(b)
    dv = float(np.max(np.abs(va - vb)))
    if not ja.size or not jb.size:
        return dv, 0.0
    scale = np.maximum(np.maximum(np.abs(ja), np.abs(jb)).max(axis=1, keepdims=True), 1e-300)
    return dv, float(np.max(np.abs(ja - jb) / scale))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[3, 8, 10])
    ap.add_argument("--physics", choices=sorted(PRESETS), nargs="+", default=["paper", "engineering"])
    ap.add_argument("--mass", type=float, default=500.0)
    ap.add_argument("--depth", type=float, default=600.0)
    args = ap.parse_args()
    torch.set_num_threads(1)
    pin_to_one_core()
    cat = load_catalog()
    print(f"{'physics':>11} {'seed':>4} {'tri':>4} {'n':>3} {'rows':>4} | "
          f"{'native jac ms':>13} {'torch jac ms':>12} {'ratio':>6} | "
          f"{'native val ms':>13} {'torch val ms':>12} {'ratio':>6} | "
          f"{'set-up ms n/t':>13} | {'|d values|':>10} {'d jac/row':>9}")
    ratios: dict[bool, list[float]] = {True: [], False: []}
    native_jac: list[float] = []
    for name in args.physics:
        physics = physics_preset(name)
        for seed in args.seeds:
            design = sample_design(seed, catalog=cat)
            probs: dict[str, TopologyProblem] = {}
            setup: dict[str, float] = {}
            for p in PATHS:
                task = DesignTask(args.mass, args.depth, catalog=cat, physics=physics, evaluator=p)
                t0 = time.perf_counter()
                probs[p] = TopologyProblem(design, task)
                setup[p] = time.perf_counter() - t0
            ref = probs["torch"]
            x0 = ref.to_x(initial_theta(ref, power=physics.propulsion.power))
            step = np.random.default_rng(seed).choice([-1.0, 1.0], x0.size)
            xs = [np.clip(x0 + 1e-6 * k * step, 0.0, 1.0) for k in range(POINTS)]
            times: dict[tuple[str, bool], float] = {}
            for g in (True, False):
                med = median_times({p: lambda k, p=p, g=g: probs[p].evaluate(xs[k % POINTS], g) for p in PATHS})
                times.update({(p, g): t for p, t in med.items()})
            dv, dj = differences(*(probs[p].evaluate(xs[0], True) for p in PATHS))
            dv = max(dv, differences(*(probs[p].evaluate(xs[0], False) for p in PATHS))[0])
            for g in (True, False):
                ratios[g].append(times["torch", g] / times["native", g])
            native_jac.append(times["native", True])
            n_rows = 1 + ref.n_eq + ref.n_ineq
            print(f"{name:>11} {seed:>4} {ref.template.faces.shape[0]:>4} {len(ref.names):>3} {n_rows:>4} | "
                  f"{1e3 * times['native', True]:>13.3f} {1e3 * times['torch', True]:>12.3f} "
                  f"{times['torch', True] / times['native', True]:>6.1f} | "
                  f"{1e3 * times['native', False]:>13.3f} {1e3 * times['torch', False]:>12.3f} "
                  f"{times['torch', False] / times['native', False]:>6.1f} | "
                  f"{1e3 * setup['native']:>6.1f}/{1e3 * setup['torch']:<6.1f} | {dv:>10.1e} {dj:>9.1e}")
    print(f"\ntorch / native, median over the {len(native_jac)} cases: {statistics.median(ratios[True]):.1f}x with "
          f"Jacobians, {statistics.median(ratios[False]):.1f}x values only; native with Jacobians: median "
          f"{1e3 * statistics.median(native_jac):.3f} ms, worst {1e3 * max(native_jac):.3f} ms (target ≤ 0.3 ms)")


if __name__ == "__main__":
    main()
