"""Ray task per design search, streaming one message per evaluated topology.

`design_search` is a Ray streaming generator (a generator remote function). It
runs `core.design.topology_search.search` in a helper thread and relays its records, so
the task's own thread stays free to receive Ray's cancellation: `ray.cancel`
interrupts the relay loop, which sets the `should_stop` flag that the search
polls between topologies and inside the NLopt callbacks, then waits for the
search thread to return. The C++/NLopt loop therefore really stops; if it did
not, the controller force-kills the worker after a grace period.

`design_refine` is the monotone-library step of one cell (core.design.dominance.refine),
streamed the same way.

Artifacts (meshes and picture, `design_artifacts`, about 1 s of CPU) are made once per final
design: by a refine step for its result, by a search only when it is some task's final design
(`artifacts`; the controller passes False for a search that a refine row replaces).

Messages: the typed `workers.messages.WorkerMessage` union (topology, leaders, result,
artifacts, end), validated once here and sent through Ray as they are. A refine task's
inputs come the other way: the cell's own design and its donors' leaders, as JSON from the
database (DesignRecord), validated here, and its search's topology records (TopologyRecord,
from the database's evaluation rows), which its local search does not optimise again.
An exception in the search fails the task (not retried: Ray retries worker death only).

Worker hygiene: `ray.cancel` raises KeyboardInterrupt in the task's main thread wherever it
is. Interrupting the first import of torch or of the C++ extension leaves the worker process
broken for every later task ("Only a single TORCH_LIBRARY", "bad call flags"), so each worker
imports them when it starts (`warm_up`, Ray's worker_process_setup_hook, set by
services.ray_runtime), before it can run, hence be cancelled in, a task.
"""
from __future__ import annotations

import functools
import os
import queue
import signal
import socket
import threading
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, Any

import ray

from core.states import DesignStatus
from workers.messages import ArtifactsMessage, EndMessage, LeadersMessage, ResultMessage, TopologyMessage, WorkerMessage

if TYPE_CHECKING:  # annotations only: the tasks import core where they run, as below
    from core.catalog import Catalog
    from core.design.records import DesignRecord, TopologyRecord
    from core.design.topology_shape import ShapeCache

# How long the relay waits for the search thread after a stop request.
STOP_JOIN_S = 30.0
_POLL_S = 0.1
WARM_UP_HOOK = "workers.tasks.warm_up"
WARM_MODULES = ("core.design.native",  # the C++ extension, core.sim._native
                "core.design.dominance", "core.design.record_vehicle", "core.design.topology_search",
                "core.design.topology_problem", "core.mission.spec", "workers.artifacts")


@functools.cache
def shared() -> tuple[Catalog, ShapeCache]:
    """This worker process's catalog and topology shapes, shared by every task it runs: a
    shape depends on the topology and the catalog, not on the cell (core.design.topology_shape)."""
    from core.catalog.load import load_catalog
    from core.design.topology_shape import ShapeCache

    return load_catalog(), ShapeCache()


def warm_up() -> None:
    """Import what the tasks run (torch, the C++ extension, the search and the refine step)
    once when a Ray worker starts, so that a cancellation never interrupts an import."""
    import importlib

    import torch

    torch.set_num_threads(1)
    # Ray's (non-force) cancel raises KeyboardInterrupt in the task's main thread: that needs
    # Python's SIGINT handler. A worker inherits an ignored SIGINT from a server started in the
    # background (`nohup`, `&` in a script), and there a cancel would never reach the search.
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.default_int_handler)
    for name in WARM_MODULES:
        importlib.import_module(name)


def relay(
    produce: Callable[[Callable[[], bool]], Iterator[Any]],
    stop_join_s: float = STOP_JOIN_S,
) -> Iterator[tuple[str, Any]]:
    """Run `produce(should_stop)` in a thread; yield ("item", x) per item, then ("end", None).

    An exception in the producer is re-raised here. If this generator is closed or
    interrupted (Ray cancellation), the producer is told to stop and joined.
    """
    items: queue.Queue[tuple[str, Any]] = queue.Queue(maxsize=64)
    stop = threading.Event()

    def put(message: tuple[str, Any]) -> None:
        while not stop.is_set():
            try:
                items.put(message, timeout=_POLL_S)
                return
            except queue.Full:
                continue

    def work() -> None:
        try:
            for item in produce(stop.is_set):
                if stop.is_set():
                    return
                put(("item", item))
            put(("end", None))
        except BaseException as exc:
            put(("error", exc))

    thread = threading.Thread(target=work, name="design-search", daemon=True)
    thread.start()
    try:
        while True:
            try:
                kind, value = items.get(timeout=_POLL_S)
            except queue.Empty:
                continue
            if kind == "error":
                raise value
            yield kind, value
            if kind == "end":
                return
    finally:
        stop.set()
        thread.join(stop_join_s)


def design_artifacts(design: DesignRecord, render: bool) -> ArtifactsMessage:
    """Mesh (STL, GLB) and picture (PNG) of a best design at its depth rating; errors are
    reported, not raised."""
    out: dict[str, Any] = {}
    try:
        from core.design.record_vehicle import RecordedVehicle
        from workers.artifacts import render_png

        vehicle = RecordedVehicle.of(design)
        out["stl"], out["glb"] = vehicle.mesh("stl"), vehicle.mesh("glb")
        if render:
            out["png"] = render_png(vehicle, design.candidate.sortie_rate_m2s, design.candidate.survey_rate_m2s)
    except Exception as exc:
        out["error"] = f"{type(exc).__name__}: {exc}"
    return ArtifactsMessage(**out)


def search_messages(
    mission_spec: dict[str, Any],
    mass_limit_kg: float,
    depth_m: float,
    *,
    render: bool = True,
    artifacts: bool = True,
) -> Iterator[WorkerMessage]:
    """The message stream of one design search (the body of the Ray task); the best design's
    meshes and picture only with `artifacts`."""
    from core.design.dominance import top_k
    from core.design.topology_search import no_design_reason, search
    from core.errors import InfeasibleError
    from core.mission.spec import Mission

    mission = Mission.model_validate(mission_spec)
    where = {"pid": os.getpid(), "node": socket.gethostname()}
    best: DesignRecord | None = None
    records = []
    k = mission.search.refine_top_k
    leaders: list[DesignRecord] = []

    def produce(should_stop: Callable[[], bool]) -> Iterator[Any]:
        catalog, shapes = shared()
        return search(mission, mass_limit_kg, depth_m, should_stop=should_stop, catalog=catalog, shapes=shapes)

    stream = relay(produce)
    try:
        for kind, record in stream:
            if kind == "end":
                break
            if k and record.feasible_design is not None:
                leaders = top_k(leaders + [record.feasible_design], k)
            record = record.model_copy(update={"feasible_design": None})
            records.append(record.model_copy(update={"design": None}))
            if record.design is not None:
                best = record.design
            yield TopologyMessage(record=record, **where)
    except InfeasibleError as exc:
        yield EndMessage(status=DesignStatus.infeasible, reason=str(exc), **where)
        return
    finally:
        stream.close()  # on cancellation: stop and join the search thread now
    if k:
        yield LeadersMessage(designs=leaders)
    if best is None:
        yield EndMessage(status=DesignStatus.infeasible, reason=no_design_reason(records, mass_limit_kg, depth_m),
                         **where)
        return
    if artifacts:
        yield design_artifacts(best, render)
    yield EndMessage(status=DesignStatus.succeeded, **where)


@ray.remote(num_cpus=1, max_retries=3, num_returns="streaming")
def design_search(
    mission_spec: dict[str, Any], mass_limit_kg: float, depth_m: float, render: bool = True, artifacts: bool = True,
) -> Iterator[WorkerMessage]:
    """Ray task: one design search, one CPU, retried on worker death."""
    warm_up()  # a no-op after the worker's set-up hook (and the safety net without it)
    yield from search_messages(mission_spec, mass_limit_kg, depth_m, render=render, artifacts=artifacts)


def refine_messages(
    mission_spec: dict[str, Any],
    mass_limit_kg: float,
    depth_m: float,
    own: dict[str, Any] | None,
    donors: list[dict[str, Any]],
    *,
    render: bool = True,
    local_rounds: int | None = None,
    searched: Sequence[TopologyRecord] = (),
) -> Iterator[WorkerMessage]:
    """The message stream of one cell's monotone-library step (the body of `design_refine`).

    `own`: the cell's search result (a DesignRecord's JSON, or None); `donors`: the comparable
    cells, each {"mass_limit_kg", "depth_m", "leaders": [DesignRecord JSON]}; `searched`: the
    records of the cell's search (what its local search does not optimise again). The floors
    are the controller's, after every cell is refined."""
    from core.design.dominance import Cell, Donor, refine
    from core.design.records import DesignRecord, TopologyRecord
    from core.design.topology_problem import DesignTask
    from core.mission.spec import Mission

    mission = Mission.model_validate(mission_spec)
    where = {"pid": os.getpid(), "node": socket.gethostname()}
    catalog, shapes = shared()
    task = DesignTask.from_mission(mission, mass_limit_kg, depth_m, catalog=catalog, shapes=shapes)
    own_record = DesignRecord.model_validate(own) if own else None
    cells = [Donor(Cell(float(d["mass_limit_kg"]), float(d["depth_m"])),
                   tuple(DesignRecord.model_validate(x) for x in d.get("leaders") or ())) for d in donors]
    best = own_record

    def produce(should_stop: Callable[[], bool]) -> Iterator[Any]:
        rounds = mission.search.local_rounds if local_rounds is None else local_rounds
        return refine(task, own_record, cells, mission.search.refine_top_k, local_rounds=rounds,
                      max_iter=mission.search.slsqp_max_iter, should_stop=should_stop,
                      searched=[TopologyRecord.model_validate(r) for r in searched])

    stream = relay(produce)
    try:
        for kind, record in stream:
            if kind == "end":
                break
            if record.design is not None:
                best = record.design
            yield TopologyMessage(record=record, **where)
    finally:
        stream.close()
    if best is None:
        yield EndMessage(status=DesignStatus.infeasible, **where,
                         reason="no feasible design in this cell's search, its warm starts or its local search")
        return
    yield ResultMessage(design=best)
    yield design_artifacts(best, render)
    yield EndMessage(status=DesignStatus.succeeded, **where)


@ray.remote(num_cpus=1, max_retries=3, num_returns="streaming")
def design_refine(
    mission_spec: dict[str, Any], mass_limit_kg: float, depth_m: float, own: dict[str, Any] | None,
    donors: list[dict[str, Any]], render: bool = True, local_rounds: int | None = None,
    searched: Sequence[TopologyRecord] = (),
) -> Iterator[WorkerMessage]:
    """Ray task: one cell's monotone-library step, one CPU, retried on worker death."""
    warm_up()
    yield from refine_messages(mission_spec, mass_limit_kg, depth_m, own, donors, render=render,
                               local_rounds=local_rounds, searched=searched)
