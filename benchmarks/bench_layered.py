"""Benchmark: CPU of the fence trade-off's two layered robust programmes.

For seeded random convex 20-gons (``random_convex_part``, the batch
benchmark's catalogue seed) with a fence design under the practical model:
the two :class:`~partfeeder.planning.layered.RobustLayers` of the trade-off
(most robust: ``same_mode="tie-break"``; narrowest: ``"fewest"`` at the
margin floor; both pruned to ``k + MAX_EXTRA`` fences) and their plans of
every length ``k .. k + MAX_EXTRA`` (the trade-off stops earlier on most
parts), on a fresh system per run, by two paths in the same process:

* ``arrays``: the default (every interval node's edges at once,
  :mod:`partfeeder.planning.interval_arrays`; big layers screened in arrays);
* ``loop``: the per-node scalar edges and the edge-by-edge loop (the arrays'
  thresholds set out of reach).

Both must give the same plans (checked).  The table: per number of states
``m``, the parts, the CPU ms per part of each path (the least of
``--repeat`` runs per part) and the ratio.

``--rows``: instead, the lean fences rows of ``partfeeder batch``
(``devices.design("fences", part, physics_trials=0, tradeoff_table=False)``,
the trade-off's stop rule included, infeasible parts too): CPU ms per row and
the part of it inside :class:`~partfeeder.planning.layered.RobustLayers`
(construction and plans), the least of ``--repeat`` runs per part.  It runs
on any tree with ``RobustLayers`` (to compare with an older one, put its
``src`` first on ``PYTHONPATH``).

Run:  nice -n 15 python3 benchmarks/bench_layered.py [--parts 100] [--repeat 3]
      [--seeds A:B] [--rows]
"""

from __future__ import annotations

import argparse
import math
import time
from typing import Any

SEED = 20261217


def run(system: Any, k: int, extra: int, floor: float) -> list[Any]:
    from partfeeder.errors import NoDesignExists
    from partfeeder.planning.layered import RobustLayers

    searches = {False: RobustLayers(system, same_mode="tie-break", max_length=k + extra),
                True: RobustLayers(system, min_margin=floor, same_mode="fewest",
                                   max_length=k + extra)}
    out = []
    for n in range(k, k + extra + 1):
        for narrow in (False, True):
            try:
                plan = searches[narrow].plan(n)
            except NoDesignExists:
                out.append(None)
                continue
            out.append([(s.mode, s.reorientation, s.margin) for s in plan.steps])
    return out


def time_rows(seeds: range, repeat: int) -> None:
    from partfeeder import devices
    from partfeeder.geometry.random import random_convex_part
    from partfeeder.planning import layered

    parts = [random_convex_part(20, s) for s in seeds]
    opts = {"physics_trials": 0, "tradeoff_table": False}
    inside = [0.0]
    cls = layered.RobustLayers
    init, plan = cls.__init__, cls.plan

    def timed_init(self: Any, *a: Any, **k: Any) -> None:
        t = time.process_time()
        init(self, *a, **k)
        inside[0] += time.process_time() - t

    def timed_plan(self: Any, *a: Any, **k: Any) -> Any:
        t = time.process_time()
        try:
            return plan(self, *a, **k)
        finally:
            inside[0] += time.process_time() - t

    cls.__init__, cls.plan = timed_init, timed_plan  # type: ignore[method-assign]
    lay = [math.inf] * len(parts)
    row = [math.inf] * len(parts)
    for _ in range(repeat):
        for i, part in enumerate(parts):
            inside[0] = 0.0
            t = time.process_time()
            try:
                devices.design("fences", part, opts)
            except Exception:  # noqa: BLE001 - infeasible parts cost their time too
                pass
            row[i] = min(row[i], time.process_time() - t)
            lay[i] = min(lay[i], inside[0])
    n = len(parts)
    print(f"{n} lean fences rows: {sum(row) / n * 1e3:.2f} CPU ms per row, of which "
          f"RobustLayers {sum(lay) / n * 1e3:.2f} ms (least of {repeat} runs per part)")


def main() -> None:
    from partfeeder.errors import NoDesignExists
    from partfeeder.feeders.fences import tradeoff as T
    from partfeeder.feeders.fences.model import fence_system
    from partfeeder.geometry.random import random_convex_part
    from partfeeder.planning import find_plan, layered

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", type=int, default=100)
    ap.add_argument("--seeds", default=None, help="A:B, the part seeds SEED+A .. SEED+B-1")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rows", action="store_true",
                    help="time the lean fences rows and the RobustLayers inside them")
    args = ap.parse_args()
    a, b = (0, args.parts) if args.seeds is None else map(int, args.seeds.split(":"))
    if args.rows:
        time_rows(range(SEED + a, SEED + b), args.repeat)
        return
    model = T.practical_model()
    paths = {"arrays": (layered.ARRAY_MIN_STATES, layered.ARRAY_MIN_EDGES),
             "loop": (10**9, 10**9)}
    rows: dict[int, dict[str, float]] = {}
    counts: dict[int, int] = {}
    for seed in range(SEED + a, SEED + b):
        part = random_convex_part(20, seed)
        try:
            k = find_plan(fence_system(part, model)).length
        except NoDesignExists:
            continue
        m = fence_system(part, model).m
        if m > T.TRADEOFF_MAX_STATES:
            continue
        got: dict[str, Any] = {}
        for name, (states, edges) in paths.items():
            layered.ARRAY_MIN_STATES, layered.ARRAY_MIN_EDGES = states, edges
            best = None
            for _ in range(args.repeat):
                system = fence_system(part, model)  # fresh: nothing cached
                t = time.process_time()
                got[name] = run(system, k, T.MAX_EXTRA, T.DEFAULT_MIN_MARGIN)
                dt = time.process_time() - t
                best = dt if best is None else min(best, dt)
            rows.setdefault(m, {}).setdefault(name, 0.0)
            rows[m][name] += float(best or 0.0)
        layered.ARRAY_MIN_STATES, layered.ARRAY_MIN_EDGES = paths["arrays"]
        assert got["arrays"] == got["loop"], seed
        counts[m] = counts.get(m, 0) + 1
    print(f"{'m':>3} {'parts':>5} {'loop ms':>9} {'arrays ms':>9} {'ratio':>6}")
    tot = {"loop": 0.0, "arrays": 0.0}
    for m in sorted(rows):
        r = rows[m]
        for name in tot:
            tot[name] += r[name]
        print(f"{m:3d} {counts[m]:5d} {r['loop'] / counts[m] * 1e3:9.2f} "
              f"{r['arrays'] / counts[m] * 1e3:9.2f} {r['loop'] / r['arrays']:6.2f}")
    n = sum(counts.values())
    print(f"all {n:5d} {tot['loop'] / n * 1e3:9.2f} {tot['arrays'] / n * 1e3:9.2f} "
          f"{tot['loop'] / tot['arrays']:6.2f}   (CPU ms per part, least of {args.repeat} runs; "
          "the same plans)")


if __name__ == "__main__":
    main()
