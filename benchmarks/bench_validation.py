"""Validation benchmarks (seeded): Monte Carlo trials per second, the robust
planner's growth with the number of states, physics runs per second.

Usage::

    python benchmarks/bench_validation.py            # everything (a few minutes)
    python benchmarks/bench_validation.py tolerance  # Monte Carlo vs hull size
    python benchmarks/bench_validation.py robust     # most robust plan vs states
    python benchmarks/bench_validation.py physics    # pymunk runs and MuJoCo drops per second

Each mode prints a table; ``tolerance`` and ``robust`` also print the growth
exponent ``e`` of the time with the hull size (time ~ n^e, least squares on
log-log).  Timings depend on the machine's load; the exponents much less.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from partfeeder.feeders.jaw import MODEL, jaw_system, plan_push, push_plan_json  # noqa: E402
from partfeeder.geometry import Part  # noqa: E402
from partfeeder.planning import shortest_plan  # noqa: E402
from partfeeder.planning.robust import most_robust_plan  # noqa: E402
from partfeeder.validation.tolerance import ToleranceSpec, monte_carlo  # noqa: E402

SEED = 2026


def near_regular(n: int, rng: np.random.Generator) -> Part:
    """A convex n-gon with jittered radii (all vertices on the hull)."""
    a = 2 * math.pi * (np.arange(n) + rng.uniform(-0.2, 0.2, n)) / n
    r = 1.0 + rng.uniform(-0.05, 0.05, n)
    return Part.from_vertices(np.c_[r * np.cos(a), r * np.sin(a)] * 20, name=f"ngon-{n}")


def exponent(ns: list[int], ts: list[float]) -> float:
    return float(np.polyfit(np.log(ns), np.log(ts), 1)[0])


def bench_tolerance() -> None:
    rng = np.random.default_rng(SEED)
    spec = ToleranceSpec.parse("none,vertex=0.2%,com=0.2%,angle=0.2deg")
    ns, ts = [], []
    print("Monte Carlo over tolerances, push plans (20 random starts + every basin per trial)")
    print(f"{'hull n':>7} {'states':>7} {'pushes':>7} {'trials':>7} {'s/trial':>9} "
          f"{'trials/s':>9} {'P(success)':>11}")
    for n in (8, 16, 32, 64, 128):
        part = near_regular(n, rng)
        d = push_plan_json(plan_push(part), True, MODEL)
        trials = 40 if n <= 32 else 15
        t0 = time.perf_counter()
        r = monte_carlo(d, spec, trials, seed=SEED)
        dt = (time.perf_counter() - t0) / trials
        ns.append(n)
        ts.append(dt)
        print(f"{n:7d} {len(d['stable_orientations']):7d} {d['pushes']:7d} {trials:7d} "
              f"{dt:9.4f} {1 / dt:9.1f} {r.success_probability:11.2f}")
    print(f"growth exponent of the time per trial with n: {exponent(ns, ts):.2f}")


def bench_robust() -> None:
    rng = np.random.default_rng(SEED + 1)
    ns, ts = [], []
    print("Most robust shortest push plan (leximin margins) vs the interval planner")
    print(f"{'hull n':>7} {'states':>7} {'pushes':>7} {'robust s':>9} {'planner s':>10} "
          f"{'min margin':>11} {'planner':>9}")
    for n in (8, 16, 32, 64, 128):
        sysm = jaw_system(near_regular(n, rng))
        t0 = time.perf_counter()
        base = shortest_plan(sysm)
        t1 = time.perf_counter()
        rob = most_robust_plan(sysm)
        t2 = time.perf_counter()
        ns.append(n)
        ts.append(t2 - t1)
        print(f"{n:7d} {sysm.m:7d} {rob.length:7d} {t2 - t1:9.3f} {t1 - t0:10.4f} "
              f"{math.degrees(rob.min_margin):10.3f}° {math.degrees(base.min_margin):8.3f}°")
    print(f"growth exponent of the robust search time with n: {exponent(ns, ts):.2f}")


def bench_physics() -> None:
    from partfeeder.feeders.fences.design import design_and_verify
    from partfeeder.io.parts import example_part
    from partfeeder.validation.physics import run_physics

    print("Physics runs per second")
    print(f"{'engine':>8} {'design':>28} {'runs':>5} {'s/run':>8} {'runs/s':>8} {'success':>8}")
    _d, _s, fd = design_and_verify(example_part(), n_random=50)
    t0 = time.perf_counter()
    r = run_physics(fd, 4, seed=SEED, diagnose=False)
    dt = (time.perf_counter() - t0) / 4
    print(f"{'pymunk':>8} {'bracket fences (3)':>28} {4:5d} {dt:8.3f} {1 / dt:8.2f} "
          f"{r.success_rate:8.2f}")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "physics"))
    from test_plates_mujoco import _design  # type: ignore[import-not-found]

    pd = _design()
    t0 = time.perf_counter()
    r = run_physics(pd, 4, seed=SEED, max_time=6.0)
    dt = (time.perf_counter() - t0) / 4
    reached = sum(e is not None for e in r.finals) / r.trials
    print(f"{'mujoco':>8} {'box, 1 plate, 1 fence':>28} {4:5d} {dt:8.3f} {1 / dt:8.2f} "
          f"{'n/a':>8}  (synthetic design without a prediction; {reached:.0%} reached the end)")


def main() -> None:
    what = sys.argv[1] if len(sys.argv) > 1 else "all"
    if what in ("all", "tolerance"):
        bench_tolerance()
        print()
    if what in ("all", "robust"):
        bench_robust()
        print()
    if what in ("all", "physics"):
        bench_physics()


if __name__ == "__main__":
    main()
