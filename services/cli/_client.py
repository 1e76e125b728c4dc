"""Shared by the service CLI commands: the HTTP client, the progress bar, the fleet tables."""
from __future__ import annotations

import os
import sys
from typing import Any

from core.constants import DAY_S
from core.errors import AuvfleetError



def default_server() -> str:
    from services.settings import Settings

    s = Settings()
    return os.environ.get("AUVFLEET_SERVER") or f"http://{s.host}:{s.port}"


def add_server_argument(parser) -> None:  # noqa: ANN001
    parser.add_argument("--server", default=None, metavar="URL",
                        help="API base URL (default: $AUVFLEET_SERVER or http://HOST:PORT from settings)")


def auth_headers() -> dict[str, str]:
    """`Authorization: Bearer` from AUVFLEET_API_TOKEN, when it is set."""
    from services.settings import Settings

    token = Settings().api_token
    return {"Authorization": f"Bearer {token.get_secret_value()}"} if token is not None else {}


def request(method: str, server: str | None, path: str, **kwargs: Any) -> Any:
    """One API call; errors become AuvfleetError with the server's one-line message."""
    import httpx

    base = (server or default_server()).rstrip("/")
    headers = {**auth_headers(), **(kwargs.pop("headers", None) or {})}
    try:
        response = httpx.request(method, base + path, timeout=30.0, headers=headers, **kwargs)
    except httpx.HTTPError as exc:
        raise AuvfleetError(f"cannot reach the server at {base}: {exc}") from None
    if response.status_code >= 400:
        try:
            message = response.json()["error"]["message"]
        except Exception:  # noqa: BLE001
            message = response.text.strip()[:200]
        if response.status_code == 401:
            message += " (set AUVFLEET_API_TOKEN to the server's token)"
        raise AuvfleetError(f"HTTP {response.status_code}: {message}")
    return response


def _duration(seconds: float | None) -> str:
    if seconds is None:
        return "?"
    seconds = int(round(seconds))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}h{m:02d}m" if h else (f"{m}m{s:02d}s" if m else f"{s}s")


def progress_line(detail: dict[str, Any], width: int = 30) -> str:
    """`[#####.....] 12/40 topologies · 1/4 designs · best 1.23 m²/s · ETA 1m20s · running`."""
    p = detail["progress"]
    total = max(p["topologies_budget"], 1)
    done = min(p["topologies_done"], total)
    if detail["state"] in ("succeeded", "solving_fleet"):
        done = total
    filled = int(width * done / total)
    best = [d["best_rate_m2s"] for d in p["designs"] if d["best_rate_m2s"] is not None]
    best_text = f"best {max(best):.3g} m²/s" if best else "best -"
    return (f"[{'#' * filled}{'.' * (width - filled)}] {p['topologies_done']}/{p['topologies_budget']} "
            f"topologies · {p['designs_done']}/{p['designs_total']} designs · {best_text} · "
            f"ETA {_duration(p['eta_s'])} · {detail['state']}")


class ProgressBar:
    """A one-line bar redrawn in place on a terminal, one line per change otherwise."""

    def __init__(self, stream=sys.stderr):  # noqa: ANN001
        self.stream = stream
        self.tty = stream.isatty()
        self.last = ""

    def show(self, line: str) -> None:
        if line == self.last:
            return
        self.last = line
        if self.tty:
            self.stream.write("\r\033[K" + line)
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty and self.last:
            self.stream.write("\n")
            self.stream.flush()


def status_table(detail: dict[str, Any]) -> str:
    lines = [f"mission {detail['id']} ({detail['name']}): {detail['state']}"]
    if detail.get("reason"):
        lines.append(f"  {detail['reason']}")
    lines.append(f"  {'kind':<17}{'mass kg':>9}{'depth m':>9}  {'status':<11}{'topologies':>11}"
                 f"{'best m²/s':>11}{'ETA':>9}  design")
    for d in detail["progress"]["designs"]:
        best = "-" if d["best_rate_m2s"] is None else f"{d['best_rate_m2s']:.4g}"
        kind = d["kind"] + (f" N={d['vehicle_count']}" if d["vehicle_count"] else "")
        lines.append(
            f"  {kind:<17}{d['mass_limit_kg']:>9.0f}{d['depth_m']:>9.0f}  {d['status']:<11}"
            f"{str(d['topologies_done']) + '/' + str(d['topologies_budget']):>11}{best:>11}"
            f"{_duration(d['eta_s']):>9}  {d['design_id'] if d['design_id'] is not None else '-'}"
            + (" (cached)" if d["cached"] else "")
        )
    lines.append("  " + progress_line(detail))
    return "\n".join(lines)


def fleet_text(fleet: dict[str, Any]) -> str:
    """The fleet, its mission time and the homogeneous baseline (Table II format)."""
    by_id = {str(c["id"]): c for c in fleet["candidates"]}
    lines = [f"Mission time: {fleet['mission_time_days']:.1f} days ({fleet['mission_time_s']:.0f} s)", "",
             "Fleet:",
             f"  {'design':>7}{'count':>7}{'mass kg':>10}{'depth m':>9}{'rate m²/s':>11}{'sorties/vehicle':>17}"]
    total_mass = 0.0
    for design_id, count in sorted(fleet["counts"].items(), key=lambda kv: -by_id.get(kv[0], {}).get("depth_m", 0)):
        if not count:
            continue
        c = by_id.get(str(design_id), {})
        sorties = fleet["sorties"].get(str(design_id), "-")
        total_mass += count * float(c.get("mass_kg", 0.0))
        lines.append(f"  {design_id:>7}{count:>7}{c.get('mass_kg', float('nan')):>10.1f}"
                     f"{c.get('depth_m', float('nan')):>9.0f}{c.get('survey_rate_m2s', float('nan')):>11.3f}"
                     f"{str(sorties):>17}")
    lines.append(f"  total mass {total_mass:.1f} kg")
    if fleet["homogeneous"]:
        lines += ["", "TABLE II  MISSION TIMES USING A SINGLE VEHICLE TYPE",
                  f"  {'Number of vehicles':>18}  {'Mass per vehicle (kg)':>21}  {'Mission time (days)':>19}"]
        for row in fleet["homogeneous"]:
            days = row.get("mission_time_days")
            text = f"{days:.1f}" if days is not None else (row.get("reason") or "infeasible")
            lines.append(f"  {row['vehicle_count']:>18}  {row['mass_per_vehicle_kg']:>21.0f}  {text:>19}")
    if fleet["excluded"]:
        lines += ["", "Excluded:"] + [f"  {e}" for e in fleet["excluded"]]
    return "\n".join(lines)
