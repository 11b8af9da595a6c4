"""The batch front door: a catalogue times a list of devices into a results
folder, on any executor, resuming what is already there."""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from partfeeder.batch.catalogue import Entry, read_catalogue
from partfeeder.batch.executors import Executor, SerialExecutor, chunked
from partfeeder.batch.results import ResultStore, sort_rows, write_tables
from partfeeder.batch.tasks import (
    DEFAULT_TIME_LIMIT,
    ERROR,
    DeviceSpec,
    check_options,
    make_tasks,
    parse_devices,
    resolve_options,
)
from partfeeder.errors import InvalidInput

__all__ = ["BatchResult", "run_batch"]

#: ``progress(done, total)``: rows finished so far (reused ones first) of all rows
Progress = Callable[[int, int], None]


@dataclass
class BatchResult:
    """What a batch run did.

    Attributes
    ----------
    rows : list of dict
        One per (part, device), sorted by part id then device order.
    computed, reused : int
        Rows computed in this run, and finished rows kept from the folder.
    seconds : float
        Wall time of the computing part of the run.
    executor : str
    files : list of Path
        The tables, the report and its figures.
    """

    rows: list[dict[str, Any]]
    computed: int
    reused: int
    seconds: float
    executor: str
    out: Path
    devices: list[str] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)

    @property
    def rate(self) -> float:
        """Rows computed per second of wall time."""
        return self.computed / self.seconds if self.seconds > 0 else float("nan")


def run_batch(
    catalogue: str | Path | Sequence[Entry],
    devices: str | Sequence[DeviceSpec],
    out: str | Path,
    *,
    options: Mapping[str, Mapping[str, Any]] | None = None,
    physics: int = 0,
    executor: Executor | None = None,
    chunk_size: int | None = None,
    retry_errors: bool = False,
    progress: Progress | None = None,
    report: bool = True,
    label: str | None = None,
    time_limit: float | None = DEFAULT_TIME_LIMIT,
) -> BatchResult:
    """Design every device for every part of a catalogue.

    Parameters
    ----------
    catalogue : path or entries
        A folder of part files, a manifest, a part file
        (:func:`partfeeder.batch.catalogue.read_catalogue`), or entries.
    devices : str or specs
        ``"push,fences,trap:gap"`` (:func:`partfeeder.batch.tasks.parse_devices`).
    out : path
        The results folder (:mod:`partfeeder.batch.results`); finished rows
        already in it are kept, not recomputed.
    options : mapping
        Device options by device name or label (:mod:`partfeeder.batch.options`).
    physics : int
        Physics runs per design where an engine models the device (fences:
        pymunk, plates: MuJoCo); 0 for none.
    executor : Executor
        Default :class:`~partfeeder.batch.executors.SerialExecutor`.
    retry_errors : bool
        Recompute finished rows whose status is ``error``.
    report : bool
        Write ``report.md`` and its figures.
    label : str, optional
        What the catalogue was, for ``batch.json`` (default: its path).
    time_limit : float or None
        Seconds (wall clock) each (part, device) task may run; a task over it
        is an error row ``"time limit of N s exceeded"`` and the batch goes on
        (:func:`partfeeder.batch.tasks.run_task`).  ``None`` or 0: no limit.
        Rows that ran into a smaller limit are recomputed.

    Raises
    ------
    InvalidInput
        A bad catalogue, device list or option (before anything runs).
    """
    out = Path(out)
    specs = parse_devices(devices) if isinstance(devices, str) else list(devices)
    if physics < 0:
        raise InvalidInput(f"--physics must be >= 0, not {physics}")
    if time_limit is not None and not (time_limit >= 0 and time_limit < float("inf")):
        raise InvalidInput(f"--time-limit must be a number of seconds >= 0, not {time_limit}")
    opts = dict(options or {})
    for s in specs:
        check_options(s, resolve_options(s, opts))
    entries = list(catalogue) if not isinstance(catalogue, str | Path) else \
        read_catalogue(catalogue, exclude=[out])
    ex = executor or SerialExecutor()
    from partfeeder.batch.executors import DaskExecutor

    tasks = make_tasks(entries, specs, opts, physics=physics,
                       ship_data=isinstance(ex, DaskExecutor), time_limit=time_limit)
    store = ResultStore(out)
    rows: dict[str, dict[str, Any]] = {}
    todo = []
    for t in tasks:
        r = store.finished(t.key)
        if r is not None and not (r.get("status") == ERROR and (
                retry_errors or _timed_out_below(r, time_limit))):
            rows[t.key] = r
        else:
            todo.append(t)
    reused = len(rows)
    total = len(tasks)
    if progress is not None:
        progress(reused, total)
    t0 = time.perf_counter()
    try:
        for results in ex.run(chunked(todo, ex.workers, chunk_size)):
            for res in results:
                store.add(res.row, res.design)
                rows[res.row["task_key"]] = res.row
            if progress is not None:
                progress(len(rows), total)
    finally:
        store.close()
    seconds = time.perf_counter() - t0
    ordered = sort_rows(rows.values(), [s.label for s in specs])
    result = BatchResult(ordered, len(todo), reused, seconds, ex.describe(), out,
                         [s.label for s in specs])
    result.files = write_tables(ordered, out)
    (out / "batch.json").write_text(json.dumps({
        "catalogue": label or (None if not isinstance(catalogue, str | Path) else str(catalogue)),
        "parts": len(entries), "devices": result.devices, "options": opts,
        "physics": physics, "time_limit": time_limit or None, "executor": result.executor,
        "rows": len(ordered),
        "computed": result.computed, "reused": reused, "seconds": seconds,
        "rows_per_second": None if not seconds else result.computed / seconds,
    }, indent=2, default=str))
    result.files.append(out / "batch.json")
    if report:
        from partfeeder.batch.report import write_report

        result.files += write_report(result)
    return result


def _timed_out_below(row: Mapping[str, Any], limit: float | None) -> bool:
    """Whether ``row`` ran into a time limit smaller than ``limit`` (``None``:
    no limit), so that running it again may finish it."""
    err = str(row.get("error") or "")
    if not err.startswith("time limit of ") or not err.endswith(" s exceeded"):
        return False
    try:
        old = float(err[len("time limit of "):-len(" s exceeded")])
    except ValueError:
        return False
    return not limit or old < limit
