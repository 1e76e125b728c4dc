"""`auvfleet render DESIGN.json -o out.png`: a picture of a design (paper Fig. 3 style)."""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from core.constants import MAX_DEPTH_M
from core.errors import InputError

DEFAULT_DEPTH_M = 100.0


def load_design_file(path: str | Path):
    """(Design, raw JSON) from a design JSON file (`Design.to_json`, or a search result
    holding it under "graph")."""
    from core.grammar import Design

    p = Path(path)
    if not p.is_file():
        raise InputError("design", f"no such file: {p}")
    try:
        data = json.loads(p.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise InputError("design", f"{p} is not valid JSON: {e}") from None
    graph = data
    if isinstance(data, dict) and "nodes" not in data and isinstance(data.get("graph"), dict):
        # a search result: the design graph nested under "graph"
        graph = {**data["graph"], "theta": data.get("theta", data["graph"].get("theta"))}
    design = Design.from_json(graph)
    if design.theta is None:
        design = design.with_default_theta()
    return design, data


def depth_of(data: Any, override: float | None) -> float:
    """Depth rating: --depth-m, else the JSON's candidate/metrics/depth_m, else 100 m."""
    if override is not None:
        depth = override
    else:
        depth = DEFAULT_DEPTH_M
        if isinstance(data, dict):
            for holder in (data.get("candidate"), data.get("metrics"), data):
                if isinstance(holder, dict) and isinstance(holder.get("depth_m"), (int, float)):
                    depth = float(holder["depth_m"])
                    break
    if not (math.isfinite(depth) and depth > 0):
        raise InputError("depth_m", f"must be > 0 m (allowed range (0, {MAX_DEPTH_M:g}] m), got {depth:g}")
    if depth > MAX_DEPTH_M:
        raise InputError("depth_m", f"must be ≤ {MAX_DEPTH_M:g} m (allowed range (0, {MAX_DEPTH_M:g}] m), got {depth:g}")
    return depth


def add_depth_option(parser) -> None:
    parser.add_argument("--depth-m", type=float, default=None,
                        help="depth rating for the hull walls (default: from the file, else 100 m)")


def run(args) -> int:
    from core.design.records import recorded_resolution
    from core.report.render import render_design

    design, data = load_design_file(args.design)
    depth = depth_of(data, args.depth_m)
    out = Path(args.output)
    if out.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise InputError("output", f"must end in .png, .svg or .pdf; got {out.name!r}")
    title = args.title if args.title is not None else f"{Path(args.design).stem} ({depth:g} m rating)"
    render_design(design, out, title, depth_m=depth, resolution=recorded_resolution(data))
    print(out)
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("render", help="draw a design (hull, batteries, bay, thrusters) to an image")
    p.add_argument("design", help="design JSON file")
    p.add_argument("-o", "--output", required=True, help="output image (.png, .svg or .pdf)")
    p.add_argument("--title", default=None, help="figure title")
    add_depth_option(p)
    p.set_defaults(func=run)
