"""Which design rows run now: the dispatch of a step (up to the free stream slots, oldest
mission first), and the designs no active mission needs any more."""
from __future__ import annotations

from collections.abc import Container
from typing import Any

from sqlalchemy import select as query
from sqlalchemy.orm import Session

from core.states import ACTIVE, FINISHED, IN_PROGRESS, DesignStatus, MissionState

from ..db.tables import DesignRow, DesignTaskRow, MissionRow, utcnow
from . import planner


def select(missions: list[MissionRow], slots: int, streaming: Container[int]) -> list[tuple[int, int, dict[str, Any]]]:
    """Mark the designs to submit now (running), up to `slots`; the other idle designs of these
    missions wait as pending. `missions`: running or refining, oldest first; `streaming`: the
    designs a task of this process streams. Returns (design id, mission id, spec) to launch."""
    to_submit: list[tuple[int, int, dict[str, Any]]] = []
    seen: set[int] = set()
    for m in missions:
        for t in m.tasks:
            for d in t.designs:
                if d.id in seen:
                    continue
                if d.id in streaming or d.status in FINISHED:
                    seen.add(d.id)
                    continue  # streaming here, or done (checked first: refine_ready reads every task)
                if d.stage == "refine" and not planner.refine_ready(m, t):
                    continue  # waits (pending) for its search and the cells it dominates
                seen.add(d.id)
                if d.stage == "refine" and d.base is not None and d.base.status == DesignStatus.failed \
                        and d.status in (DesignStatus.pending, DesignStatus.cancelled) and d.id not in streaming:
                    # a failed search is not papered over by its cell's floors: the cell fails
                    d.status, d.finished_at = DesignStatus.failed, utcnow()
                    d.error = f"its search failed: {d.base.error}"
                    continue
                if d.id in streaming or d.status in FINISHED:
                    continue  # streaming here, or done
                if slots > 0:  # new, cancelled, or orphaned by a restart
                    slots -= 1
                    d.status, d.started_at, d.error = DesignStatus.running, utcnow(), None
                    d.submissions = (d.submissions or 0) + 1
                    to_submit.append((d.id, m.id, m.spec))
                elif d.status != DesignStatus.pending:
                    d.status, d.error = DesignStatus.pending, None  # waits for a free slot
    return to_submit


def needed_elsewhere(s: Session, exclude: int | None = None) -> set[int]:
    """The design rows an active mission (other than `exclude`, and not cancelling) needs."""
    q = (query(DesignTaskRow.design_id, DesignTaskRow.search_design_id)
         .join(MissionRow, MissionRow.id == DesignTaskRow.mission_id)
         .where(MissionRow.state.in_(ACTIVE - {MissionState.cancelling})))
    if exclude is not None:
        q = q.where(MissionRow.id != exclude)
    return {i for pair in s.execute(q) for i in pair if i is not None}


def cancel_unneeded(s: Session, streaming: Container[int]) -> None:
    """Designs pending/running that no active mission needs any more become cancelled."""
    needed = needed_elsewhere(s)
    for d in s.scalars(query(DesignRow).where(DesignRow.status.in_(IN_PROGRESS))).all():
        if d.id not in needed and d.id not in streaming:
            d.status, d.finished_at = DesignStatus.cancelled, utcnow()
