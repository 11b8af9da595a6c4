"""Plate designs with measured hand-overs, dropped through in MuJoCo (spec 5.4).

Seeded, deterministic (MuJoCo 4.0.1).  For each part: the design the
``plates`` command prints with MuJoCo installed
(:func:`partfeeder.feeders.plates.physical_design`: fences chosen in the exact
model, every candidate plate run in MuJoCo, hand-over and fences as laid
out, from the states ``--population`` seeded drops reach (default 60; 0:
from every pose under three perturbations); the spec 5.4 design when no
measured one is found), then ``--drops`` seeded drops from
uniformly random orientations through the laid-out cascade with plate
friction 0.1.  Prints one row per part: method, plates, fences, longest plate
and the cascade's height (top of the first plate to the last tip) in part
diameters, hand-over runs measured, design time, and the success rate with
its 95% Wilson interval.  Hand-overs are cached
(``$PARTFEEDER_CACHE``), so a second run only re-drops.

Columns: ``L max/D`` the longest plate, ``H/D`` the cascade's height (top of
the first plate to the end of the last tip) and ``H/plate`` that height per
plate, all in part diameters; ``success`` the drops ending in the predicted
pose (up to the part's symmetry) with the 95% Wilson interval.  Each part's
row is written to ``--out`` (``<part>-d<drops>-s<seed>[-p<population>].json``)
as soon as it is measured, and parts already there are printed from their
file, not re-run, so a run cut off by a time limit resumes where it stopped.

    python benchmarks/bench_plates_physics.py --drops 50 --out /tmp/plates-bench
    python benchmarks/bench_plates_physics.py --parts wedge,box --drops 20
"""

from __future__ import annotations

import argparse
import time
from typing import Any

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
    for k in range(4):
        rng = np.random.default_rng(100 + k)
        x = rng.normal(size=(12, 3)) * np.array([20.0, 14.0, 9.0])
        out[f"hull-{k}"] = Polyhedron.from_mesh(x, name=f"random-hull-{k}")
    return out


HEADER = (f"{'part':>10} {'method':>8} {'plates':>6} {'fences':>6} {'L max/D':>7} {'H/D':>6} "
          f"{'H/plate':>7} {'runs':>5} {'CPU s':>7} {'success':>9} {'Wilson 95%':>11} "
          "recommended")


def row_text(r: dict) -> str:
    """One table row from a result record."""
    if "refused" in r:
        return f"{r['part']:>10}  {r['refused']}"
    lo, hi = r["interval"]
    return (f"{r['part']:>10} {r['method'][:8]:>8} {r['plates']:6d} {r['fences']:6d} "
            f"{r['longest_plate_D']:7.1f} {r['height_D']:6.1f} {r['height_per_plate_D']:7.1f} "
            f"{r['runs']:5d} {r['cpu_s']:7.1f} {r['successes']:4d}/{r['drops']:<4d} "
            f"{lo:5.0%}-{hi:4.0%}  {r['recommended']}")


def measure(name: str, part: Any, drops: int, seed: int, population: int = 0) -> dict:
    """Design (``physical_design``) and drop one part; the result record."""
    from partfeeder.errors import NoDesignExists
    from partfeeder.feeders.plates import PlateLimits, physical_design

    t0 = time.process_time()
    try:
        design, data = physical_design(part, PlateLimits(), drops=drops, seed=seed,
                                       require=False, population=population)
    except NoDesignExists as exc:
        return {"part": name, "refused": str(exc), "cpu_s": time.process_time() - t0}
    ph = data["physics"]
    D = data["part_diameter"]
    p0, pl = data["plates"][0], data["plates"][-1]
    top = p0["origin"][2] + p0["length"] * np.sin(p0["slope"])
    # the last tip ends tip_radius * cos(slope) below the plate's lower edge
    bottom = pl["origin"][2] - pl["tip_radius"] * np.cos(pl["slope"])
    H = float((top - bottom) / D)
    return {
        "part": name, "method": design.method, "plates": len(design.plates),
        "fences": design.n_fences,
        "longest_plate_D": float(max(p["length"] for p in data["plates"]) / D),
        "height_D": H, "height_per_plate_D": H / len(design.plates),
        "runs": design.handover_runs, "cpu_s": time.process_time() - t0,
        "successes": int(ph["successes"]), "drops": int(ph["drops"]),
        "interval": [float(x) for x in ph["interval"]],
        "recommended": bool(ph["recommended"]), "seed": seed,
        # per plate: slope and heading (degrees), length, width, the fall onto
        # it and its own rise (plate and tip), in part diameters
        "plate_dims": [
            {"slope": float(np.degrees(p["slope"])), "heading": float(np.degrees(p["heading"])),
             "length_D": p["length"] / D, "width_D": p["width"] / D, "drop_D": p["drop"] / D,
             "rise_D": p["rise"] / D, "fences": len(p["fences"])}
            for p in data["plates"]],
        "notes": list(ph.get("notes", [])),
    }


def main() -> None:
    import json
    from pathlib import Path

    ap = argparse.ArgumentParser()
    ap.add_argument("--drops", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--parts", default="wedge,box,L-prism,hull-0,hull-1,hull-2,hull-3")
    ap.add_argument("--cache", default=None, help="hand-over cache directory")
    ap.add_argument("--out", default=None, help="directory of per-part result files (resume)")
    ap.add_argument("--population", type=int, default=None,
                    help="seeded drops that choose the plates (default: the plates command's, "
                    "feeders.plates.POPULATION; 0: every pose under three perturbations)")
    ap.add_argument("--log", default=None,
                    help="write the design's debug log (per plate and per drop check) here")
    a = ap.parse_args()
    if a.population is None:
        from partfeeder.feeders.plates import POPULATION

        a.population = POPULATION
    if a.log:
        import logging

        h = logging.FileHandler(a.log)
        h.setFormatter(logging.Formatter("%(asctime)s %(message)s"))
        lg = logging.getLogger("partfeeder.feeders.plates")
        lg.addHandler(h)
        lg.setLevel(logging.DEBUG)
    if a.cache:
        import os

        os.environ["PARTFEEDER_CACHE"] = a.cache
    out = Path(a.out) if a.out else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    allp = parts()
    print(HEADER, flush=True)
    for name in a.parts.split(","):
        tag = f"-p{a.population}" if a.population else ""
        f = out / f"{name}-d{a.drops}-s{a.seed}{tag}.json" if out is not None else None
        if f is not None and f.exists():
            r = json.loads(f.read_text())
        else:
            r = measure(name, allp[name], a.drops, a.seed, a.population)
            if f is not None:
                f.write_text(json.dumps(r))
        print(row_text(r), flush=True)
        for note in r.get("notes", []):
            if note.startswith("no measured design"):
                print(f"{'':>10}   {note}", flush=True)
        for k, p in enumerate(r.get("plate_dims", [])):
            print(f"{'':>10}   plate {k + 1}: slope {p['slope']:4.1f}°, heading "
                  f"{p['heading']:6.1f}°, {p['fences']} fences, length {p['length_D']:4.1f} D, "
                  f"width {p['width_D']:4.1f} D, fall onto it {p['drop_D']:4.1f} D, rise "
                  f"{p['rise_D']:4.1f} D", flush=True)


if __name__ == "__main__":
    main()
