"""Ray's overhead per task against the work a design task carries (issue 25, "granularity"),
on the embedded Ray the service starts (loopback, token auth, the workers' warm-up hook).

    .venv/bin/python benchmarks/bench_ray_tasks.py [--tasks 200] [--topologies 24]

Measured in one run:
  in-process:  one topology's SLSQP (`evaluate_topology`, the paper cell 500 kg × 600 m),
               the median over `--topologies` sampled designs, in this process;
  empty task:  the round trip of a task that does nothing (submit → result), sequential,
               and its throughput with 2 × CPUs tasks in flight;
  stream item: the cost of one item of a streaming task (`num_returns="streaming"`, as the
               design tasks report each topology), per item over 200 items;
  per-topology task: one topology per Ray task, on the same designs (each task rebuilds
               its problem, as a task per topology would), against the in-process median.
Prints the ratios: overhead / one topology, and what batching B topologies per task saves.
The service runs one task per cell (a whole search, ~60 topologies, or a refine step), so
the overhead is paid once per cell.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import ray


@ray.remote(num_cpus=1)
def empty() -> int:
    return 0


@ray.remote(num_cpus=1, num_returns="streaming")
def stream(n: int):
    for i in range(n):  # noqa: UP028 (Ray's streaming generator needs a generator's send, not a range's)
        yield i


@ray.remote(num_cpus=1)
def one_topology(seed: int) -> float:
    from core.catalog import load_catalog
    from core.design.evaluation import evaluate_topology
    from core.design.topology_problem import DesignTask
    from core.grammar import sample_design
    from core.physics import physics_preset

    cat = load_catalog()
    task = DesignTask(500.0, 600.0, catalog=cat, physics=physics_preset("paper"))
    design = sample_design(seed, catalog=cat)
    t = time.perf_counter()
    evaluate_topology(design, task, None, index=0, budget=1, explanation="", starts=lambda prob: [None])
    return time.perf_counter() - t


def in_process(seeds: list[int]) -> list[float]:
    from core.catalog import load_catalog
    from core.design.evaluation import evaluate_topology
    from core.design.topology_problem import DesignTask
    from core.grammar import sample_design
    from core.physics import physics_preset

    cat = load_catalog()
    task = DesignTask(500.0, 600.0, catalog=cat, physics=physics_preset("paper"))
    out = []
    for seed in seeds:
        design = sample_design(seed, catalog=cat)
        t = time.perf_counter()
        evaluate_topology(design, task, None, index=0, budget=1, explanation="", starts=lambda prob: [None])
        out.append(time.perf_counter() - t)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", type=int, default=200)
    ap.add_argument("--topologies", type=int, default=24)
    args = ap.parse_args()

    from services.ray_runtime import shutdown_ray, start_local_ray
    from services.settings import Settings

    seeds = list(range(args.topologies))
    start_local_ray(2)
    try:
        local = in_process(seeds)  # with Ray's idle processes up, as the tasks see them
        ray.get([empty.remote() for _ in range(4)])  # workers up
        ray.get([one_topology.remote(0) for _ in range(2)])  # and warm
        t = time.perf_counter()
        for _ in range(args.tasks):
            ray.get(empty.remote())
        rt = (time.perf_counter() - t) / args.tasks
        t = time.perf_counter()
        ray.get([empty.remote() for _ in range(args.tasks)])
        thr = (time.perf_counter() - t) / args.tasks
        t = time.perf_counter()
        n = 0
        for ref in stream.remote(200):
            ray.get(ref)
            n += 1
        item = (time.perf_counter() - t) / n
        inside = [ray.get(one_topology.remote(s)) for s in seeds]  # one in flight: as in-process
        t = time.perf_counter()
        ray.get([one_topology.remote(s) for s in seeds])
        per_task_wall = (time.perf_counter() - t) / len(seeds)  # 2 in flight on 2 CPUs
    finally:
        shutdown_ray(Settings())

    topo = statistics.median(local)
    print(f"one topology in-process (median of {len(seeds)}): {1e3 * topo:.1f} ms; inside a Ray task "
          f"(one in flight) {1e3 * statistics.median(inside):.1f} ms")
    print(f"empty task round trip (sequential): {1e3 * rt:.2f} ms = {rt / topo:.3f} x one topology")
    print(f"empty task, {args.tasks} in flight: {1e3 * thr:.2f} ms per task = {thr / topo:.3f} x one topology")
    print(f"one stream item: {1e3 * item:.2f} ms = {item / topo:.3f} x one topology")
    print(f"a task per topology on 2 CPUs: {1e3 * per_task_wall:.1f} ms wall per topology "
          f"(ideal {1e3 * statistics.mean(local) / 2:.1f} ms: in-process mean / 2)")
    for b in (1, 10, 60):
        print(f"  batching {b:>2} topologies per task: overhead {100 * thr / (b * topo):.2f} % of the work")


if __name__ == "__main__":
    main()
