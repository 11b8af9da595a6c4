"""Where the tasks of a batch run: in this process, in local worker
processes, or on a Dask distributed cluster.

Every executor runs the same function, :func:`partfeeder.batch.tasks.run_chunk`,
on chunks of tasks, and yields each chunk's results as it completes (in
completion order; the batch sorts the rows), so the rows do not depend on
the executor.

- :class:`SerialExecutor` (``--jobs 1``): in this process.
- :class:`ProcessExecutor` (``--jobs N``, the default with all cores):
  ``concurrent.futures.ProcessPoolExecutor``; workers are forked from this
  process (or from a fork server) after the planners are imported, so
  imports are paid once.  A
  worker that dies (a crash in a native library) does not stop the batch:
  the tasks lost with it run again one per unit in a fresh pool, and if a
  worker dies again, one at a time in a pool of one, where the task that
  kills its worker is found and becomes an error row.
- :class:`DaskExecutor` (``--scheduler tcp://HOST:8786`` or ``--dask-local
  N``): ``Client.submit`` per chunk with Dask's ``retries`` (a task whose
  worker dies is re-run elsewhere) and optionally ``resources``, results through
  ``distributed.as_completed``; part files travel inside the tasks, so
  workers need no access to the catalogue.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import signal
import threading
from collections.abc import Generator, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from partfeeder.batch.tasks import (
    ERROR,
    PRELOAD,
    Task,
    TaskResult,
    empty_row,
    run_chunk,
    warm_up,
    watchdog_thread,
)
from partfeeder.errors import InvalidInput

__all__ = ["Executor", "SerialExecutor", "ProcessExecutor", "DaskExecutor", "chunked",
           "default_jobs"]


def default_jobs() -> int:
    """All cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def chunked(tasks: Sequence[Task], workers: int, size: int | None = None) -> list[list[Task]]:
    """Consecutive chunks of ``tasks``: ``size`` each, default about 8 chunks
    per worker, 1 to 16 tasks per chunk, and then the last ``2 x workers``
    chunks' worth in quarter chunks (so that the workers finish together: no
    worker waits for another's last full chunk); a part's devices stay
    together where they fit (a chunk ends early rather than split a part's
    tasks, so that the part's file is parsed by one worker, once).

    Examples
    --------
    >>> [len(c) for c in chunked(list(range(10)), 1, 4)]
    [4, 4, 2]
    >>> [len(c) for c in chunked(list(range(40)), 1)]
    [5, 5, 5, 5, 5, 5, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]
    """
    tail = 0
    if size is None:
        size = max(1, min(16, len(tasks) // max(1, 8 * workers)))
        tail = min(len(tasks) // 4, 2 * max(1, workers) * size)
    if size < 1:
        raise InvalidInput(f"--chunk-size must be at least 1, not {size}")
    groups: list[list[Task]] = []
    i, n = 0, len(tasks)
    while i < n:
        part = getattr(getattr(tasks[i], "entry", None), "id", None)
        j = i + 1
        if part is not None:
            while j < n and getattr(getattr(tasks[j], "entry", None), "id", None) == part:
                j += 1
        groups.append(list(tasks[i:j]))
        i = j
    k, left = len(groups), 0
    while k > 0 and left < tail:  # the tail starts at a part's boundary
        k -= 1
        left += len(groups[k])
    return _pack(groups[:k], size) + _pack(groups[k:], max(1, size // 4))


def _pack(groups: Sequence[list[Task]], size: int) -> list[list[Task]]:
    """Groups of tasks packed into chunks of at most ``size`` (a group larger
    than that is split)."""
    out: list[list[Task]] = []
    cur: list[Task] = []
    for g in groups:
        if cur and len(cur) + len(g) > size:
            out.append(cur)
            cur = []
        while len(g) > size:  # a part with more devices than a chunk holds
            out.append(g[:size])
            g = g[size:]
        cur += g
        if len(cur) == size:
            out.append(cur)
            cur = []
    if cur:
        out.append(cur)
    return out


def failed(tasks: Sequence[Task], message: str) -> list[TaskResult]:
    """Error rows for tasks whose worker failed."""
    out = []
    for t in tasks:
        row = empty_row(t)
        row.update(status=ERROR, error=message, seconds=0.0, cpu_seconds=0.0, worker="")
        out.append(TaskResult(row, None))
    return out


class Executor:
    """Runs chunks of tasks; yields each chunk's results as it completes."""

    name = "executor"
    workers = 1

    def run(self, chunks: Sequence[Sequence[Task]]) -> Iterator[list[TaskResult]]:
        raise NotImplementedError

    def describe(self) -> str:
        return f"{self.name} ({self.workers} worker{'s' if self.workers != 1 else ''})"

    def close(self) -> None:
        """Release workers and clusters."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        self.close()


def _worker_init() -> None:
    """Local workers leave Ctrl-C to the calling process (which stops them),
    and import the planners."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warm_up()


class SerialExecutor(Executor):
    """Every task in this process, one after the other."""

    name = "serial"

    def run(self, chunks: Sequence[Sequence[Task]]) -> Iterator[list[TaskResult]]:
        for c in chunks:
            yield run_chunk(c)


def _threads() -> int:
    """Threads of this process that a fork could copy in the middle of
    something: all but the watchdogs' timer thread (the child starts its own)."""
    dog = watchdog_thread()
    return threading.active_count() - (dog is not None and dog.is_alive())


class ProcessExecutor(Executor):
    """Local worker processes (``concurrent.futures``)."""

    name = "processes"

    def __init__(self, jobs: int, start_method: str | None = None) -> None:
        if jobs < 1:
            raise InvalidInput(f"--jobs must be at least 1, not {jobs}")
        self.workers = jobs
        self._start = start_method
        self._pool: ProcessPoolExecutor | None = None

    def _context(self) -> Any:
        """``fork`` after importing the planners (workers inherit them) while
        this process has one thread; with other threads alive (a progress bar)
        forking could copy a held lock, so ``forkserver`` with the planners
        preloaded; ``spawn`` where neither exists."""
        methods = multiprocessing.get_all_start_methods()
        method = self._start
        if method is None:
            method = ("fork" if "fork" in methods and _threads() == 1 else
                      "forkserver" if "forkserver" in methods else "spawn")
        ctx = multiprocessing.get_context(method)
        if method == "fork":
            warm_up()
        elif method == "forkserver":
            ctx.set_forkserver_preload(list(PRELOAD))
        return ctx

    def run(self, chunks: Sequence[Sequence[Task]]) -> Iterator[list[TaskResult]]:
        suspects = yield from self._round(chunks, self.workers)
        if suspects:  # a worker died: every task it took down with it runs again, alone
            suspects = yield from self._round([[t] for t in suspects], self.workers)
        for t in suspects:  # it happened twice: one task at a time finds the culprit
            left = yield from self._round([[t]], 1)
            if left:
                yield failed(left, "internal error: the worker process running this task "
                                   "died (a crash in a native library?)")

    def _round(self, chunks: Sequence[Sequence[Task]],
               workers: int) -> Generator[list[TaskResult], None, list[Task]]:
        """Run ``chunks`` in a fresh pool; returns the tasks lost to a dead worker."""
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
        self._pool = pool = ProcessPoolExecutor(workers, mp_context=self._context(),
                                                initializer=_worker_init)
        futures = {pool.submit(run_chunk, c): c for c in chunks}
        lost: list[Task] = []
        while futures:
            done, _ = wait(futures, return_when=FIRST_COMPLETED)
            for f in done:
                c = futures.pop(f)
                try:
                    res = f.result()
                except BrokenProcessPool:
                    lost += c
                    continue
                yield res
        return lost

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if exc_type is not None and self._pool is not None:  # interrupted: stop the workers now
            procs = list(getattr(self._pool, "_processes", {}).values())
            self._pool.shutdown(wait=False, cancel_futures=True)
            for p in procs:
                p.terminate()
            self._pool = None
        self.close()


#: Dask settings of the clusters and clients the batch starts (a running
#: scheduler keeps its own): the event loops' health check once a second
#: instead of every 20 ms, no statistical profiler, the monitors of memory and
#: of the system at a slower pace, chunks queued on the scheduler
DASK_CONFIG = {
    "distributed.admin.tick.interval": "1s",
    # the workers' statistical profiler samples the running task's stack every
    # 10 ms (for the dashboard, which a batch does not start)
    "distributed.worker.profile.enabled": False,
    # every nanny and worker polls its process's memory every 100 ms and every
    # server its CPU, memory, network and disk every 500 ms (psutil): 27 ms of
    # CPU per second in the calling process (scheduler, client, two nannies)
    # and 10 ms per second in each worker, idle; 11 and 4 ms at these paces
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.admin.system-monitor.disk": False,
    # each single-threaded worker holds the chunk it runs and the next one
    # (ceil(2 x 1 thread)); the others wait on the scheduler for the first
    # worker that is free, also for workers that join after the batch started
    "distributed.scheduler.worker-saturation": 2.0,
}

#: seconds a ``--dask-local`` batch waits for its first worker to start
WORKER_START_TIMEOUT = 120.0

#: the module a Dask worker preloads (``dask worker --preload
#: partfeeder.batch.executors``; a ``--dask-local`` cluster's workers do):
#: it imports the planners before the worker takes its first task
#: (:func:`dask_setup`)
DASK_PRELOAD = "partfeeder.batch.executors"


def dask_setup(worker: Any = None) -> None:
    """Dask's preload hook (:data:`DASK_PRELOAD`): import the planners as the
    worker starts, in parallel with everything else that starts."""
    warm_up()


class DaskExecutor(Executor):
    """Dask distributed: a running scheduler, or a LocalCluster started here.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running scheduler (``tcp://HOST:8786``).
    local : int, optional
        Start a ``LocalCluster`` with this many single-threaded workers.
    processes : bool
        LocalCluster workers as processes (default) or threads of this process.
    retries : int
        Dask re-runs a chunk this many times when its worker dies.
    resources : dict, optional
        Worker resources each chunk needs (``{"cores": 1}``): the chunks run
        only on workers started with them (``dask worker --resources cores=4``),
        at most as many at once as the resources allow.
    """

    name = "dask"

    def __init__(self, scheduler: str | None = None, local: int | None = None, *,
                 processes: bool = True, retries: int = 2,
                 resources: dict[str, float] | None = None) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - a declared dependency
            raise InvalidInput("Dask executors need dask[distributed]: pip install "
                               "'partfeeder[batch]'") from exc
        if (scheduler is None) == (local is None):
            raise InvalidInput("give exactly one of --scheduler ADDRESS or --dask-local N")
        if retries < 0:
            raise InvalidInput(f"--retries must be >= 0, not {retries}")
        self.retries = retries
        self.resources = dict(resources) if resources else None
        self._cluster: Any = None
        import dask

        # the event-loop health check ticks every 20 ms by default in the
        # scheduler, the client and every worker: 2-4% of a core each while
        # the batch's tasks keep every core busy (measured on 2 cores).  Set
        # for the executor's lifetime (until close()): the nannies that start
        # the workers in the background read it as they start
        self._config: Any = dask.config.set(DASK_CONFIG)
        try:
            if local is not None:
                if local < 1:
                    raise InvalidInput(f"--dask-local must be at least 1, not {local}")
                # the scheduler now, the workers in the background (scale()
                # does not wait): they start, import the planners (preload)
                # and join while this process reads the catalogue and the
                # results folder and submits the work, which waits on the
                # scheduler for them
                self._cluster = LocalCluster(
                    n_workers=0, threads_per_worker=1, processes=processes,
                    dashboard_address=None, silence_logs=logging.ERROR,
                    resources=self.resources,  # its workers have what the chunks need
                    preload=[DASK_PRELOAD])
                self._cluster.scale(local)
                # by address: Client(cluster) would wait for the workers
                self.client = Client(self._cluster.scheduler_address)
                self.address = "LocalCluster"
                self.workers = local
                if self.resources:
                    # chunks that need resources are not queued on the
                    # scheduler but given to the workers there are: all of
                    # them to the first one to join, unless all have joined
                    self.client.wait_for_workers(local)
            else:
                try:
                    self.client = Client(scheduler, timeout="20s")
                except (OSError, TimeoutError) as exc:
                    raise InvalidInput(f"cannot reach the Dask scheduler {scheduler!r}: "
                                       f"{exc}") from exc
                self.address = str(scheduler)
                self.workers = max(1, sum(int(w.get("nthreads", 1)) for w in
                                          self.client.scheduler_info()["workers"].values()))
                self.client.run(warm_up)  # workers started without the preload
        except BaseException:
            self.close()
            raise

    def describe(self) -> str:
        return f"dask {self.address} ({self.workers} worker threads)"

    def run(self, chunks: Sequence[Sequence[Task]]) -> Iterator[list[TaskResult]]:
        from distributed import as_completed

        futures = []
        for c in chunks:
            futures.append(self.client.submit(run_chunk, c, pure=False, retries=self.retries,
                                              resources=self.resources))
        if self._cluster is not None and futures:
            # the workers start in the background: workers that cannot start
            # (a broken environment) must not leave the chunks waiting forever
            try:
                self.client.wait_for_workers(1, timeout=WORKER_START_TIMEOUT)
            except TimeoutError:
                self.client.cancel(futures)
                raise InvalidInput(f"no worker of the Dask LocalCluster started within "
                                   f"{WORKER_START_TIMEOUT:g} s") from None
        chunk_of = {f.key: c for f, c in zip(futures, chunks, strict=True)}
        for fut, res in as_completed(futures, with_results=True, raise_errors=False):
            c = chunk_of[fut.key]
            if isinstance(res, BaseException):
                text = str(res).strip().splitlines()
                yield failed(c, f"internal error: the Dask worker failed: "
                                f"{type(res).__name__}: {text[0] if text else ''}")
            else:
                yield res
            fut.release()

    def close(self) -> None:
        client = getattr(self, "client", None)
        if client is not None:
            client.close()
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None
        if self._config is not None:
            self._config.__exit__(None, None, None)
            self._config = None
