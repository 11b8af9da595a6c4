"""Plate designs with measured hand-overs, dropped through in MuJoCo (spec 5.4).

Seeded, deterministic (MuJoCo 4.0.1).  For each part: the design the
``plates`` command prints with MuJoCo installed
(:func:`partfeeder.feeders.plates.physical_design`: fences chosen in the exact
model, every hand-over and every plate as laid out run in MuJoCo; the spec 5.4
design when no measured one is found), then ``--drops`` seeded drops from
uniformly random orientations through the laid-out cascade with plate
friction 0.1.  Prints one row per part: method, plates, fences, longest plate
and the cascade's height (top of the first plate to the last tip) in part
diameters, hand-over runs measured, design time, and the success rate with
its 95% Wilson interval.  Hand-overs are cached
(``$PARTFEEDER_CACHE``), so a second run only re-drops.

    python benchmarks/bench_plates_physics.py --drops 50
    python benchmarks/bench_plates_physics.py --parts wedge,box --drops 20
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def parts() -> dict[str, object]:
    from partfeeder.geometry.polyhedron import Polyhedron, box, prism
    from partfeeder.io.mesh import example_polyhedron

    out: dict[str, object] = {
        "wedge": example_polyhedron("wedge"),
        "box": box(40.0, 20.0, 10.0, name="box-40x20x10"),
        "L-prism": prism([(0, 0), (50, 0), (50, 12), (12, 12), (12, 30), (0, 30)], 15.0,
                         name="L-prism-50x30x15"),
    }
    for k in range(3):
        rng = np.random.default_rng(100 + k)
        x = rng.normal(size=(12, 3)) * np.array([20.0, 14.0, 9.0])
        out[f"hull-{k}"] = Polyhedron.from_mesh(x, name=f"random-hull-{k}")
    return out


def main() -> None:
    from partfeeder.errors import NoDesignExists
    from partfeeder.feeders.plates import PlateLimits, physical_design

    ap = argparse.ArgumentParser()
    ap.add_argument("--drops", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--parts", default="wedge,box,L-prism,hull-0,hull-1,hull-2")
    ap.add_argument("--cache", default=None, help="hand-over cache directory")
    a = ap.parse_args()
    if a.cache:
        import os

        os.environ["PARTFEEDER_CACHE"] = a.cache
    allp = parts()
    print(f"{'part':>18} {'method':>8} {'plates':>6} {'fences':>6} {'L max/D':>7} {'H/D':>6} "
          f"{'runs':>5} {'design s':>8} {'success':>9} {'Wilson 95%':>12} recommended")
    for name in a.parts.split(","):
        part = allp[name]
        t0 = time.perf_counter()
        try:
            design, data = physical_design(part, PlateLimits(), drops=a.drops, seed=a.seed,
                                           require=False)
            ph = data["physics"]
        except NoDesignExists as exc:
            print(f"{name:>18}  {exc}", flush=True)
            continue
        dt = time.perf_counter() - t0
        D = data["part_diameter"]
        lmax = max(p["length"] for p in data["plates"]) / D
        p0, pl = data["plates"][0], data["plates"][-1]
        top = p0["origin"][2] + p0["length"] * np.sin(p0["slope"])
        bottom = pl["origin"][2] - pl["tip_radius"] * (1 - np.sin(pl["slope"]))
        drop = (top - bottom) / D
        lo, hi = ph["interval"]
        print(f"{name:>18} {design.method[:8]:>8} {len(design.plates):6d} {design.n_fences:6d} "
              f"{lmax:7.1f} {drop:6.1f} {design.handover_runs:5d} {dt:8.1f} "
              f"{ph['successes']:4d}/{ph['drops']:<4d} "
              f"{lo:5.0%}-{hi:4.0%}  {ph['recommended']}", flush=True)


if __name__ == "__main__":
    main()
