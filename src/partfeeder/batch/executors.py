"""Where the tasks of a batch run: in this process, in local worker
processes, or on a Dask distributed cluster.

Every executor runs the same function, :func:`partfeeder.batch.tasks.run_chunk`,
on chunks of tasks, and yields each chunk's results as it completes (in
completion order; the batch sorts the rows), so the rows do not depend on
the executor.

- :class:`SerialExecutor` (``--jobs 1``): in this process.
- :class:`ProcessExecutor` (``--jobs N``, the default with all cores):
  ``concurrent.futures.ProcessPoolExecutor``; workers are forked from this
  process after the planners are imported, so imports are paid once.  A
  worker that dies (a crash in a native library) does not stop the batch:
  its chunk is re-run one task at a time in a fresh pool, and the task that
  kills a worker twice becomes an error row.
- :class:`DaskExecutor` (``--scheduler tcp://HOST:8786`` or ``--dask-local
  N``): ``Client.submit`` per chunk with Dask's ``retries`` (a task whose
  worker dies is re-run elsewhere), results through
  ``distributed.as_completed``; part files travel inside the tasks, so
  workers need no access to the catalogue.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from partfeeder.batch.tasks import ERROR, Task, TaskResult, empty_row, run_chunk, warm_up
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
    """Consecutive chunks of ``tasks`` (a part's devices stay together where
    they fit): ``size`` each, default about 8 chunks per worker, 1 to 16
    tasks per chunk.

    Examples
    --------
    >>> [len(c) for c in chunked(list(range(10)), 1, 4)]
    [4, 4, 2]
    """
    if size is None:
        size = max(1, min(16, len(tasks) // max(1, 8 * workers)))
    if size < 1:
        raise InvalidInput(f"--chunk-size must be at least 1, not {size}")
    return [list(tasks[i:i + size]) for i in range(0, len(tasks), size)]


def failed(tasks: Sequence[Task], message: str) -> list[TaskResult]:
    """Error rows for tasks whose worker failed."""
    out = []
    for t in tasks:
        row = empty_row(t)
        row.update(status=ERROR, error=message, seconds=0.0, worker="")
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

    def __exit__(self, *exc: object) -> None:
        self.close()


class SerialExecutor(Executor):
    """Every task in this process, one after the other."""

    name = "serial"

    def run(self, chunks: Sequence[Sequence[Task]]) -> Iterator[list[TaskResult]]:
        for c in chunks:
            yield run_chunk(c)


class ProcessExecutor(Executor):
    """Local worker processes (``concurrent.futures``)."""

    name = "processes"

    def __init__(self, jobs: int) -> None:
        if jobs < 1:
            raise InvalidInput(f"--jobs must be at least 1, not {jobs}")
        self.workers = jobs
        methods = multiprocessing.get_all_start_methods()
        self._ctx = multiprocessing.get_context("fork" if "fork" in methods else None)
        if "fork" in methods:
            warm_up()  # forked workers inherit the imports
        self._pool: ProcessPoolExecutor | None = None

    def _new_pool(self) -> ProcessPoolExecutor:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
        self._pool = ProcessPoolExecutor(self.workers, mp_context=self._ctx,
                                         initializer=warm_up)
        return self._pool

    def run(self, chunks: Sequence[Sequence[Task]]) -> Iterator[list[TaskResult]]:
        pending: list[tuple[Sequence[Task], int]] = [(c, 0) for c in chunks]
        while pending:
            pool = self._new_pool()
            futures: dict[Future[list[TaskResult]], tuple[Sequence[Task], int]] = {
                pool.submit(run_chunk, c): (c, n) for c, n in pending}
            pending = []
            broken = False
            while futures:
                done, _ = wait(futures, return_when=FIRST_COMPLETED)
                for f in done:
                    c, n = futures.pop(f)
                    try:
                        yield f.result()
                    except BrokenProcessPool:
                        broken = True
                        if len(c) > 1:  # find the task that kills its worker
                            pending += [([t], n) for t in c]
                        elif n < 1:
                            pending.append((c, n + 1))
                        else:
                            yield failed(c, "internal error: the worker process running this "
                                            "task died twice (a crash in a native library?)")
                if broken:  # every other future of the pool fails too: re-run them
                    for f, (c, n) in futures.items():
                        if f.done() and f.exception() is None:
                            yield f.result()
                        else:
                            pending.append((c, n))
                    futures = {}

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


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
    """

    name = "dask"

    def __init__(self, scheduler: str | None = None, local: int | None = None, *,
                 processes: bool = True, retries: int = 2) -> None:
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
        self._cluster: Any = None
        if local is not None:
            if local < 1:
                raise InvalidInput(f"--dask-local must be at least 1, not {local}")
            self._cluster = LocalCluster(
                n_workers=local, threads_per_worker=1, processes=processes,
                dashboard_address=None, silence_logs=logging.ERROR)
            self.client = Client(self._cluster)
            self.address = "LocalCluster"
        else:
            try:
                self.client = Client(scheduler, timeout="20s")
            except (OSError, TimeoutError) as exc:
                raise InvalidInput(f"cannot reach the Dask scheduler {scheduler!r}: "
                                   f"{exc}") from exc
            self.address = str(scheduler)
        self.workers = max(1, sum(int(w.get("nthreads", 1)) for w in
                                  self.client.scheduler_info()["workers"].values()))
        self.client.run(warm_up)

    def describe(self) -> str:
        return f"dask {self.address} ({self.workers} worker threads)"

    def run(self, chunks: Sequence[Sequence[Task]]) -> Iterator[list[TaskResult]]:
        from distributed import as_completed

        futures = []
        for c in chunks:
            futures.append(self.client.submit(run_chunk, c, pure=False, retries=self.retries))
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
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()
