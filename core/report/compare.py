"""The paper's mission under several physics presets, side by side with the paper.

Inputs are finished runs (run.json of each preset's report directory) and,
optionally, the ablation rows (core.report.ablation). Output: Markdown (docs/results.md)
and a self-contained HTML page with the same tables.
"""
from __future__ import annotations

import html
import re
from dataclasses import dataclass
from typing import Any

from core.report import paper
from core.report.data import RunData
from core.report.paper_comparison import best_homogeneous

NEUTRAL_TOL = 1e-3  # |net buoyancy| below 0.1 % of the weight counts as neutral


@dataclass(frozen=True)
class PresetSummary:
    preset: str
    heterogeneous_days: float | None
    best_homogeneous: str
    best_homogeneous_days: float | None
    lightest_1000m_hull_kg: float | None
    negatively_buoyant: int
    library_designs: int
    mean_sortie_rate_m2s: float | None
    wall_min: float | None


def _relative_buoyancy(entry: Any) -> float | None:
    """(buoyancy − weight) / weight of a library design, or None."""
    from core.physics import G

    metrics = (entry.design or {}).get("metrics") or {}
    b, m = metrics.get("net_buoyancy_n"), metrics.get("mass_kg")
    return None if b is None or not m else b / (m * G)


def summarise(name: str, run: RunData) -> PresetSummary:
    from core.catalog import load_catalog
    from core.design.lightest import lightest_vehicle
    from core.physics import physics_preset

    lib = [d for d in run.library if d.status == "succeeded" and d.candidate]
    best = best_homogeneous(run)
    preset = physics_preset(run.mission.get("physics", "paper"))
    hull = lightest_vehicle(1000.0, catalog=load_catalog(), rho=run.mission["seawater_density_kg_m3"],
                            physics=preset).hull_mass_kg
    buoy = [b for b in (_relative_buoyancy(d) for d in lib) if b is not None]
    rates = [d.candidate["sortie_rate_m2s"] for d in lib]
    return PresetSummary(
        preset=name,
        heterogeneous_days=(run.fleet or {}).get("mission_time_days"),
        best_homogeneous="—" if best is None else
        f"{best['vehicle_count']} × {best['mass_per_vehicle_kg']:.0f} kg",
        best_homogeneous_days=None if best is None else best["mission_time_days"],
        lightest_1000m_hull_kg=hull,
        negatively_buoyant=sum(1 for b in buoy if b < -NEUTRAL_TOL),
        library_designs=len(lib),
        mean_sortie_rate_m2s=sum(rates) / len(rates) if rates else None,
        wall_min=None if run.wall_s is None else run.wall_s / 60,
    )


def _f(x: float | None, digits: int = 1) -> str:
    return "—" if x is None else f"{x:.{digits}f}"


def _tables(runs: dict[str, RunData]) -> tuple[list[str], list[list[str]], list[str], list[list[str]]]:
    sums = [summarise(name, run) for name, run in runs.items()]
    head = ["", "paper (published)", *[f"`{s.preset}` preset" for s in sums]]
    rows = [
        ["heterogeneous fleet (days)", _f(paper.HETEROGENEOUS_DAYS), *[_f(s.heterogeneous_days) for s in sums]],
        ["best homogeneous fleet", paper.BEST_HOMOGENEOUS, *[s.best_homogeneous for s in sums]],
        ["best homogeneous (days)", _f(paper.BEST_HOMOGENEOUS_DAYS), *[_f(s.best_homogeneous_days) for s in sums]],
        ["lightest 1000 m hull (kg)", _f(paper.LIGHTEST_1000M_HULL_KG, 0),
         *[_f(s.lightest_1000m_hull_kg, 0) for s in sums]],
        ["negatively buoyant library designs (< −0.1 % of weight)", "some (§V)",
         *[f"{s.negatively_buoyant} of {s.library_designs}" for s in sums]],
        ["mean library sortie rate (m²/s)", "—", *[_f(s.mean_sortie_rate_m2s, 2) for s in sums]],
        ["wall time of the run (min, 2 cores)", f"{paper.LIBRARY_HOURS * 60:.0f} (24 cores)",
         *[_f(s.wall_min) for s in sums]],
    ]
    t2_head = ["N", "mass per vehicle (kg)", "paper (days)", *[f"`{n}` (days)" for n in runs]]
    by_n = {name: {r["vehicle_count"]: r.get("mission_time_days") for r in run.homogeneous}
            for name, run in runs.items()}
    t2 = [[str(n), f"{mass:.0f}", _f(days), *[_f(by_n[name].get(n)) for name in runs]]
          for n, (mass, days) in sorted(paper.TABLE_II.items())]
    return head, rows, t2_head, t2


def _md_table(head: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(head) + " |", "|" + "---|" * len(head), *["| " + " | ".join(r) + " |" for r in rows]]


def closeness(runs: dict[str, RunData]) -> str:
    """One plain sentence on how close the paper preset comes to 39 and 44 days."""
    run = runs.get("paper")
    if run is None:
        return ""
    s = summarise("paper", run)
    if s.heterogeneous_days is None or s.best_homogeneous_days is None:
        return "The paper preset found no feasible fleet."
    het = s.heterogeneous_days / paper.HETEROGENEOUS_DAYS
    hom = s.best_homogeneous_days / paper.BEST_HOMOGENEOUS_DAYS
    return (f"The paper preset needs {s.heterogeneous_days:.1f} days for the heterogeneous fleet against the "
            f"paper's {paper.HETEROGENEOUS_DAYS:g} ({het:.2f}×) and {s.best_homogeneous_days:.1f} days for the best "
            f"homogeneous fleet against {paper.BEST_HOMOGENEOUS_DAYS:g} ({hom:.2f}×).")


def compare_markdown(runs: dict[str, RunData], figures: dict[str, str], ablation_md: str | None = None) -> str:
    head, rows, t2_head, t2 = _tables(runs)
    out = ["# Results: the paper's mission under both physics presets", "",
           "Each column is a full run of the paper's mission (Table I, 24-design library, 16 homogeneous "
           "designs, the mission's search budget and seed) under one physics preset "
           "([docs/model.md](model.md) says what each preset computes).", "",
           closeness(runs), "", *_md_table(head, rows), "",
           "Regenerate (each run writes its report directory; then this page):", "", "```",
           "auvfleet run examples/paper_mission.yaml --db paper.db --report docs/results/paper",
           "auvfleet run examples/paper_mission_engineering.yaml --db eng.db --report docs/results/engineering",
           "auvfleet budget-check docs/results/paper -o docs/results/paper      # the all-cell budget check, "
           "docs/budget_check.md",
           "auvfleet budget-check docs/results/engineering -o docs/results/engineering",
           "auvfleet ablation examples/paper_mission.yaml --topologies 8 -o docs/results/ablation.json "
           "--md docs/results/ablation.md",
           "auvfleet compare paper=docs/results/paper engineering=docs/results/engineering "
           "--ablation docs/results/ablation.md -o docs/results.md --html docs/results/index.html", "```", "",
           "Each preset's full report: [paper](results/paper/index.html), "
           "[engineering](results/engineering/index.html); the engineering model's validation against "
           "published vehicles: [validation.md](validation.md).", "",
           "## Table II: homogeneous fleets", "",
           *_md_table(t2_head, t2), ""]
    out += ["## The design libraries (Fig. 3)", ""]
    for name, path in figures.items():
        out += [f"`{name}` preset:", "", f"![{name} design grid]({path})", ""]
    if ablation_md:
        out += ["## Ablation: what each modelling choice does", "", ablation_md, ""]
    return "\n".join(out)


def compare_html(runs: dict[str, RunData], figures: dict[str, str], ablation_md: str | None = None) -> str:
    head, rows, t2_head, t2 = _tables(runs)

    def table(h: list[str], rs: list[list[str]]) -> str:
        th = "".join(f"<th>{html.escape(x.replace('`', ''))}</th>" for x in h)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rs)
        return f"<table><tr>{th}</tr>{body}</table>"

    def md_table(text: str) -> str:
        """The ablation's Markdown (a lead paragraph and one table) as HTML."""
        lines = text.strip().splitlines()
        rows = [[c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
                for line in lines if line.startswith("|") and not set(line) <= set("|- ")]
        lead = " ".join(line for line in lines if line and not line.startswith("|"))
        return f"<p>{html.escape(lead)}</p>" + (table(rows[0], rows[1:]) if rows else "")

    figs = "".join(f"<figure><img src='{html.escape(p)}' alt='{html.escape(n)}'><figcaption>{html.escape(n)} "
                   "preset</figcaption></figure>" for n, p in figures.items())
    abl = f"<h2>Ablation</h2>{md_table(ablation_md)}" if ablation_md else ""
    return ("<!doctype html><html lang='en'><meta charset='utf-8'><title>auvfleet: presets side by side</title>"
            "<style>body{font-family:system-ui,sans-serif;max-width:1200px;margin:1.5em auto}"
            "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px}"
            "figure{display:inline-block;width:48%;margin:0}img{max-width:100%}</style>"
            f"<h1>The paper's mission under both physics presets</h1><p>{html.escape(closeness(runs))}</p>"
            f"{table(head, rows)}<h2>Table II</h2>{table(t2_head, t2)}<h2>Fig. 3</h2>{figs}{abl}</html>")
