"""A fixed single-core pure-Python workload: the yardstick the end-to-end benchmarks divide by,
so their figures compare across machines and loads (timed in the same run as what it measures)."""
from __future__ import annotations

import statistics
import time


def _work() -> int:
    acc = 0
    for i in range(3_000_000):
        acc = (acc + i * i) % 1_000_003
    return acc


def workload_s(runs: int = 3) -> float:
    """Median wall time of the workload (about 0.3–0.5 s on this class of machine)."""
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        _work()
        times.append(time.perf_counter() - t)
    return statistics.median(times)
