"""Benchmark: verified designs per second of ``partfeeder batch``, by executor.

A catalogue of seeded random convex 20-gons (``random_convex_part``, exactly
20 vertices; ``--family simple`` for star-shaped non-convex ones), written as
JSON part files, times ``--devices`` (default push and fences, each design
verified in its exact model), run in one invocation through:

* ``serial``: one process (``--jobs 1``);
* ``jobs2``: two local worker processes (``--jobs 2``);
* ``dask2``: a Dask LocalCluster with two single-threaded worker processes
  (``--dask-local 2``).

Columns: rows, executor start-up seconds (until it takes work: a Dask
LocalCluster's workers start in the background and join during the batch,
so for Dask "batch s" includes waiting for them), wall seconds of the batch, designs
per second (wall, without the start-up), speed-up over serial (wall, without
and with the start-up), the CPU the calling process spent per row (for the
parallel executors: its own serial work, collecting and writing rows, and for
Dask the scheduler's threads; ``time.process_time``), the mean CPU time of a design
on its worker (``time.thread_time``; per device on the next line), the rate
idle cores would give (workers x 1000 / CPU ms), and how much of its cores
the executor got (worker CPU / (wall x workers): on a machine shared with
other work the wall-clock columns measure the other work too, and this
column says by how much).  The rows of every executor are compared (timing
columns excluded) and must be equal.  ``--profile`` adds a cProfile of the
serial run.

Device options: ``--set DEVICE.OPTION=VALUE`` as for ``partfeeder batch``.
By default the fences device's pymunk check of the chosen design is off
(``--set fences.physics_trials=0``: it runs the belt 24 times per design,
seconds each, and is what ``partfeeder batch --physics N`` is for); every
design is still verified in its exact model.  The batch's own default
``fences.tradeoff_table=false`` (the same design, only the candidates its
choice needs laid out) applies; ``--set fences.tradeoff_table=true`` (with
``--set fences.physics_trials=0``) measures the single-part command's full
trade-off table.

Run:  nice -n 10 python benchmarks/bench_batch.py [--parts 100] [--modes serial,jobs2,dask2]
      (or one mode at a time with ``--root DIR --modes jobs2``: the rows of every
      mode run into DIR are compared; ``--results FILE`` appends one JSON line
      per mode, so that interrupted runs keep what finished; ``--repeat N`` runs
      each mode N times and keeps the run with the least CPU per design, the
      least disturbed one on a machine shared with other work)
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import pstats
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

SEED = 20261217


def write_catalogue(root: Path, n: int, family: str, vertices: int) -> None:
    from partfeeder.geometry.random import random_convex_part, random_simple_part

    make = random_convex_part if family == "convex" else random_simple_part
    for i in range(n):
        p = make(vertices, SEED + i)
        (root / f"part-{i:05d}.json").write_text(json.dumps(
            {"name": f"{family}-{vertices}-{i}", "vertices": p.vertices.tolist()}))


def executor(mode: str) -> Any:
    from partfeeder.batch.executors import DaskExecutor, ProcessExecutor, SerialExecutor

    if mode == "serial":
        return SerialExecutor()
    if mode.startswith("jobs"):
        return ProcessExecutor(int(mode[4:]))
    if mode.startswith("dask"):
        return DaskExecutor(local=int(mode[4:]))
    raise SystemExit(f"unknown mode {mode!r}: serial, jobsN or daskN")


def _run_mode(mode: str, args: Any, cat: Path, tmp: Path,
              options: dict[str, Any]) -> tuple[Any, float, Any, float, Any, float]:
    """One run of ``mode``: executor, its start-up seconds (until it takes
    work), the batch result, the calling process's CPU seconds, the profile
    (or None) and the mean task CPU."""
    from partfeeder.batch import run_batch

    t0 = time.perf_counter()
    ex = executor(mode)
    start = time.perf_counter() - t0
    prof = cProfile.Profile() if args.profile and mode == "serial" else None
    shutil.rmtree(tmp / f"out-{mode}", ignore_errors=True)  # no resuming here
    try:
        if prof is not None:
            prof.enable()
        c0 = time.process_time()
        res = run_batch(cat, args.devices, tmp / f"out-{mode}", executor=ex,
                        report=False, options=options, chunk_size=args.chunk_size)
        parent = time.process_time() - c0
        if prof is not None:
            prof.disable()
    finally:
        ex.close()
    cpu = sum(r["cpu_seconds"] or 0.0 for r in res.rows) / max(1, len(res.rows))
    return ex, start, res, parent, prof, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", type=int, default=100)
    ap.add_argument("--devices", default="push,fences")
    ap.add_argument("--modes", default="serial,jobs2,dask2")
    ap.add_argument("--family", choices=("convex", "simple"), default="convex")
    ap.add_argument("--vertices", type=int, default=20)
    ap.add_argument("--profile", action="store_true", help="cProfile the serial run")
    ap.add_argument("--set", dest="set_", action="append", default=None,
                    help="DEVICE.OPTION=VALUE (default: fences.physics_trials=0)")
    ap.add_argument("--root", type=Path, default=None,
                    help="keep the catalogue and results here (run the modes one at a time; "
                    "the rows of every mode found there are compared)")
    ap.add_argument("--results", type=Path, default=None,
                    help="append one JSON line per executor to this file")
    ap.add_argument("--chunk-size", type=int, default=None,
                    help="tasks per chunk (default: partfeeder batch's own choice)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="run each mode this many times and keep the run with the least CPU per "
                    "design (a machine shared with other work: the least disturbed run)")
    args = ap.parse_args()

    from partfeeder.batch.options import parse_set
    from partfeeder.batch.results import comparable, read_table

    options = parse_set(["fences.physics_trials=0"] if args.set_ is None else args.set_)

    tmp = args.root or Path(tempfile.mkdtemp(prefix="bench-batch-"))
    try:
        cat = tmp / "catalogue"
        if not (cat.is_dir() and len(list(cat.glob("*.json"))) == args.parts):
            shutil.rmtree(cat, ignore_errors=True)
            cat.mkdir(parents=True)
            write_catalogue(cat, args.parts, args.family, args.vertices)
        print(f"{args.parts} random {args.family} {args.vertices}-gons x {args.devices}, "
              f"every design verified in its exact model (seed {SEED}); options {options}; "
              f"load average {os.getloadavg()[0]:.1f} at the start")
        print(f"{'executor':<10} {'rows':>6} {'start s':>8} {'batch s':>8} {'designs/s':>10} "
              f"{'speed-up':>9} {'incl start':>10} {'parent ms/row':>13} {'cpu ms/design':>14} "
              f"{'idle rate':>10} {'cores got':>10} {'feasible':>9} {'errors':>7}")
        rows0 = None
        base = base_all = None
        if args.results is not None and args.results.is_file() and "serial" not in args.modes:
            # modes run one at a time: the speed-up over the last serial run recorded
            for line in args.results.read_text().splitlines():
                try:
                    r = json.loads(line)
                except ValueError:
                    continue
                if (r.get("mode") == "serial" and r.get("parts") == args.parts
                        and r.get("devices") == args.devices and r.get("options") == options):
                    base, base_all = r["rate"], r["rate_with_startup"]
        same = True
        for mode in args.modes.split(","):
            best = None
            for _ in range(max(1, args.repeat)):
                run = _run_mode(mode, args, cat, tmp, options)
                if best is None or run[5] < best[5]:
                    best = run
            assert best is not None
            ex, start, res, parent, prof, _ = best
            rate = res.computed / res.seconds
            rate_all = res.computed / (res.seconds + start)
            base = base or (rate if mode == "serial" else None)
            base_all = base_all or (rate_all if mode == "serial" else None)
            up = f"{rate / base:.2f}x" if base else "—"
            up_all = f"{rate_all / base_all:.2f}x" if base_all else "—"
            total_cpu = sum(r["cpu_seconds"] or 0.0 for r in res.rows)
            cpu = 1000 * total_cpu / max(1, len(res.rows))
            workers = ex.workers
            feas = sum(r["status"] == "feasible" for r in res.rows)
            errs = sum(r["status"] == "error" for r in res.rows)
            got = total_cpu / (res.seconds * workers)
            par = 1000 * parent / max(1, res.computed)
            print(f"{mode:<10} {len(res.rows):>6} {start:>8.2f} {res.seconds:>8.1f} "
                  f"{rate:>10.1f} {up:>9} {up_all:>10} {par:>13.2f} {cpu:>14.2f} "
                  f"{workers * 1000 / cpu:>10.0f} {got:>10.0%} {feas:>9} {errs:>7}", flush=True)
            per = {}
            for r in res.rows:
                per.setdefault(r["device"], []).append(r["cpu_seconds"] or 0.0)
            if args.results is not None:
                with args.results.open("a") as fh:
                    fh.write(json.dumps({
                        "mode": mode, "parts": args.parts, "devices": args.devices,
                        "options": options, "rows": len(res.rows), "computed": res.computed,
                        "startup_s": start, "batch_s": res.seconds, "rate": rate,
                        "rate_with_startup": rate_all, "parent_cpu_ms_per_row": par,
                        "cpu_ms_per_design": cpu, "workers": workers, "cores_got": got,
                        "cpu_ms_by_device": {d: 1000 * sum(v) / len(v) for d, v in per.items()},
                        "load_average": os.getloadavg()[0], "feasible": feas,
                        "errors": errs}) + "\n")
            print(" " * 11 + "CPU ms per design: " + ", ".join(
                f"{d} {1000 * sum(v) / len(v):.2f}" for d, v in per.items()), flush=True)
            rows = comparable(res.rows)
            if rows0 is None:
                rows0 = rows
            elif rows != rows0:
                same = False
                print(f"  rows of {mode} DIFFER from the first executor's")
            if prof is not None:
                s = io.StringIO()
                pstats.Stats(prof, stream=s).sort_stats("cumulative").print_stats(18)
                print("\n".join(line for line in s.getvalue().splitlines()
                                if line.strip())[:6000])
        if args.root is not None:  # every mode's rows kept here, from this run or earlier ones
            tables = {p.name[4:]: comparable(read_table(p)) for p in sorted(tmp.glob("out-*"))}
            first = next(iter(tables.values()))
            same = all(t == first for t in tables.values())
            print(f"modes with results in {tmp}: {', '.join(tables)}")
        print("rows identical across executors (timing columns excluded):", same)
    finally:
        if args.root is None:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
