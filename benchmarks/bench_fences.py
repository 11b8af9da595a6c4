"""Benchmark: shortest fence designs, graph (spec 3.2, O(n^3)) against
output-sensitive (spec 3.3, O(k n log n)), for n = 10 ... 5000 hull vertices.

Two seeded families:

* ``push``: convex parts built from a random push function with m stable
  orientations (spec Theorem 2.8, ``mechanics.construct``): about 5 hull
  vertices per stable orientation and long designs (k ~ 0.8 m) - the hard case;
* ``random``: random convex polygons with n vertices (few stable orientations,
  short designs) - the typical case.

Prints one row per part (hull vertices n, states m, fences k, seconds per
algorithm), the growth exponents (least-squares slope of log time against
log n) and the graph/output-sensitive time ratio at n = 1000 (log-linear
interpolation between the measured sizes around it).  The graph algorithm is
skipped where its predicted time exceeds ``--graph-budget`` seconds.

Run: ``python benchmarks/bench_fences.py [--quick]``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from partfeeder.feeders.fences import fence_system
from partfeeder.geometry.random import random_convex_part
from partfeeder.mechanics.construct import part_from_step_function
from partfeeder.mechanics.steps import StepFunction
from partfeeder.planning import shortest_plan
from partfeeder.planning.graph import graph_plan
from partfeeder.planning.output_sensitive import output_sensitive_plan

SEED = 20261213


def push_family(m: int, seed: int):  # type: ignore[no-untyped-def]
    """A convex part whose push function has ``m`` random steps."""
    rng = np.random.default_rng(seed)
    w = rng.uniform(0.5, 1.5, 2 * m)
    w *= 2 * math.pi / w.sum()
    b = np.concatenate([[0.0], np.cumsum(w)])
    f = StepFunction.from_steps(b[1::2], b[0:-1:2])
    return part_from_step_function(f, max_vertices=10**6, name=f"push-{m}")


def _time(fn, system, reps: int = 1) -> tuple[float, int]:  # type: ignore[no-untyped-def]
    best = math.inf
    length = -1
    for _ in range(reps):
        t = time.perf_counter()
        length = fn(system).length
        best = min(best, time.perf_counter() - t)
    return best, length


def slope(ns: list[float], ts: list[float]) -> float:
    """Least-squares exponent of ``t ~ n^e``."""
    if len(ns) < 2:
        return math.nan
    x, y = np.log(ns), np.log(ts)
    return float(np.polyfit(x, y, 1)[0])


def at(ns: list[float], ts: list[float], n0: float) -> float:
    """Time at ``n0`` by log-linear interpolation (nan outside the range)."""
    if len(ns) < 2 or not min(ns) <= n0 <= max(ns):
        return math.nan
    return float(np.exp(np.interp(math.log(n0), np.log(ns), np.log(ts))))


def run(family: str, sizes: list[int], graph_budget: float, bfs_budget: float) -> None:
    print(f"\nfamily {family!r}")
    print(f"{'n':>6} {'m':>5} {'k':>5} {'graph s':>10} {'output-s. s':>12} {'bfs s':>10}")
    rows: list[tuple[int, float, float, float]] = []
    g_last = b_last = None
    for i, size in enumerate(sizes):
        part = (push_family(max(3, round(size / 5.2)), SEED + i) if family == "push"
                else random_convex_part(size, SEED + i))
        system = fence_system(part)
        n = len(part.hull)
        t_os, k = _time(output_sensitive_plan, system, reps=3 if n < 500 else 1)
        t_g = t_b = math.nan

        def predicted(last, e: float, m: int = system.m) -> float:  # type: ignore[no-untyped-def]
            return math.inf if last is None else last[1] * (m / last[0]) ** e

        if predicted(g_last, 3.0) <= graph_budget or g_last is None:
            t_g, kg = _time(graph_plan, system)
            assert kg == k, (n, kg, k)
            g_last = (system.m, t_g)
        if predicted(b_last, 3.0) <= bfs_budget or b_last is None:
            t_b, kb = _time(shortest_plan, system)
            assert kb == k, (n, kb, k)
            b_last = (system.m, t_b)
        rows.append((n, t_g, t_os, t_b))
        fmt = lambda t: "-" if math.isnan(t) else f"{t:.4f}"  # noqa: E731
        print(f"{n:>6} {system.m:>5} {k:>5} {fmt(t_g):>10} {fmt(t_os):>12} {fmt(t_b):>10}",
              flush=True)
    ng = [r[0] for r in rows if not math.isnan(r[1]) and r[1] > 0]
    tg = [r[1] for r in rows if not math.isnan(r[1]) and r[1] > 0]
    no = [r[0] for r in rows]
    to = [r[2] for r in rows]
    eg, eo = slope(ng, tg), slope(no, to)
    print(f"growth exponent in n: graph {eg:.2f} (n <= {max(ng)}), output-sensitive {eo:.2f} "
          f"(n <= {max(no)})")
    g1, o1 = at(ng, tg, 1000), at(no, to, 1000)
    print(f"at n = 1000: graph {g1:.3f} s, output-sensitive {o1:.3f} s, ratio {g1 / o1:.1f}")
    print(f"largest hull: n = {no[-1]} designed by the output-sensitive algorithm in "
          f"{to[-1]:.2f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller sizes (a smoke run)")
    ap.add_argument("--graph-budget", type=float, default=60.0)
    ap.add_argument("--bfs-budget", type=float, default=30.0)
    a = ap.parse_args()
    if a.quick:
        push_sizes = [10, 30, 100, 300]
        rand_sizes = [10, 100, 1000]
    else:
        push_sizes = [10, 20, 50, 100, 200, 500, 1000, 1500, 2500, 5000]
        rand_sizes = [10, 30, 100, 300, 1000, 3000, 5000]
    run("push", push_sizes, a.graph_budget, a.bfs_budget)
    run("random", rand_sizes, a.graph_budget, a.bfs_budget)


if __name__ == "__main__":
    main()
