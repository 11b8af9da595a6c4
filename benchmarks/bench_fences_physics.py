"""The default fence design in physics over ordinary parts (seeded).

For each part: ``partfeeder fences PART`` as printed (the design to build:
:func:`partfeeder.feeders.fences.tradeoff.design_to_build`, with its own
pymunk check), then an independent set of pymunk traversals of the same
layout (the one written to DXF) from random entry poses with other seeds.
Prints one row per part and the totals: success rate with its Wilson
interval, median and largest belt width in part diameters, belt length.

Usage::

    python benchmarks/bench_fences_physics.py [N_PARTS] [TRAVERSALS] [--friction MU]
        [--check N] [--range A:B] [--only NAME,...] [--jsonl FILE]
    python benchmarks/bench_fences_physics.py --merge FILE ...

``--check N``: the design's own pymunk check before it is printed (default
24, as ``partfeeder fences``); ``--range A:B`` runs parts A..B-1 of the list
(to split a run), ``--jsonl`` appends one JSON line per part, ``--merge``
prints the totals of such files.

Defaults: 40 parts (the demo bracket, a notched plate, L, T, U and Z brackets,
Goldberg's quadrilateral, random convex and random star-shaped polygons,
all scaled to 40-80 mm), 30 traversals each.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.parts import random_convex, random_star  # noqa: E402

from partfeeder.feeders.fences.layout import part_widths  # noqa: E402
from partfeeder.feeders.fences.tradeoff import (  # noqa: E402
    design_to_build,
    physics_check,
    practical_model,
)
from partfeeder.geometry import Part  # noqa: E402
from partfeeder.io.parts import load_part  # noqa: E402
from partfeeder.validation.tolerance import wilson_interval  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "src" / "partfeeder" / "data"


def scaled(part: Part, diameter: float, name: str) -> Part:
    v = np.asarray(part.vertices, dtype=float)
    return Part.from_vertices(v * (diameter / part_widths(part)[2]), name=name)


def ordinary_parts(n: int, seed: int = 0) -> list[Part]:
    """The demo parts, brackets, Goldberg's quadrilateral, then random convex
    and star-shaped polygons (alternately) up to ``n`` parts."""
    fixed = [
        load_part(DATA / "example_part.json"),
        Part.from_vertices([[0, 0], [60, 0], [60, 25], [35, 25], [30, 18], [25, 25], [0, 25]],
                           name="notched-plate"),
        Part.from_vertices([[0, 0], [50, 0], [50, 10], [10, 10], [10, 30], [0, 30]],
                           name="L-bracket-50x30"),
        Part.from_vertices([[0, 0], [60, 0], [60, 8], [34, 8], [34, 40], [26, 40], [26, 8],
                            [0, 8]], name="T-bracket"),
        Part.from_vertices([[0, 0], [50, 0], [50, 30], [40, 30], [40, 10], [10, 10], [10, 30],
                            [0, 30]], name="U-channel"),
        Part.from_vertices([[0, 0], [30, 0], [30, 10], [12, 10], [12, 40], [-10, 40],
                            [-10, 30], [2, 30], [2, 10], [0, 10]], name="Z-bracket"),
        Part.from_vertices([[0, 0], [90, 0], [70, 60], [10, 100]], name="goldberg-quad"),
        Part.from_vertices([[0, 0], [60, 0], [45, 25], [15, 25]], name="trapezoid"),
        Part.from_vertices([[0, 0], [70, 0], [20, 35]], name="scalene-triangle"),
        Part.from_vertices([[0, 0], [40, 0], [40, 30], [20, 45], [0, 30]], name="house"),
    ]
    rng = np.random.default_rng(seed)
    out = fixed[:n]
    k = 0
    while len(out) < n:
        d = float(rng.uniform(40, 80))
        if k % 2 == 0:
            p = scaled(random_convex(rng, int(rng.integers(5, 10))), d, f"convex-{k}")
        else:
            p = scaled(random_star(rng, int(rng.integers(6, 11))), d, f"star-{k}")
        out.append(p)
        k += 1
    return out


def _opt(name: str, default: str | None) -> str | None:
    if name in sys.argv:
        return sys.argv[sys.argv.index(name) + 1]
    return default


def summary(rows: list[dict]) -> None:
    """Totals over per-part rows (from this run or merged JSON-lines files)."""
    ok = sum(r["ok"] for r in rows)
    n = sum(r["n"] for r in rows)
    lo, hi = wilson_interval(ok, n)
    widths = [r["width_d"] for r in rows]
    lengths = [r["length_d"] for r in rows]
    print(f"parts {len(rows)}: {ok}/{n} traversals in the predicted orientation = "
          f"{ok / n:.1%} (95% Wilson {lo:.1%}-{hi:.1%}); parts below 95%: "
          f"{sum(r['ok'] < 0.95 * r['n'] for r in rows)}")
    print(f"belt width: median {np.median(widths):.2f}, max {max(widths):.2f} part diameters "
          f"(above 5: {sum(w > 5 for w in widths)}); belt length: median "
          f"{np.median(lengths):.1f}, max {max(lengths):.1f} diameters")
    bad = [r["part"] for r in rows if not r["recommended"]]
    floor = [r["part"] for r in rows if r["margin"] is not None and r["margin"] < 2.5]
    print(f"designs failing their own check: {len(bad)} {bad}; below the 2.5° floor (none "
          f"reaches it): {floor}")


def main() -> None:
    import json

    if "--merge" in sys.argv:
        by_part: dict[str, dict] = {}  # a later file's row of a part replaces an earlier one
        for f in sys.argv[sys.argv.index("--merge") + 1:]:
            for line in Path(f).read_text().splitlines():
                if line:
                    r = json.loads(line)
                    by_part[r["part"]] = r
        summary(list(by_part.values()))
        return
    argv = sys.argv[1:]
    args = []
    i = 0
    while i < len(argv):  # positional arguments, skipping each option and its value
        if argv[i] in ("--friction", "--check", "--range", "--jsonl", "--only"):
            i += 2
            continue
        args.append(argv[i])
        i += 1
    mu = float(_opt("--friction", "0") or 0)
    check = int(_opt("--check", "24") or 24)
    n_parts = int(args[0]) if args else 40
    n_trav = int(args[1]) if len(args) > 1 else 30
    a, b = (int(x) for x in (_opt("--range", f"0:{n_parts}") or "").split(":"))
    out = _opt("--jsonl", None)
    only = _opt("--only", None)
    named = list(enumerate(ordinary_parts(n_parts)))[a:b]
    if only:
        named = [(i, p) for i, p in named if p.name in only.split(",")]
    print(f"{'part':<18} {'fences':>6} {'sides':<8} {'margin':>7} {'W/D':>5} {'L/D':>5} "
          f"{'check':>6} {'bench':>7} {'s':>5}")
    rows = []
    for i, part in named:
        t0 = time.perf_counter()
        design, _sim, data, rec = design_to_build(part, practical_model(mu), seed=0,
                                                  physics_trials=check)
        c = rec.chosen
        bench = physics_check(design, c.layout, n_trav, seed=1000 + i)
        sides = "".join("L" if f.side == "left" else "R" for f in design.fences)
        mm = None if math.isinf(c.min_margin) else math.degrees(c.min_margin)
        chk = "—" if rec.physics is None else f"{rec.physics.successes}/{rec.physics.trials}"
        row = {"part": part.name, "fences": design.length, "sides": sides, "margin": mm,
               "width_d": c.width_diameters, "length_d": c.belt_length / c.diameter,
               "check": chk, "recommended": rec.recommended, "ok": bench.successes,
               "n": bench.trials, "seconds": time.perf_counter() - t0}
        rows.append(row)
        if out:
            with open(out, "a") as fh:
                fh.write(json.dumps(row) + "\n")
        print(f"{part.name:<18} {design.length:>6} {sides:<8} "
              f"{'—' if mm is None else f'{mm:.2f}°':>7} {c.width_diameters:>5.1f} "
              f"{row['length_d']:>5.1f} {chk:>6} {bench.successes:>3}/{bench.trials:<3} "
              f"{row['seconds']:>5.0f}", flush=True)
    print()
    summary(rows)


if __name__ == "__main__":
    main()
