"""Benchmark: what a user waits for - end-to-end ``partfeeder`` commands.

Prints, in one run:

* wall and CPU time (the child process's user + system time, which a loaded
  machine inflates less than wall time) of ``push``, ``squeeze`` and
  ``fences`` on small parts (the bracket, a random 20-gon) and on big ones:
  a random 10^4-vertex hull (``push``), a near-regular 256-gon (``squeeze``),
  a near-regular 300-gon and a ~5000-vertex part built from a random push
  function (spec Theorem 2.8, ``mechanics.construct``; ``fences``), each with
  the ratio to the small part (``fences`` with ``--physics-trials 0``: the
  pymunk check of the chosen design runs the belt 24 times, seconds each; the
  small random 20-gon is the first from the seed with a fence design under
  the default angles);
* the CLI's start-up: ``partfeeder --help`` and which heavy modules a small
  ``push`` loads;
* the graph / output-sensitive CPU time ratio at n = 1000 hull vertices on the
  hard family of ``bench_fences.py`` (parts from random push functions, long
  designs), same part and seed;
* the CPU time of one verified fence design of a random and of a
  near-regular 20-gon: the shortest design (spec 3.3, the planner) plus its
  exact verification, and the fences device's default path
  (``partfeeder.devices.design("fences", part, physics_trials=0)``: the
  trade-off of up to ten candidate designs, each laid out on the belt, then
  the exact verification; the pymunk check off);
* ``--peer PATH`` (a checkout of BerkeleyAutomation/part-feeder): squeeze
  plans against that engine on the same integer parts, a short run of
  ``bench_peer.py`` (the full table: ``python benchmarks/bench_peer.py PATH``).

Every command's output must say ``verified``; the run fails otherwise.  Seeded.

Run: ``python benchmarks/bench_cli.py [--quick] [--peer PATH] [--sections small,...]``
(``--sections small``: only the CPU time of the verified 20-gon fence designs).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_fences import SEED, push_family  # noqa: E402

from partfeeder.geometry.random import near_regular_part, random_convex_part  # noqa: E402


def _save(part, path: Path) -> Path:  # type: ignore[no-untyped-def]
    path.write_text(json.dumps({"name": part.name, "units": "mm",
                                "vertices": np.asarray(part.vertices).tolist()}))
    return path


def _cli(*args: str, check: bool = True) -> tuple[float, float, str]:
    """(wall s, CPU s, stdout) of one ``partfeeder`` command in a fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "partfeeder.cli.main", *args],
                       capture_output=True, text=True, env={**os.environ, "COLUMNS": "200"})
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if check and (r.returncode != 0 or "verified" not in r.stdout):
        raise SystemExit(f"partfeeder {' '.join(args)} failed ({r.returncode}): "
                         f"{r.stderr.strip()[:300]}")
    return wall, cpu, r.stdout


def _best(*args: str, reps: int) -> tuple[float, float]:
    runs = [_cli(*args)[:2] for _ in range(reps)]
    return min(w for w, _ in runs), min(c for _, c in runs)


#: the fences command's pymunk check of the chosen design (24 belt runs per
#: design, seconds each) is off here: this measures planning and the exact model
FLAGS = {"fences": ("--physics-trials", "0")}


def commands(tmp: Path, quick: bool) -> None:
    from partfeeder import devices
    from partfeeder.errors import NoDesignExists

    seed = SEED  # the first random 20-gon with a fence design under the default angles
    while True:
        try:
            devices.design("fences", random_convex_part(20, seed), physics_trials=0)
            break
        except NoDesignExists:
            seed += 1
    small = {
        "bracket": Path(__file__).resolve().parents[1] / "src/partfeeder/data/example_part.json",
        "random 20-gon": _save(random_convex_part(20, seed), tmp / "r20.json"),
    }
    big = [
        ("push", "random 10^4-vertex hull", random_convex_part(10_000, SEED)),
        ("squeeze", "near-regular 256-gon", near_regular_part(256, SEED)),
        ("fences", "near-regular 300-gon", near_regular_part(300, SEED)),
    ]
    if not quick:
        big.append(("fences", "push-function part", push_family(round(5000 / 5.2), SEED)))
    print("end-to-end CLI (best of 3 for small parts, one run for big ones)")
    print(f"{'command':<8} {'part':<28} {'n':>6} {'wall s':>8} {'CPU s':>7} {'x small':>8}")
    base: dict[str, float] = {}
    for cmd in ("push", "squeeze", "fences"):
        for name, path in small.items():
            w, c = _best(cmd, str(path), *FLAGS.get(cmd, ()), reps=3)
            n = len(json.loads(path.read_text())["vertices"])
            print(f"{cmd:<8} {name:<28} {n:>6} {w:>8.2f} {c:>7.2f} {'':>8}", flush=True)
            base[cmd] = max(base.get(cmd, 0.0), c)
    for cmd, name, part in big:
        path = _save(part, tmp / f"{cmd}-{len(part.hull)}.json")
        w, c, out = _cli(cmd, str(path), *FLAGS.get(cmd, ()))
        label = f"{name}"
        n = len(part.hull)
        print(f"{cmd:<8} {label:<28} {n:>6} {w:>8.2f} {c:>7.2f} {c / base[cmd]:>8.1f}",
              flush=True)
        if cmd == "fences":
            k = next((ln for ln in out.splitlines() if " fences (" in ln), "").strip()
            print(f"{'':<8} {'':<28} {'':>6} design: {k}")


def startup() -> None:
    w, c = _best("--help", reps=3)
    print(f"\nstart-up: partfeeder --help {w:.2f} s wall, {c:.2f} s CPU")
    code = ("import sys, partfeeder.cli.main, partfeeder.feeders.jaw, partfeeder.io.parts, "
            "partfeeder.simulation.push; print(' '.join(m for m in ('networkx', 'scipy', "
            "'shapely', 'matplotlib') if m in sys.modules) or 'none')")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    print(f"heavy modules loaded by a push: {r.stdout.strip()} (networkx only where the graph "
          "planner runs)")
    r = subprocess.run([sys.executable, "-X", "importtime", "-c", "import partfeeder.cli.main"],
                       capture_output=True, text=True)
    total = 0
    for line in r.stderr.splitlines():
        parts = line.split("|")
        if len(parts) == 3 and parts[2].strip() == "partfeeder.cli.main":
            total = int(parts[1])
    print(f"-X importtime: partfeeder.cli.main {total / 1e6:.3f} s cumulative")


def ratio() -> None:
    from partfeeder.feeders.fences import fence_system
    from partfeeder.planning.graph import graph_plan
    from partfeeder.planning.output_sensitive import output_sensitive_plan

    part = push_family(round(1000 / 5.2), SEED + 6)  # bench_fences' part at n ~ 1000
    system = fence_system(part)

    def cpu(fn, reps: int) -> tuple[float, int]:  # type: ignore[no-untyped-def]
        best, k = math.inf, -1
        for _ in range(reps):
            t = time.process_time()
            k = fn(system).length
            best = min(best, time.process_time() - t)
        return best, k

    to, ko = cpu(output_sensitive_plan, 3)
    tg, kg = cpu(graph_plan, 1)
    assert ko == kg, (ko, kg)
    print(f"\nhard family, n = {len(part.hull)} (m = {system.m} states, k = {ko} fences): graph "
          f"{tg:.2f} s, output-sensitive {to:.3f} s CPU, ratio {tg / to:.0f}")


def small_fence_cpu() -> None:
    from partfeeder import devices
    from partfeeder.feeders.fences.design import design_fences, verify_design

    print("\nverified shortest fence design of a 20-gon, CPU per design (mean of 200)")
    for name, part in (("random 20-gon", random_convex_part(20, SEED)),
                       ("near-regular 20-gon", near_regular_part(20, SEED))):
        d = design_fences(part)
        assert verify_design(d).verified
        reps = 200
        # a fresh part object each time: nothing the fences remember of a part
        # (its fence functions) is reused between repetitions
        copies = [type(part).from_vertices(part.vertices, name=part.name) for _ in range(reps)]
        t_design = t_verify = 0.0
        verdicts = []
        for p in copies:  # design, then its verification, as the fences command does
            t = time.process_time()
            d = design_fences(p)
            t1 = time.process_time()
            s = verify_design(d)
            verdicts.append(s.verified)  # the verdict is part of the verification
            t2 = time.process_time()
            t_design += t1 - t
            t_verify += t2 - t1
        assert all(verdicts)
        td, tv = t_design / reps * 1e3, t_verify / reps * 1e3
        print(f"  {name:<20} m = {d.system.m:>3}, {d.length:>2} fences: design {td:.3f} ms "
              f"+ verification {tv:.3f} ms = {td + tv:.3f} ms ({len(s.initial)} starts)")
    print("fences device, default design to build (trade-off, belt layouts, exact "
          "verification; pymunk check off), CPU per design: the first 10 random 20-gons "
          "(seeds from SEED) with a design under the default practical angles")
    from partfeeder.errors import NoDesignExists

    done, tried, cpu = 0, 0, 0.0
    while done < 10:
        part = random_convex_part(20, SEED + tried)
        tried += 1
        t = time.process_time()
        try:
            devices.design("fences", part, physics_trials=0)
        except NoDesignExists:
            continue
        cpu += time.process_time() - t
        done += 1
    print(f"  random 20-gon        {cpu / done * 1e3:.1f} ms ({tried - done} of {tried} parts "
          "had no design)")


def peer(path: str | None) -> None:
    if not path or not Path(path).is_dir():
        print("\npeer comparison skipped (give --peer PATH to a BerkeleyAutomation/part-feeder "
              "checkout)")
        return
    print(f"\npeer comparison with {path} (short run of bench_peer.py)", flush=True)
    subprocess.run([sys.executable, str(Path(__file__).resolve().parent / "bench_peer.py"),
                    path, "--sizes", "16,64,256", "--seeds", "1", "--repeats", "1"], check=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the 5000-vertex fence design")
    ap.add_argument("--peer", default=None, help="checkout of BerkeleyAutomation/part-feeder")
    ap.add_argument("--sections", default=",".join(SECTIONS),
                    help=f"comma-separated subset of {', '.join(SECTIONS)} (default: all)")
    a = ap.parse_args()
    chosen = [x.strip() for x in a.sections.split(",") if x.strip()]
    unknown = sorted(set(chosen) - set(SECTIONS))
    if unknown:
        ap.error(f"unknown section(s) {', '.join(unknown)}; use {', '.join(SECTIONS)}")
    if "commands" in chosen:
        with tempfile.TemporaryDirectory() as d:
            commands(Path(d), a.quick)
    if "startup" in chosen:
        startup()
    if "ratio" in chosen:
        ratio()
    if "small" in chosen:
        small_fence_cpu()
    if "peer" in chosen:
        peer(a.peer)


#: what ``--sections`` selects from (in this order)
SECTIONS = ("commands", "startup", "ratio", "small", "peer")


if __name__ == "__main__":
    main()
