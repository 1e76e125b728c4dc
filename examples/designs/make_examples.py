"""Regenerate the hand-written example designs in this folder.

    .venv/bin/python examples/designs/make_examples.py

Each design is grown rule by rule with the grammar (every rule is applied at the
lowest-numbered node whose symbol it rewrites), given a hand-chosen θ, and saved
with `Design.to_json()` plus the depth rating it is drawn at (`depth_m`, a key
`Design.from_json` ignores).
"""
from __future__ import annotations

import json
from pathlib import Path

from core.grammar import Design, sample_design

HERE = Path(__file__).resolve().parent


def grow(rules: list[str]) -> Design:
    d = Design.start()
    for name in rules:
        lhs = d.grammar.rule(name).lhs
        node = min(n.id for n in d.graph.nodes if n.symbol == lhs)
        d = d.apply(name, node)
    return d.finalize()


def by_role(design: Design) -> dict[str, list[int]]:
    """Node ids by role, in chain / topology order."""
    topo = design.topology()
    return {
        "segments": [s.node_id for s in topo.segments],
        "batteries": [b.node_id for b in topo.batteries],
        "bay": [topo.bay.node_id],
        "extra": [t.node_id for t in topo.thrusters if not t.main],
        "main": [t.node_id for t in topo.thrusters if t.main],
    }


def remus_like() -> tuple[Design, float]:
    """A REMUS-100-like torpedo: L 1.60 m, D 0.19 m; batteries forward, bay aft, one T200."""
    d = grow(["make_vehicle", "grow_hull", "end_body", "hull_segment", "add_battery", "end_contents",
              "hull_segment", "add_bay", "end_contents", "main_t200"])
    ids = by_role(d)
    nose, h1, h2, tail = ids["segments"]
    theta = dict(d.with_default_theta().theta)
    theta.update({
        f"seg{nose}.length": 0.22, f"seg{h1}.length": 0.48, f"seg{h2}.length": 0.36, f"seg{tail}.length": 0.54,
        "iface0.radius": 0.095, "iface1.radius": 0.095, "iface2.radius": 0.095,
        f"bat{ids['batteries'][0]}.length": 0.30, f"bat{ids['batteries'][0]}.pos": 0.5,
        f"bay{ids['bay'][0]}.pos": 0.5,
        "op.v_transit": 1.5, "op.v_survey": 1.0,
    })
    return d.with_theta(theta), 100.0


def hover_survey() -> tuple[Design, float]:
    """A larger, three-segment vehicle with a mirrored vertical T200 pair and a T500 main thruster."""
    d = grow(["make_vehicle", "grow_hull", "grow_hull", "end_body",
              "hull_segment", "add_battery", "end_contents",
              "hull_segment", "add_bay", "add_thruster", "extra_t200", "mirror_thrusters", "end_contents",
              "hull_segment", "add_battery", "add_battery", "end_contents", "main_t500"])
    ids = by_role(d)
    nose, h1, h2, h3, tail = ids["segments"]
    b1, b2, b3 = ids["batteries"]
    (thr,) = ids["extra"]
    theta = dict(d.with_default_theta().theta)
    theta.update({
        f"seg{nose}.length": 0.35, f"seg{h1}.length": 0.6, f"seg{h2}.length": 0.5, f"seg{h3}.length": 0.9,
        f"seg{tail}.length": 0.7,
        "iface0.radius": 0.15, "iface1.radius": 0.16, "iface2.radius": 0.16, "iface3.radius": 0.15,
        f"bat{b1}.length": 0.5, f"bat{b2}.length": 0.4, f"bat{b3}.length": 0.4,
        f"thr{thr}.pos": 0.7, f"thr{thr}.angle": 1.5707963267948966,
    })
    return d.with_theta(theta), 600.0


def sampled(seed: int = 7) -> tuple[Design, float]:
    """A random design from the grammar's sampler, with its default θ."""
    return sample_design(seed), 400.0


def main() -> None:
    for name, make in (("remus_like", remus_like), ("hover_survey", hover_survey), ("sampled_seed7", sampled)):
        design, depth = make()
        data = design.to_json()
        data["depth_m"] = depth
        (HERE / f"{name}.json").write_text(json.dumps(data, indent=1) + "\n")
        print(f"{name}.json: {design.explain()}")


if __name__ == "__main__":
    main()
