"""The reader of the design tasks' Ray streams: `ray.wait` over the task generators, in the
controller's own thread (no thread per stream).

A stream is at most `capacity` long-lived generators (services.controller.machine bounds
them). `read` waits up to a timeout for any of them, then takes every message that is ready
without blocking, at most MAX_MESSAGES_PER_READ per stream, so one chatty search cannot
starve the others or the controller's step. A stream ends when its generator does, or
when its task fails; its outcome is decided in one place (`outcome`), with a cancel
request taking precedence over whatever the task said last.
"""
from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import ray

from core.states import DesignStatus
from workers.messages import EndMessage, WorkerMessage

from .storage import DATABASE_DOWN
from .text import short_reason

log = logging.getLogger("auvfleet.controller")
MAX_MESSAGES_PER_READ = 64


@dataclass
class Stream:
    """A running Ray design task."""

    design_id: int
    generator: Any  # ray.ObjectRefGenerator
    cancel_requested_at: float | None = None
    forced: bool = False
    # the outcome so far: replaced by the task's EndMessage, or by its failure
    status: str = DesignStatus.failed
    error: str | None = field(default="the task stream ended without a result")


@dataclass(frozen=True)
class Ended:
    """A stream that has ended, with its design's outcome."""

    design_id: int
    status: str
    error: str | None


def outcome(exc: BaseException, cancelled: bool) -> tuple[str, str]:
    """A design's (status, error) when reading its stream raised `exc`."""
    if cancelled or isinstance(exc, ray.exceptions.TaskCancelledError):
        return DesignStatus.cancelled, "cancelled"
    if isinstance(exc, ray.exceptions.RayTaskError):  # the remote traceback to the log, its last line kept
        cause = getattr(exc, "cause", None) or exc
        last = str(cause).strip().splitlines()[-1] if str(cause).strip() else ""
        return DesignStatus.failed, f"{type(cause).__name__}: {last}"
    if isinstance(exc, ray.exceptions.RayError):  # the worker died more often than the retries allow
        return DesignStatus.failed, f"{type(exc).__name__}: {str(exc).strip().splitlines()[0]}"
    return DesignStatus.failed, short_reason(exc)


class StreamReader:
    """The open streams, keyed by design id."""

    def __init__(self, cancel_grace_s: float):
        self.cancel_grace_s = cancel_grace_s
        self.streams: dict[int, Stream] = {}

    def __len__(self) -> int:
        return len(self.streams)

    def __contains__(self, design_id: object) -> bool:
        return design_id in self.streams

    def add(self, design_id: int, generator: Any) -> None:
        self.streams[design_id] = Stream(design_id, generator)

    def cancel(self, design_id: int) -> None:
        """Ask the task to stop; kill its worker if it has not stopped `cancel_grace_s` later."""
        stream = self.streams.get(design_id)
        if stream is None:
            return
        now = time.monotonic()
        if stream.cancel_requested_at is None:
            stream.cancel_requested_at = now
            log.info("cancelling design %s", design_id)
            try:
                ray.cancel(stream.generator, force=False)
            except Exception as exc:  # Ray already gone: the stream ends on its own
                log.warning("design %s: could not cancel its task: %s", design_id, exc)
        elif not stream.forced and now - stream.cancel_requested_at > self.cancel_grace_s:
            stream.forced = True
            log.warning("design %s did not stop in %.0f s: killing its worker", design_id, self.cancel_grace_s)
            try:
                ray.cancel(stream.generator, force=True)
            except Exception:
                log.exception("force cancel failed")

    def cancel_all(self) -> None:
        for design_id in list(self.streams):
            self.cancel(design_id)

    def read(self, timeout_s: float, apply: Callable[[int, list[WorkerMessage]], None]) -> list[Ended]:
        """Wait up to `timeout_s` for a message, store every ready one with `apply(design_id,
        messages)` (a stream's ready messages together, in order), and return the streams that
        ended (no longer open). Messages whose `apply` raises DATABASE_DOWN (the database
        cannot be written after its retries) fail their design and stop its task."""
        if not self.streams:
            return []
        generators = {id(st.generator): st for st in self.streams.values()}
        waitables = [st.generator for st in self.streams.values()]
        ready, _ = ray.wait(waitables, num_returns=1, timeout=timeout_s)
        if ready:
            ready, _ = ray.wait(waitables, num_returns=len(waitables), timeout=0)
        ended = []
        for generator in ready:
            stream = generators[id(generator)]
            if self._drain(stream, apply):
                del self.streams[stream.design_id]
                ended.append(Ended(stream.design_id, stream.status, stream.error))
        return ended

    def _drain(self, stream: Stream, apply: Callable[[int, list[WorkerMessage]], None]) -> bool:
        """Read the stream's ready messages and store them; True when it has ended."""
        batch: list[WorkerMessage] = []
        ended = False
        for n in range(MAX_MESSAGES_PER_READ):
            if n and not ray.wait([stream.generator], timeout=0)[0]:
                break
            cancelled = stream.cancel_requested_at is not None
            try:
                message = ray.get(next(stream.generator))
            except StopIteration:
                if cancelled:
                    stream.status, stream.error = DesignStatus.cancelled, "cancelled"
                ended = True
                break
            except Exception as exc:
                if isinstance(exc, ray.exceptions.RayTaskError) and not cancelled:
                    log.error("design %s: its task failed:\n%s", stream.design_id, exc)
                stream.status, stream.error = outcome(exc, cancelled)
                ended = True
                break
            if cancelled:
                continue  # store nothing more; read on to the end
            if isinstance(message, EndMessage):
                stream.status, stream.error = message.status, message.reason
                continue
            batch.append(message)
        if batch:  # what was read before any cancel request, as one write
            try:
                apply(stream.design_id, batch)
            except DATABASE_DOWN as exc:  # its results cannot be stored after the retries: stop the task
                log.error("design %s: database write failed, stopping its task: %s", stream.design_id,
                          short_reason(exc))
                self._stop(stream, f"the database could not be written: {short_reason(exc)}")
                return True
            except Exception as exc:
                log.exception("design %s: its stream failed", stream.design_id)
                self._stop(stream, short_reason(exc))
                return True
        return ended

    @staticmethod
    def _stop(stream: Stream, error: str) -> None:
        stream.status, stream.error = DesignStatus.failed, error
        try:
            ray.cancel(stream.generator, force=False)
        except Exception as exc:
            log.warning("design %s: could not cancel its task: %s", stream.design_id, exc)
