"""HTML views over the same read session as the JSON API; the report's PNGs are built on demand."""
from __future__ import annotations

import hashlib
import tempfile
import threading
from pathlib import Path

from fastapi import APIRouter, Depends, HTTPException, Request
from fastapi.responses import FileResponse, HTMLResponse
from fastapi.templating import Jinja2Templates
from sqlalchemy.orm import Session

from core.report.build import best_homogeneous, comparison, write_report
from services.api.deps import get_session
from services.db import repository as repo
from services.report_data import collect_run

router = APIRouter(include_in_schema=False)
templates = Jinja2Templates(directory=str(Path(__file__).parent / "templates"))
REPORT_FILES = {"fig3_grid.png", "fig4_fleet.png", "table2.png", "convergence.png", "index.html", "run.json"}
_report_lock = threading.Lock()


def _fmt(x, digits: int = 1) -> str:  # noqa: ANN001
    return "—" if x is None else (f"{x:.{digits}f}" if isinstance(x, (int, float)) else str(x))


templates.env.globals["fmt"] = _fmt


def _report_dir(request: Request, mission_id: int, stamp: str) -> Path:
    """Where the report of a finished mission is cached (rebuilt when its fleet changes)."""
    db_url = str(request.app.state.db.url)
    key = hashlib.sha256(f"{db_url}|{mission_id}|{stamp}".encode()).hexdigest()[:16]
    return Path(tempfile.gettempdir()) / "auvfleet-reports" / key


def _ensure_report(request: Request, session: Session, mission_id: int) -> Path:
    m = repo.get_mission(session, mission_id)
    if m is None:
        raise HTTPException(404, f"no mission with id {mission_id}")
    if m.fleet is None:
        raise HTTPException(404, f"mission {mission_id} has no fleet yet (state {m.state})")
    out = _report_dir(request, mission_id, str(m.fleet.created_at))
    with _report_lock:
        if not (out / "index.html").is_file():
            write_report(collect_run(session, mission_id), out)
    return out


@router.get("/", response_class=HTMLResponse)
def mission_list(request: Request, session: Session = Depends(get_session)) -> HTMLResponse:
    summaries, _ = repo.list_missions(session, state=None, cursor=None, limit=100)
    rows = [repo.mission_detail(session, repo.get_mission(session, s["id"])) for s in summaries]
    return templates.TemplateResponse(request, "missions.html", {"missions": rows})


@router.get("/missions/{mission_id}", response_class=HTMLResponse)
def mission_page(mission_id: int, request: Request, session: Session = Depends(get_session)) -> HTMLResponse:
    m = repo.get_mission(session, mission_id)
    if m is None:
        raise HTTPException(404, f"no mission with id {mission_id}")
    detail = repo.mission_detail(session, m)
    ctx = {"m": detail, "run": None}
    if m.fleet is not None:
        _ensure_report(request, session, mission_id)
        run = collect_run(session, mission_id)
        ctx.update(run=run, best_homog=best_homogeneous(run), comparison=comparison(run))
    return templates.TemplateResponse(request, "mission.html", ctx)


@router.get("/missions/{mission_id}/report/{name}")
def report_file(mission_id: int, name: str, request: Request,
                session: Session = Depends(get_session)) -> FileResponse:
    if name not in REPORT_FILES:
        raise HTTPException(404, f"no report file {name!r}")
    return FileResponse(_ensure_report(request, session, mission_id) / name)


@router.get("/designs/{design_id}", response_class=HTMLResponse)
def design_page(design_id: int, request: Request, session: Session = Depends(get_session)) -> HTMLResponse:
    d = repo.get_design(session, design_id)
    if d is None:
        raise HTTPException(404, f"no design with id {design_id}")
    return templates.TemplateResponse(request, "design.html", {"d": repo.design_detail(session, d)})
