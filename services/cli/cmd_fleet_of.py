"""`auvfleet fleet-of ID`: the fleet of a finished mission, its time and Table II."""
from __future__ import annotations

import json

from ._client import add_server_argument, fleet_text, request


def register(subparsers) -> None:  # noqa: ANN001
    p = subparsers.add_parser("fleet-of", help="the optimal fleet of a finished mission")
    p.add_argument("id", type=int, help="mission id")
    add_server_argument(p)
    p.add_argument("--json", action="store_true", help="print the API's JSON")
    p.set_defaults(func=run)


def run(args) -> int:  # noqa: ANN001
    fleet = request("GET", args.server, f"/v1/missions/{args.id}/fleet").json()
    print(json.dumps(fleet, indent=2) if args.json else fleet_text(fleet))
    return 0
