"""Benchmark: shortest squeeze plans, partfeeder against the engine of
BerkeleyAutomation/part-feeder (a Python implementation of Goldberg's
squeeze-plan algorithm, ``part_feeder/engine.py``).

Both engines get the same integer parts: seeded parts of each family
(random convex, near-regular, random convex with elongated aspect), scaled
so that their diameter is ``--scale`` grid units, rounded to integers,
centred on their rounded centroid and reduced to their strictly convex hull
(so that both see exactly the same polygon).  The peer's web page first
rescales every part to a 100-unit grid (``scale_and_center_polygon``),
which would merge the vertices of big near-regular parts; it is skipped
here, the engine runs on the integer polygon as given.

What is timed (CPU time, ``time.process_time``, best of ``--repeats``):

* partfeeder: ``Part.from_vertices`` and ``feeders.gripper.plan_grasp(part,
  "squeeze")`` (hull, squeeze function, transfer system, the planner
  ``find_plan`` picks; no verification, which the peer does not do);
* the peer: ``convex_hull``, the diameter function, its extrema, the squeeze
  function, ``generate_intervals`` and ``generate_plan`` (the calls of its
  ``feeder.create_page`` that make the squeeze plan).

Plan lengths are compared: both engines compute shortest squeeze plans
(Goldberg 1993; R.-P. Berretty, *Geometric design of part feeders*, PhD
thesis, Utrecht University, 2000, §2.3), so the lengths should agree; a
row says ``DIFFER`` where they do not, and ``peer failed`` with the peer's
exception where its engine does not finish.

Run:  nice -n 10 python benchmarks/bench_peer.py PATH_TO_PART_FEEDER_CHECKOUT
      [--families convex,near-regular,elongated] [--sizes 8,16,32,64,128,256]
      [--peer-limit SECONDS]

Without the path the benchmark prints one line saying it was skipped.  The
peer needs only numpy (its ``engine.py`` imports nothing else).
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

SEED = 20261217
FAMILIES = ("convex", "near-regular", "elongated")
SIZES = (8, 16, 32, 64, 128, 256)


def load_peer(checkout: Path) -> ModuleType:
    """The peer's ``part_feeder/engine.py`` as a module (its package
    ``__init__`` imports Flask and Dash, which the engine does not need)."""
    path = checkout / "part_feeder" / "engine.py"
    if not path.is_file():
        raise SystemExit(f"{checkout} is not a part-feeder checkout (no part_feeder/engine.py)")
    spec = importlib.util.spec_from_file_location("peer_engine", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def integer_part(family: str, n: int, seed: int, scale: float) -> np.ndarray:
    """Counter-clockwise integer vertices of a strictly convex polygon of
    the family (fewer than ``n`` if rounding made some vertices collinear)."""
    from partfeeder.geometry.random import near_regular_part, random_convex_part

    if family == "near-regular":
        p = near_regular_part(n, seed)
    elif family == "elongated":
        p = random_convex_part(n, seed, aspect=4.0)
    else:
        p = random_convex_part(n, seed)
    v = np.asarray(p.hull, dtype=np.float64)
    d = float(np.max(np.linalg.norm(v[:, None, :] - v[None, :, :], axis=2)))
    pts = np.round(v * (scale / d)).astype(np.int64)
    return _strict_hull(pts - np.round(_centroid(pts)).astype(np.int64))


def _centroid(p: np.ndarray) -> np.ndarray:
    x, y = p[:, 0].astype(float), p[:, 1].astype(float)
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    a = cr.sum() / 2
    return np.array([((x + xn) * cr).sum(), ((y + yn) * cr).sum()]) / (6 * a)


def _strict_hull(pts: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain on integers: strictly convex, counter-clockwise."""
    P = sorted({(int(a), int(b)) for a, b in pts})

    def cross(o: tuple[int, int], a: tuple[int, int], b: tuple[int, int]) -> int:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lo: list[tuple[int, int]] = []
    for q in P:
        while len(lo) >= 2 and cross(lo[-2], lo[-1], q) <= 0:
            lo.pop()
        lo.append(q)
    up: list[tuple[int, int]] = []
    for q in reversed(P):
        while len(up) >= 2 and cross(up[-2], up[-1], q) <= 0:
            up.pop()
        up.append(q)
    return np.array(lo[:-1] + up[:-1], dtype=np.int64)


def ours(points: np.ndarray) -> int:
    from partfeeder.feeders.gripper import plan_grasp
    from partfeeder.geometry import Part

    return plan_grasp(Part.from_vertices(points.astype(np.float64)), "squeeze").plan.length


def peer_plan(engine: ModuleType, points: np.ndarray) -> int:
    """Squeeze plan length by the peer's engine (the calls of its
    ``feeder.create_page``)."""
    pts = points.astype(np.int32)
    ch = engine.convex_hull(pts)
    diam = engine.make_diameter_function(ch)
    bounded = engine.generate_bounded_piecewise_func(diam, period=np.pi)
    maxima, minima = engine.find_bounded_extrema(bounded, period=np.pi, domain=(0, 2 * np.pi))
    squeeze = engine.generate_transfer_from_extrema(minima, maxima)
    intervals = engine.generate_intervals(squeeze, default_T=np.pi)
    return len(engine.generate_plan(intervals))


class _Limit(Exception):
    pass


def _on_alarm(_sig: int, _frame: Any) -> None:
    raise _Limit


def cpu_time(fn: Callable[[], int], repeats: int, limit: float) -> tuple[float, int | str]:
    """Best CPU seconds of ``fn`` over ``repeats`` runs (one run if it takes
    more than a second), and its result or the failure; a run over ``limit``
    seconds of wall time is stopped (``SIGALRM``; a CPU-time timer,
    ``ITIMER_PROF``, would disturb ``time.process_time`` readings)."""
    best, res = math.inf, None
    for _ in range(repeats):
        old = signal.signal(signal.SIGALRM, _on_alarm)
        signal.setitimer(signal.ITIMER_REAL, limit)
        t = time.process_time()
        try:
            out: int | str = fn()
        except _Limit:
            return math.inf, f"over {limit:g} s"
        except Exception as exc:  # noqa: BLE001 - a peer failure is a row
            return math.inf, f"failed: {type(exc).__name__}"
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)
        dt = time.process_time() - t
        best, res = min(best, dt), out
        if dt > 1.0:
            break
    assert res is not None
    return best, res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkout", nargs="?", default=None,
                    help="a local checkout of BerkeleyAutomation/part-feeder")
    ap.add_argument("--families", default=",".join(FAMILIES))
    ap.add_argument("--sizes", default=",".join(map(str, SIZES)))
    ap.add_argument("--seeds", type=int, default=3, help="parts per family and size")
    ap.add_argument("--scale", type=float, default=100_000.0,
                    help="diameter of the parts in integer grid units")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--peer-limit", type=float, default=120.0,
                    help="wall seconds after which a peer run is stopped")
    a = ap.parse_args()
    if not a.checkout:
        print("peer comparison skipped: give the path of a BerkeleyAutomation/part-feeder "
              "checkout (python benchmarks/bench_peer.py PATH)")
        return
    engine = load_peer(Path(a.checkout))
    sizes = [int(x) for x in a.sizes.split(",")]
    print(f"squeeze plans on the same integer parts (diameter {a.scale:g} units), CPU time, "
          f"best of {a.repeats}; {a.seeds} seeds per row (seed {SEED}+i); medians")
    print(f"{'family':<13} {'n':>4} {'hull':>5} {'partfeeder ms':>14} {'peer ms':>11} "
          f"{'speed-up':>9} {'lengths (ours/peer)':>22}")
    ours(integer_part("convex", 8, SEED, a.scale))  # import and warm up partfeeder once
    worst = math.inf
    for fam in a.families.split(","):
        for n in sizes:
            ts, tp, hulls, lens = [], [], [], []
            for i in range(a.seeds):
                pts = integer_part(fam, n, SEED + 1000 * n + i, a.scale)
                hulls.append(len(pts))
                t_ours, k_ours = cpu_time(lambda pts=pts: ours(pts), a.repeats, 600.0)
                t_peer, k_peer = cpu_time(lambda pts=pts: peer_plan(engine, pts), a.repeats,
                                          a.peer_limit)
                ts.append(t_ours)
                tp.append(t_peer)
                lens.append((k_ours, k_peer))
            to, tpm = float(np.median(ts)), float(np.median(tp))
            up = tpm / to
            if math.isfinite(up):
                worst = min(worst, up)
            same = all(x == y for x, y in lens)
            ltxt = " ".join(f"{x}/{y}" for x, y in lens)
            flag = "" if same else "  DIFFER"
            print(f"{fam:<13} {n:>4} {int(np.median(hulls)):>5} {to * 1e3:>14.2f} "
                  f"{tpm * 1e3:>11.1f} {up:>8.0f}x {ltxt:>22}{flag}", flush=True)
    print(f"smallest speed-up over the rows: {worst:.0f}x")


if __name__ == "__main__":
    sys.setrecursionlimit(10_000)
    main()
