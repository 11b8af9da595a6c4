"""Design time for polyhedral parts against the number of hull facets (spec ch. 5).

Seeded.  Parts: convex ellipsoid-like meshes (axes 3:2:1 with 2% radial noise)
from 80 up to 5120 triangles (icospheres, read as closed meshes, so the
mesh checks run too), and random point hulls.  For each part it times

* ``part``:   validation, volume centroid, hull and coplanar merging;
* ``model``:  stable facets, projections, planar push functions (spec 5.1);
* ``jaw3d``:  the jaw plan (ORIENTPOLYHEDRON, plus the greedy search for parts
  with at most 400 stable states);
* ``plates``: the plate-and-fence design (spec 5.4);
* ``verify``: the exact simulation of the jaw plan from 200 random orientations
  (the CLI uses 1000; this is linear in the count),

and prints a table and the growth exponents (least-squares slope of log time
against log hull facets).

Times are CPU seconds (``time.process_time``).  Run:
``python benchmarks/bench_push3d.py [--quick] [--only mesh-4,points-200]``.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from partfeeder.feeders.jaw3d import plan_jaw3d, verify_plan
from partfeeder.feeders.plates import design_plates
from partfeeder.geometry.polyhedron import Polyhedron
from partfeeder.mechanics.push3d import JawModel


def ellipsoid_mesh(subdivisions: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=subdivisions)
    v = np.asarray(m.vertices) * np.array([3.0, 2.0, 1.0])
    v *= rng.uniform(0.98, 1.02, (len(v), 1))
    return v, np.asarray(m.faces)


def point_hull(n: int, rng: np.random.Generator) -> tuple[np.ndarray, None]:
    x = rng.normal(size=(n, 3))
    x /= np.linalg.norm(x, axis=1)[:, None]
    return x * np.array([3.0, 2.0, 1.0]) * rng.uniform(0.97, 1.03, (n, 1)), None


def run(kind: str, arg: int, seed: int) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    v, f = ellipsoid_mesh(arg, rng) if kind == "mesh" else point_hull(arg, rng)
    t0 = time.process_time()
    part = Polyhedron.from_mesh(v, f, name=f"{kind}-{arg}")
    t1 = time.process_time()
    model = JawModel(part)
    t2 = time.process_time()
    plan = plan_jaw3d(part)
    t3 = time.process_time()
    design = design_plates(part)
    t4 = time.process_time()
    sim = verify_plan(plan, n_random=200, seed=seed)
    t5 = time.process_time()
    return {
        "triangles": float(len(part.faces)),
        "facets": float(part.n_facets),
        "stable": float(len(model.faces)),
        "states": float(len(model.states)),
        "pushes": float(plan.length),
        "plates": float(len(design.plates)),
        "fences": float(design.n_fences),
        "part": t1 - t0,
        "model": t2 - t1,
        "jaw3d": t3 - t2,
        "plates_t": t4 - t3,
        "verify": t5 - t4,
        "ok": float(sim.verified),
    }


def exponent(x: list[float], y: list[float]) -> float:
    lx, ly = np.log(np.asarray(x)), np.log(np.maximum(np.asarray(y), 1e-6))
    return float(np.polyfit(lx, ly, 1)[0])


def main() -> None:
    quick = "--quick" in sys.argv
    cases = [("mesh", k) for k in ((1, 2) if quick else (1, 2, 3, 4))]
    cases += [("points", n) for n in ((50, 200) if quick else (50, 200, 800, 2500))]
    if "--only" in sys.argv:
        keep = set(sys.argv[sys.argv.index("--only") + 1].split(","))
        cases = [("mesh", int(x[5:])) if x.startswith("mesh-") else ("points", int(x[7:]))
                 for x in keep]
        cases.sort()
    rows = []
    print(f"{'part':>12} {'tris':>6} {'facets':>6} {'stable':>6} {'states':>6} {'push':>5} "
          f"{'plates':>6} {'fences':>6} {'part s':>7} {'model s':>7} {'jaw3d s':>7} "
          f"{'plates s':>8} {'verify s':>8} ok")
    for kind, arg in cases:
        r = run(kind, arg, seed=1)
        rows.append(r)
        print(f"{kind + '-' + str(arg):>12} {r['triangles']:6.0f} {r['facets']:6.0f} "
              f"{r['stable']:6.0f} {r['states']:6.0f} {r['pushes']:5.0f} {r['plates']:6.0f} "
              f"{r['fences']:6.0f} {r['part']:7.3f} {r['model']:7.3f} {r['jaw3d']:7.3f} "
              f"{r['plates_t']:8.3f} {r['verify']:8.3f} {bool(r['ok'])}")
    if len(rows) < 2:
        return
    F = [r["facets"] for r in rows]
    print("growth exponents (time ~ facets^e, all parts):")
    for key in ("part", "model", "jaw3d", "plates_t", "verify"):
        print(f"  {key:>8}: e = {exponent(F, [r[key] for r in rows]):.2f}")
    total = [r["part"] + r["model"] + r["jaw3d"] + r["plates_t"] for r in rows]
    print(f"  {'design':>8}: e = {exponent(F, total):.2f} (part + model + jaw3d + plates)")


if __name__ == "__main__":
    main()
