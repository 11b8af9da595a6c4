"""``partfeeder batch CATALOGUE``: every device for every part of a catalogue
(docs/batch.md)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Annotated, Any

import typer

from partfeeder.cli.common import console, emit_json, err_console, guarded

__all__ = ["register", "DEFAULT_DEVICES"]

#: what ``--devices`` runs when not given (polyhedral devices are n/a for planar parts)
DEFAULT_DEVICES = "push,squeeze,fences,pull,trap:balcony,trap:gap,jaw3d,plates"


def _progress_bar() -> Any:
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        ProgressColumn,
        TaskProgressColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.text import Text

    class RateColumn(ProgressColumn):  # type: ignore[misc]
        """Rows per second over the last seconds."""

        def render(self, task: Any) -> Text:
            s = task.finished_speed or task.speed
            return Text("— rows/s" if s is None else f"{s:.3g} rows/s", style="progress.data.speed")

    return Progress("[progress.description]{task.description}", BarColumn(),
                    MofNCompleteColumn(), TaskProgressColumn(), RateColumn(),
                    TimeElapsedColumn(), "ETA", TimeRemainingColumn(), console=err_console,
                    disable=not err_console.is_terminal)


def _resources(text: str | None) -> dict[str, float] | None:
    """``--dask-resources NAME=N,...``.

    Examples
    --------
    >>> _resources("cores=1, mem=2.5")
    {'cores': 1.0, 'mem': 2.5}
    """
    from partfeeder.errors import InvalidInput

    if text is None:
        return None
    out = {}
    for tok in (t.strip() for t in text.split(",") if t.strip()):
        name, eq, value = tok.partition("=")
        try:
            v = float(value)
        except ValueError:
            v = math.nan
        if not eq or not name.strip() or not (math.isfinite(v) and v > 0):
            raise InvalidInput(f"--dask-resources: {tok!r} is not NAME=N with N > 0")
        out[name.strip()] = v
    return out or None


def register(app: typer.Typer) -> None:
    @app.command("batch")
    @guarded
    def batch_cmd(
        catalogue: Annotated[Path, typer.Argument(
            help="Folder of part files (searched recursively), a CSV/JSON manifest, or a "
            "part file.")],
        out: Annotated[Path, typer.Option(
            "--out", help="Results folder; re-running on it resumes (finished rows are kept)."
        )],
        devices: Annotated[str, typer.Option(
            "--devices", help="Comma-separated devices: push, squeeze[:push-grasp], fences, "
            "pull, trap:KIND (balcony, reverse-balcony, balcony-pair, gap, canyon, slot, "
            "polygon), jaw3d, plates.")] = DEFAULT_DEVICES,
        options_file: Annotated[Path | None, typer.Option(
            "--options", help="Device options, TOML or JSON: one table per device, e.g. "
            "\\[fences] friction = 0.2 (default: every device's defaults).")] = None,
        set_: Annotated[list[str] | None, typer.Option(
            "--set", help="One device option, DEVICE.OPTION=VALUE (e.g. fences.friction=0.2); "
            "repeatable; wins over --options (default: none).")] = None,
        physics: Annotated[int, typer.Option(
            "--physics", help="Physics runs per design where an engine models the device "
            "(fences: pymunk, plates: MuJoCo).")] = 0,
        jobs: Annotated[int | None, typer.Option(
            "--jobs", "-j", help="Local worker processes (default: all cores; 1 runs in this "
            "process).")] = None,
        scheduler: Annotated[str | None, typer.Option(
            "--scheduler", help="Run on a Dask cluster: the scheduler's address, "
            "tcp://HOST:8786 (default: local processes, --jobs).")] = None,
        dask_local: Annotated[int | None, typer.Option(
            "--dask-local", help="Run on a Dask LocalCluster with N single-threaded "
            "workers (default: local processes, --jobs).")] = None,
        retries: Annotated[int, typer.Option(
            "--retries", help="Dask: re-run a chunk this often when its worker dies.")] = 2,
        dask_resources: Annotated[str | None, typer.Option(
            "--dask-resources", help="Dask: worker resources each unit of work needs, "
            "NAME=N,... (workers started with dask worker --resources; default: none).")] = None,
        chunk_size: Annotated[int | None, typer.Option(
            "--chunk-size", help="Tasks per unit of work (default: about 8 units per "
            "worker, at most 16 tasks).")] = None,
        retry_errors: Annotated[bool, typer.Option(
            "--retry-errors", help="Recompute finished rows whose status is error.")] = False,
        time_limit: Annotated[float, typer.Option(
            "--time-limit", help="Seconds each (part, device) may run; one over it is an "
            "error row and the batch goes on (0: no limit).")] = 300.0,
        chord_tolerance: Annotated[float | None, typer.Option(
            "--chord-tolerance", help="Chord tolerance for arcs in DXF/SVG (manifest entries "
            "may set their own; default: 0.05 in the part's units).")] = None,
        report: Annotated[bool, typer.Option(
            "--report/--no-report", help="Write report.md with figures.")] = True,
        json_out: Annotated[bool, typer.Option(
            "--json", help="Print a summary of the batch as JSON.")] = False,
    ) -> None:
        """Design every device for every part of a catalogue: one row per (part, device)
        in Parquet and CSV, every design's JSON, and a report."""
        from partfeeder.batch.catalogue import read_catalogue
        from partfeeder.batch.executors import (
            DaskExecutor,
            Executor,
            ProcessExecutor,
            SerialExecutor,
            default_jobs,
        )
        from partfeeder.batch.options import load_options, merge_options, parse_set
        from partfeeder.batch.report import device_summary
        from partfeeder.batch.run import run_batch
        from partfeeder.batch.tasks import parse_devices
        from partfeeder.errors import InvalidInput

        specs = parse_devices(devices)
        options = merge_options(load_options(options_file) if options_file else {},
                                parse_set(set_ or []))
        if chord_tolerance is not None and not (math.isfinite(chord_tolerance)
                                                and chord_tolerance > 0):
            raise InvalidInput("--chord-tolerance must be a positive number")
        if (scheduler is not None or dask_local is not None) and jobs is not None:
            raise InvalidInput("--jobs is for local processes; with Dask the cluster's "
                               "workers run the tasks")
        from partfeeder.io.kinds import require_catalogue

        require_catalogue(catalogue)  # not a design, a trap file, binary data, empty
        ex: Executor
        if scheduler is not None or dask_local is not None:
            # a LocalCluster's workers start while the catalogue is read
            ex = DaskExecutor(scheduler, dask_local, retries=retries,
                              resources=_resources(dask_resources))
        else:
            n = default_jobs() if jobs is None else jobs
            ex = SerialExecutor() if n == 1 else ProcessExecutor(n)
        try:
            entries = read_catalogue(catalogue, exclude=[out])
        except BaseException:
            ex.close()
            raise
        if chord_tolerance is not None:
            entries = [e if e.chord_tolerance is not None else
                       dataclasses.replace(e, chord_tolerance=chord_tolerance) for e in entries]
        with ex, _progress_bar() as bar:
            task = bar.add_task("batch", total=None)

            def progress(done: int, total: int) -> None:
                if bar.tasks[0].total is None:
                    bar.update(task, total=total, completed=done)
                else:
                    bar.update(task, completed=done)

            res = run_batch(entries, specs, out, options=options, physics=physics,
                            executor=ex, chunk_size=chunk_size, retry_errors=retry_errors,
                            progress=progress, report=report, label=str(catalogue),
                            time_limit=time_limit)
        summary = device_summary(res.rows, res.devices)
        if json_out:
            emit_json({"schema": "partfeeder/batch@1", "out": str(out), "rows": len(res.rows),
                       "computed": res.computed, "reused": res.reused,
                       "seconds": res.seconds, "executor": res.executor,
                       "devices": [{k: v for k, v in s.items() if k != "lengths"}
                                   for s in summary]})
            return
        from rich.table import Table

        t = Table(title=f"{len({r['part_id'] for r in res.rows})} parts × {len(res.devices)} "
                        f"devices: {len(res.rows)} rows")
        for col in ("device", "parts", "feasible", "infeasible", "errors", "share fed",
                    "median length"):
            t.add_column(col, justify="left" if col == "device" else "right")
        for s in summary:
            share = "—" if not math.isfinite(s["share"]) else f"{100 * s['share']:.0f}%"
            t.add_row(s["device"], str(s["applies"]), str(s["feasible"]), str(s["infeasible"]),
                      str(s["errors"]), share,
                      "—" if s["median_length"] is None else f"{s['median_length']:g}")
        console.print(t)
        rate = f", {res.rate:.3g} rows/s" if res.computed and res.seconds > 0 else ""
        console.print(f"{res.computed} rows computed in {res.seconds:.1f} s{rate} "
                      f"({res.executor}), {res.reused} kept from earlier runs")
        console.print(f"results in {out}: results.parquet, results.csv, designs/"
                      + (", report.md" if report else ""))
