"""`auvfleet` console script: discovers `cmd_*.py` subcommand modules."""
from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

import services.cli as _cli_pkg


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="auvfleet",
        description="Design heterogeneous fleets of autonomous underwater vehicles.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(_cli_pkg.__path__), key=lambda m: m.name):
        if info.name.startswith("cmd_"):
            module = importlib.import_module(f"services.cli.{info.name}")
            module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    from pydantic import ValidationError

    from core.errors import AuvfleetError

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return int(args.func(args) or 0)
    except (AuvfleetError, ValueError, FileNotFoundError) as exc:
        if isinstance(exc, ValidationError):
            err = exc.errors()[0]
            loc = ".".join(str(p) for p in err.get("loc", ())) or "input"
            print(f"auvfleet: error: {loc}: {err.get('msg')}", file=sys.stderr)
        else:
            print(f"auvfleet: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("auvfleet: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
