"""Benchmark: verified designs per second of ``partfeeder batch``, by executor.

A catalogue of seeded random convex 20-gons (``random_convex_part``, exactly
20 vertices; ``--family simple`` for star-shaped non-convex ones), written as
JSON part files, times ``--devices`` (default push and fences, each design
verified in its exact model), run through:

* ``serial``: one process (``--jobs 1``);
* ``jobs2``: two local worker processes (``--jobs 2``);
* ``dask2``: a Dask LocalCluster with two single-threaded worker processes
  (``--dask-local 2``).

Columns: rows, wall seconds of the batch (executor start-up apart, in its own
column), verified designs per second, speed-up over serial, and the mean CPU
time of a design on its worker (what the rate would be on idle cores:
1000 / that per core).  The rows of
every executor are compared (timing columns excluded) and must be equal.
``--profile`` adds a cProfile of the serial run (the functions with the
largest cumulative time), to see what dominates a design.

Run:  nice -n 10 python benchmarks/bench_batch.py [--parts 1000] [--modes serial,jobs2,dask2]
      (or one mode at a time with ``--root DIR --modes jobs2``: the rows of every
      mode run into DIR are compared)
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", type=int, default=1000)
    ap.add_argument("--devices", default="push,fences")
    ap.add_argument("--modes", default="serial,jobs2,dask2")
    ap.add_argument("--family", choices=("convex", "simple"), default="convex")
    ap.add_argument("--vertices", type=int, default=20)
    ap.add_argument("--profile", action="store_true", help="cProfile the serial run")
    ap.add_argument("--root", type=Path, default=None,
                    help="keep the catalogue and results here (run the modes one at a time; "
                    "the rows of every mode found there are compared)")
    args = ap.parse_args()

    from partfeeder.batch import run_batch
    from partfeeder.batch.results import comparable, read_table

    tmp = args.root or Path(tempfile.mkdtemp(prefix="bench-batch-"))
    try:
        cat = tmp / "catalogue"
        if not (cat.is_dir() and len(list(cat.glob("*.json"))) == args.parts):
            shutil.rmtree(cat, ignore_errors=True)
            cat.mkdir(parents=True)
            write_catalogue(cat, args.parts, args.family, args.vertices)
        print(f"{args.parts} random {args.family} {args.vertices}-gons x {args.devices}, "
              f"every design verified in its exact model (seed {SEED})")
        print(f"{'executor':<10} {'rows':>6} {'start s':>8} {'batch s':>8} {'designs/s':>10} "
              f"{'speed-up':>9} {'cpu ms/design':>14} {'feasible':>9} {'errors':>7}")
        rows0 = None
        base = None
        same = True
        for mode in args.modes.split(","):
            t0 = time.perf_counter()
            ex = executor(mode)
            start = time.perf_counter() - t0
            prof = cProfile.Profile() if args.profile and mode == "serial" else None
            shutil.rmtree(tmp / f"out-{mode}", ignore_errors=True)  # no resuming here
            try:
                if prof is not None:
                    prof.enable()
                res = run_batch(cat, args.devices, tmp / f"out-{mode}", executor=ex,
                                report=False)
                if prof is not None:
                    prof.disable()
            finally:
                ex.close()
            rate = res.computed / res.seconds
            base = base or (rate if mode == "serial" else None)
            up = f"{rate / base:.2f}x" if base else "—"
            cpu = 1000 * sum(r["cpu_seconds"] or 0.0 for r in res.rows) / max(1, len(res.rows))
            feas = sum(r["status"] == "feasible" for r in res.rows)
            errs = sum(r["status"] == "error" for r in res.rows)
            print(f"{mode:<10} {len(res.rows):>6} {start:>8.2f} {res.seconds:>8.1f} "
                  f"{rate:>10.1f} {up:>9} {cpu:>14.1f} {feas:>9} {errs:>7}", flush=True)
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
