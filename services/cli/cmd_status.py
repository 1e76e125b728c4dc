"""`auvfleet status ID`: a mission's state and per-design progress."""
from __future__ import annotations

import json

from ._client import add_server_argument, request, status_table


def register(subparsers) -> None:  # noqa: ANN001
    p = subparsers.add_parser("status", help="state and per-design progress of a mission")
    p.add_argument("id", type=int, help="mission id")
    add_server_argument(p)
    p.add_argument("--json", action="store_true", help="print the API's JSON")
    p.set_defaults(func=run)


def run(args) -> int:  # noqa: ANN001
    detail = request("GET", args.server, f"/v1/missions/{args.id}").json()
    print(json.dumps(detail, indent=2) if args.json else status_table(detail))
    return 0
