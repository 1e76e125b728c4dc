"""The refine stage's work and what its savings give up, on a mission's library.

Runs each cell's search (the library's and the homogeneous baseline's, two processes), then
each cell's refine step (warm starts from the comparable cells, then the local search) three
ways, from the same searches:

- `every`: no memo, no bound: every neighbour optimised (the refine stage before issue 25);
- `memo`: the pairs the cell's search already optimised from the same start are not optimised
  again (exact: the same library);
- `memo+bound`: also the sweep's order and pruning bound (core.design.local.rate_bound).

Prints, per way, the SLSQP runs of the refine stage and their ratio to `every`, and each
cell's refined sortie rate against `every`'s: what the savings give up.

    .venv/bin/python benchmarks/bench_refine.py [examples/paper_mission.yaml] [--cells N]
"""
from __future__ import annotations

import argparse
import multiprocessing as mp
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WAYS = ("every", "memo", "memo+bound")


def _search(args):
    import torch

    from core.design.dominance import top_k
    from core.design.topology_search import search
    from core.mission.spec import load_mission

    torch.set_num_threads(1)
    path, mass, depth = args
    mission = load_mission(path)
    records = list(search(mission, mass, depth))
    designs = [r.feasible_design for r in records if r.feasible_design is not None]
    best = [r.design for r in records if r.design is not None]
    return (mass, depth), records, (best[-1] if best else None), top_k(designs, mission.search.refine_top_k)


def _refine(args):
    import torch

    from core.catalog import load_catalog
    from core.design.dominance import refine
    from core.design.local import Optimised, from_search, rate_bound
    from core.design.topology_problem import DesignTask
    from core.design.topology_shape import ShapeCache
    from core.mission.spec import load_mission

    torch.set_num_threads(1)
    path, (mass, depth), way, own, donors, records = args
    mission = load_mission(path)
    task = DesignTask.from_mission(mission, mass, depth, catalog=load_catalog(), shapes=ShapeCache())
    memo = Optimised() if way == "every" else from_search(records)
    bound = rate_bound if way == "memo+bound" else None
    t0 = time.process_time()
    best, runs, warm = own, 0, 0
    for r in refine(task, own, donors, mission.search.refine_top_k, local_rounds=mission.search.local_rounds,
                    max_iter=mission.search.slsqp_max_iter, memo=memo, bound=bound):
        runs += 1
        warm += "(warm start from" in r.explanation
        if r.design is not None:
            best = r.design
    rate = best.candidate.sortie_rate_m2s if best is not None else None
    return (mass, depth), way, (runs, warm), memo.skipped, memo.pruned, rate, time.process_time() - t0


def main() -> None:
    from core.design.dominance import Cell, Donor
    from core.mission.spec import load_mission

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mission", nargs="?", default=str(ROOT / "examples" / "paper_mission.yaml"))
    ap.add_argument("--cells", type=int, default=None, help="the first N cells only (mass, then depth)")
    ap.add_argument("--processes", type=int, default=2)
    a = ap.parse_args()
    mission = load_mission(a.mission)
    cells = sorted({Cell(m, d) for m in mission.mass_limits_kg for d in mission.depth_cutoffs_m}
                   | {Cell(m, d) for _, m, d in mission.homogeneous_grid()})  # the service's cells
    cells = cells[: a.cells] if a.cells else cells
    ctx = mp.get_context("spawn")
    with ctx.Pool(a.processes) as pool:
        t0 = time.perf_counter()
        searched = {Cell(*k): (recs, best, leaders) for k, recs, best, leaders in
                    pool.map(_search, [(a.mission, c.mass_limit_kg, c.depth_m) for c in cells])}
        print(f"searches: {len(cells)} cells, {sum(len(s[0]) for s in searched.values())} SLSQP runs, "
              f"{time.perf_counter() - t0:.0f} s")
        jobs = []
        for cell in cells:
            recs, own, _ = searched[cell]
            donors = [Donor(c, tuple(searched[c][2] if cell.dominates(c) else [b for b in [searched[c][1]] if b]))
                      for c in cells if cell.dominates(c) or c.dominates(cell)]
            jobs += [(a.mission, (cell.mass_limit_kg, cell.depth_m), way, own, donors, recs) for way in WAYS]
        results = pool.map(_refine, jobs)
    by = {(k, way): (runs, skipped, pruned, rate, cpu) for k, way, runs, skipped, pruned, rate, cpu in results}
    keys = [(c.mass_limit_kg, c.depth_m) for c in cells]
    base_runs = sum(by[k, "every"][0][0] for k in keys)
    base_cpu = sum(by[k, "every"][4] for k in keys)
    print(f"{'way':<12}{'SLSQP runs':>11}{'warm':>6}{'ratio':>7}{'CPU s':>8}{'ratio':>7}{'skipped':>9}{'pruned':>8}"
          f"{'cells lower':>12}{'worst rate ratio':>18}")
    for way in WAYS:
        runs = sum(by[k, way][0][0] for k in keys)
        warm = sum(by[k, way][0][1] for k in keys)
        cpu = sum(by[k, way][4] for k in keys)
        ratios = [by[k, way][3] / by[k, "every"][3] for k in keys
                  if by[k, way][3] is not None and by[k, "every"][3]]
        lower = sum(r < 1 - 1e-9 for r in ratios) + sum(by[k, way][3] is None and by[k, "every"][3] is not None
                                                        for k in keys)
        print(f"{way:<12}{runs:>11}{warm:>6}{runs / base_runs:>7.2f}{cpu:>8.1f}{cpu / base_cpu:>7.2f}"
              f"{sum(by[k, way][1] for k in keys):>9}{sum(by[k, way][2] for k in keys):>8}{lower:>12}"
              f"{min(ratios, default=float('nan')):>18.6f}")
    for k in keys:
        rates = [by[k, w][3] for w in WAYS]
        if rates[2] != rates[0]:
            print(f"  {k[0]:g} kg / {k[1]:g} m: every {rates[0]:.6g}, memo {rates[1]:.6g}, "
                  f"memo+bound {rates[2]:.6g} m²/s")


if __name__ == "__main__":
    main()
