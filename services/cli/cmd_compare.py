"""`auvfleet compare paper=DIR engineering=DIR -o docs/results.md`: presets side by side with the paper."""
from __future__ import annotations

import os
from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser("compare", help="finished runs of several physics presets, side by side with the paper")
    p.add_argument("runs", nargs="+", metavar="PRESET=RUN_DIR", help="e.g. paper=docs/results/paper")
    p.add_argument("-o", "--out", required=True, metavar="results.md", help="the Markdown page to write")
    p.add_argument("--html", default=None, metavar="index.html", help="also write an HTML page")
    p.add_argument("--ablation", default=None, metavar="ablation.md", help="the ablation table to include")
    p.set_defaults(func=run)


def run(args) -> int:
    from core.errors import InputError
    from core.report.compare import compare_html, compare_markdown
    from core.report.data import RunData

    runs, dirs = {}, {}
    for item in args.runs:
        name, sep, folder = item.partition("=")
        if not sep or not name or not folder:
            raise InputError("runs", f"each must be PRESET=RUN_DIR, got {item!r}")
        runs[name], dirs[name] = RunData.load(folder), Path(folder)
    ablation = None
    if args.ablation:
        path = Path(args.ablation)
        if not path.is_file():
            raise InputError("--ablation", f"{path} does not exist")
        ablation = path.read_text()
    out = Path(args.out)
    figures = {n: os.path.relpath(d / "fig3_grid.png", out.parent) for n, d in dirs.items()}
    out.write_text(compare_markdown(runs, figures, ablation))
    if args.html:
        page = Path(args.html)
        page.write_text(compare_html(runs, {n: os.path.relpath(d / "fig3_grid.png", page.parent)
                                            for n, d in dirs.items()}, ablation))
    print(f"wrote {out}" + (f" and {args.html}" if args.html else ""))
    return 0
