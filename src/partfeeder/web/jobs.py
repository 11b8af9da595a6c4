"""A pool of worker processes for the web app's heavy computations.

Every design, validation or rendering runs in its own worker process, started
from a pre-loaded fork server (:mod:`multiprocessing`, context
``"forkserver"``), so that

- the server's event loop never runs geometry or physics,
- at most ``max_workers`` computations run at once; the others wait, and a
  free worker takes the job of the client with the fewest running jobs
  (then round robin between clients), so one user's queue of designs never holds up another
  user's, and the event loop keeps answering every page,
- a computation that exceeds the time limit, or that its user cancels, is
  killed (a thread could not be stopped),
- a crash in a computation (or a part that sends a solver into a loop) takes
  down one worker, never the server.

A job reports progress and its result through a one-way pipe; the server
keeps the events of every job so that a browser can (re)attach to a job's
event stream at any time (server-sent events, :mod:`partfeeder.web.app`).
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import multiprocessing
import os
import secrets
import sys
import time
import types
from collections import Counter, OrderedDict
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

__all__ = ["Job", "JobPool", "TooManyJobs", "DEFAULT_TIME_LIMIT",
           "DEFAULT_PHYSICS_TIME_LIMIT", "default_workers"]

#: seconds a job may run (after it left the queue) before it is killed
DEFAULT_TIME_LIMIT = 300.0

#: seconds a physics-checked design (plates in MuJoCo, fences in pymunk) may run
DEFAULT_PHYSICS_TIME_LIMIT = 1800.0

#: unfinished jobs one client may have
MAX_PER_OWNER = 64

#: finished jobs kept for their results and downloads (oldest dropped first)
KEEP_JOBS = 256


class TooManyJobs(Exception):
    """A client has as many unfinished jobs as the pool allows."""


def default_workers() -> int:
    """Worker processes by default: the number of CPU cores available."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def _no_main() -> Iterator[None]:
    """Start workers without re-running the server's ``__main__`` in them.

    A worker needs nothing from ``__main__`` (its job function lives in
    :mod:`partfeeder.web.work`); without this, :mod:`multiprocessing` would
    re-import the main script (a test runner, or a user's script without a
    main guard) in every worker.
    """
    main = sys.modules.get("__main__")
    sys.modules["__main__"] = types.ModuleType("__main__")
    try:
        yield
    finally:
        if main is not None:
            sys.modules["__main__"] = main


@dataclass
class Job:
    """One computation: its kind, state, progress events and result.

    ``state`` is ``"queued"``, ``"running"``, ``"done"``, ``"error"`` or
    ``"cancelled"``; ``events`` lists every event sent so far (dicts with a
    ``"type"`` of ``"state"``, ``"progress"``, ``"done"`` or ``"error"``).
    """

    id: str
    kind: str
    state: str = "queued"
    result: Any = None
    error: str | None = None
    events: list[dict[str, Any]] = field(default_factory=list)
    created: float = field(default_factory=time.monotonic)
    meta: dict[str, Any] = field(default_factory=dict)
    owner: str = ""
    order: int = 0
    time_limit: float = DEFAULT_TIME_LIMIT
    _go: asyncio.Event = field(default_factory=asyncio.Event, repr=False)
    _changed: asyncio.Event = field(default_factory=asyncio.Event, repr=False)
    _cancel: asyncio.Event = field(default_factory=asyncio.Event, repr=False)
    _task: asyncio.Task[None] | None = field(default=None, repr=False)

    @property
    def finished(self) -> bool:
        """Whether the job has ended (done, failed or cancelled)."""
        return self.state in ("done", "error", "cancelled")

    def _emit(self, event: dict[str, Any]) -> None:
        self.events.append(event)
        self._changed.set()
        self._changed = asyncio.Event()

    async def wait_event(self, index: int) -> list[dict[str, Any]]:
        """The events from ``index`` on, waiting until there is at least one."""
        while len(self.events) <= index and not self.finished:
            await self._changed.wait()
        return self.events[index:]

    async def wait(self) -> Job:
        """Wait until the job has ended; returns the job."""
        while not self.finished:
            await self._changed.wait()
        return self

    def public(self) -> dict[str, Any]:
        """The job's status as the API reports it (without the result)."""
        last = next((e for e in reversed(self.events) if e["type"] == "progress"), None)
        return {"id": self.id, "kind": self.kind, "state": self.state, "error": self.error,
                "progress": last, "start_order": self.meta.get("start_order"),
                "time_limit": self.time_limit}


class JobPool:
    """Runs jobs ``fn(payload, progress)`` of :mod:`partfeeder.web.work` in
    worker processes, at most ``max_workers`` at once, each for at most
    ``time_limit`` seconds.

    Create it inside a running event loop (the web app does so at start-up)
    and :meth:`close` it when done.
    """

    def __init__(self, max_workers: int | None = None,
                 time_limit: float = DEFAULT_TIME_LIMIT,
                 max_per_owner: int = MAX_PER_OWNER,
                 env: dict[str, str] | None = None) -> None:
        from partfeeder.web.work import settings

        self.max_workers = max_workers or default_workers()
        self.max_per_owner = max_per_owner
        self.time_limit = float(time_limit)
        #: the settings every job runs with (:func:`partfeeder.web.work.settings`
        #: of the server's environment when the pool was made), sent to each
        #: worker explicitly: a job's output never depends on the environment
        #: the shared fork server happened to start in
        self.env = dict(settings() if env is None else env)
        self.jobs: OrderedDict[str, Job] = OrderedDict()
        self._waiting: list[Job] = []
        self._busy = 0
        self._by_owner: Counter[str] = Counter()
        self._orders = itertools.count()
        self._started = itertools.count()
        self._served: dict[str, int] = {}
        self._ctx = multiprocessing.get_context("forkserver")
        self._ctx.set_forkserver_preload(["partfeeder.web.work"])
        self._readers = ThreadPoolExecutor(self.max_workers + 1,
                                           thread_name_prefix="partfeeder-job")
        self._procs: dict[str, Any] = {}

    # ------------------------------------------------------------------ API
    def submit(self, kind: str, payload: dict[str, Any], owner: str = "",
               time_limit: float | None = None, **meta: Any) -> Job:
        """Queue a job of ``kind`` (a function name in
        :data:`partfeeder.web.work.JOBS`) for ``owner`` (a client); returns it
        at once.  It may run ``time_limit`` seconds (default: the pool's).

        Raises
        ------
        TooManyJobs
            If ``owner`` already has :attr:`max_per_owner` unfinished jobs.
        """
        mine = sum(1 for j in self.jobs.values() if j.owner == owner and not j.finished)
        if mine >= self.max_per_owner:
            raise TooManyJobs(f"too many jobs: {mine} of yours are queued or running (at most "
                              f"{self.max_per_owner}); wait for them or cancel some")
        job = Job(id=secrets.token_hex(8), kind=kind, meta=meta, owner=owner,
                  order=next(self._orders))
        job.time_limit = self.time_limit if time_limit is None else float(time_limit)
        self.jobs[job.id] = job
        self._forget_old()
        job._emit({"type": "state", "state": "queued"})
        job._task = asyncio.get_running_loop().create_task(self._run(job, payload))
        return job

    def get(self, job_id: str) -> Job | None:
        """The job with this id, if the server still keeps it."""
        return self.jobs.get(job_id)

    def cancel(self, job: Job) -> bool:
        """Cancel a queued or running job (its worker is killed); returns
        whether it was still unfinished."""
        if job.finished:
            return False
        job._cancel.set()
        proc = self._procs.get(job.id)
        if proc is not None:
            with contextlib.suppress(Exception):
                proc.kill()
        return True

    @property
    def running(self) -> int:
        """Jobs running in a worker now."""
        return self._busy

    @property
    def queued(self) -> int:
        """Jobs waiting for a worker."""
        return len(self._waiting)

    async def close(self) -> None:
        """Cancel every unfinished job and stop the reader threads."""
        for job in list(self.jobs.values()):
            self.cancel(job)
        for job in list(self.jobs.values()):
            if job._task is not None:
                with contextlib.suppress(Exception):
                    await job._task
        self._readers.shutdown(wait=False, cancel_futures=True)

    # ------------------------------------------------------------ internals
    def _forget_old(self) -> None:
        while len(self.jobs) > KEEP_JOBS:
            old = next((j for j in self.jobs.values() if j.finished), None)
            if old is None:
                break
            del self.jobs[old.id]

    async def _run(self, job: Job, payload: dict[str, Any]) -> None:
        loop = asyncio.get_running_loop()
        self._waiting.append(job)
        self._dispatch()
        go = loop.create_task(job._go.wait())
        canceller = loop.create_task(job._cancel.wait())
        await asyncio.wait({go, canceller}, return_when=asyncio.FIRST_COMPLETED)
        go.cancel()
        canceller.cancel()
        if not job._go.is_set():  # cancelled while queued
            self._waiting.remove(job)
            self._finish(job, "cancelled", error="cancelled")
            return
        try:
            await self._run_in_worker(job, payload, loop)
        finally:
            self._busy -= 1
            self._by_owner[job.owner] -= 1
            self._dispatch()

    def _dispatch(self) -> None:
        """Start waiting jobs while workers are free: the job of the owner
        with the fewest running jobs, then of the owner served least recently
        (round robin), then the oldest; so one user's queue of designs never
        holds up another user's."""
        while self._busy < self.max_workers and self._waiting:
            job = min(self._waiting, key=lambda j: (self._by_owner[j.owner],
                                                    self._served.get(j.owner, -1), j.order))
            self._waiting.remove(job)
            self._busy += 1
            self._by_owner[job.owner] += 1
            job.meta["start_order"] = self._served[job.owner] = next(self._started)
            job._go.set()

    async def _run_in_worker(self, job: Job, payload: dict[str, Any],
                             loop: asyncio.AbstractEventLoop) -> None:
        from partfeeder.web import work

        recv, send = self._ctx.Pipe(duplex=False)
        proc = self._ctx.Process(target=work.run_job, args=(job.kind, payload, send, self.env),
                                 daemon=True, name=f"partfeeder-{job.kind}")
        try:
            with _no_main():
                proc.start()
        except Exception as exc:  # pragma: no cover - fork server failure
            self._finish(job, "error", error=f"internal error: cannot start a worker: {exc}")
            return
        send.close()
        self._procs[job.id] = proc
        job.state = "running"
        job._emit({"type": "state", "state": "running"})
        messages: asyncio.Queue[tuple[str, Any] | None] = asyncio.Queue()

        def reader() -> None:
            try:
                while True:
                    msg = recv.recv()
                    loop.call_soon_threadsafe(messages.put_nowait, msg)
                    if msg[0] in ("done", "error"):
                        break
            except (EOFError, OSError):
                pass
            finally:
                loop.call_soon_threadsafe(messages.put_nowait, None)

        reading = loop.run_in_executor(self._readers, reader)
        deadline = loop.time() + job.time_limit
        try:
            while True:
                remaining = deadline - loop.time()
                getter = loop.create_task(messages.get())
                canceller = loop.create_task(job._cancel.wait())
                done, _ = await asyncio.wait({getter, canceller}, timeout=max(remaining, 0),
                                             return_when=asyncio.FIRST_COMPLETED)
                canceller.cancel()
                if getter not in done:
                    getter.cancel()
                    proc.kill()
                    if job._cancel.is_set():
                        self._finish(job, "cancelled", error="cancelled")
                    else:
                        self._finish(job, "error", error=(
                            f"time limit exceeded: the computation ran longer than "
                            f"{job.time_limit:g} s and was stopped"))
                    return
                msg = getter.result()
                if msg is None:
                    if job._cancel.is_set():
                        self._finish(job, "cancelled", error="cancelled")
                    else:
                        self._finish(job, "error", error="internal error: the worker process "
                                     f"ended unexpectedly (exit code {proc.exitcode})")
                    return
                tag, body = msg
                if tag == "progress":
                    job._emit({"type": "progress", **body})
                elif tag == "done":
                    self._finish(job, "done", result=body)
                    return
                else:
                    self._finish(job, "error", error=str(body))
                    return
        finally:
            self._procs.pop(job.id, None)
            with contextlib.suppress(Exception):
                if proc.is_alive():
                    proc.kill()
                await loop.run_in_executor(None, proc.join, 5)
                proc.close()
            with contextlib.suppress(Exception):
                await reading
            recv.close()

    def _finish(self, job: Job, state: str, *, result: Any = None,
                error: str | None = None) -> None:
        job.state = state
        job.result = result
        job.error = error
        if state == "done":
            job._emit({"type": "done"})
        else:
            job._emit({"type": "error" if state == "error" else "cancelled", "message": error})
