"""The default fence design in physics over ordinary parts (seeded).

For each part: ``partfeeder fences PART`` as printed (the design to build:
:func:`partfeeder.feeders.fences.tradeoff.design_to_build`, with its own
pymunk check), its layout written to DXF and read back (the fence faces the
physics runs are the DXF's ``FENCE_FACES`` polylines), then an independent
set of pymunk traversals of that layout from random entry poses with other
seeds.  Prints one row per part and the totals: success rate with its Wilson
interval, median and largest belt width and length in part diameters.

Usage::

    python benchmarks/bench_fences_physics.py [N_PARTS] [TRAVERSALS] [--friction MU]
        [--check N] [--range A:B] [--only NAME,...] [--out DIR] [--jsonl FILE]
    python benchmarks/bench_fences_physics.py --merge DIR_OR_FILE ...

``--check N``: the design's own pymunk check before it is printed (default
24, as ``partfeeder fences``); ``--range A:B`` runs parts A..B-1 of the list
(a shard); ``--out DIR`` writes one JSON file per part (and its DXF) and
skips parts already there, so an interrupted run resumes where it stopped
and shards can run in separate processes; ``--merge`` prints the table and
totals of such directories (or of JSON-lines files written by ``--jsonl``).

Defaults: 40 parts (the demo bracket, a notched plate, L, T, U and Z brackets,
Goldberg's quadrilateral, random convex and random star-shaped polygons,
all scaled to 40-80 mm), 30 traversals each.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Any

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


HEADER = (f"{'part':<18} {'fences':>6} {'sides':<10} {'margin':>7} {'W/D':>5} {'L/D':>5} "
          f"{'check':>6} {'bench':>7} {'cpu s':>6}")


def print_row(r: dict) -> None:
    mm = r["margin"]
    print(f"{r['part']:<18} {r['fences']:>6} {r['sides']:<10} "
          f"{'—' if mm is None else f'{mm:.2f}°':>7} {r['width_d']:>5.1f} "
          f"{r['length_d']:>5.1f} {r['check']:>6} {r['ok']:>3}/{r['n']:<3} "
          f"{r.get('cpu_seconds', r.get('seconds', 0.0)):>6.0f}", flush=True)


def summary(rows: list[dict]) -> None:
    """Totals over per-part rows (from this run or merged files)."""
    ok = sum(r["ok"] for r in rows)
    n = sum(r["n"] for r in rows)
    lo, hi = wilson_interval(ok, n)
    widths = [r["width_d"] for r in rows]
    lengths = [r["length_d"] for r in rows]
    per_fence = [r["length_d"] / r["fences"] for r in rows]
    print(f"parts {len(rows)}: {ok}/{n} traversals in the predicted orientation = "
          f"{ok / n:.1%} (95% Wilson {lo:.1%}-{hi:.1%}); parts below 95%: "
          f"{sum(r['ok'] < 0.95 * r['n'] for r in rows)}")
    print(f"belt width: median {np.median(widths):.2f}, max {max(widths):.2f} part diameters "
          f"(above 5: {sum(w > 5 for w in widths)}, above 8: {sum(w > 8 for w in widths)}); "
          f"belt length: median {np.median(lengths):.1f}, max {max(lengths):.1f} diameters, "
          f"per fence median {np.median(per_fence):.1f}, max {max(per_fence):.1f}")
    bad = [r["part"] for r in rows if not r["recommended"]]
    floor = [r["part"] for r in rows if r["margin"] is not None and r["margin"] < 2.5]
    print(f"designs failing their own check: {len(bad)} {bad}; below the 2.5° floor (none "
          f"reaches it): {floor}")
    cpu = sum(r.get("cpu_seconds", 0.0) for r in rows)
    dev = max((r.get("dxf_deviation", 0.0) for r in rows), default=0.0)
    print(f"CPU time {cpu:.0f} s; largest DXF face deviation from the layout {dev:.2g}")


def _load(paths: list[str]) -> list[dict]:
    import json

    by_part: dict[str, dict] = {}  # a later file's row of a part replaces an earlier one
    for f in paths:
        p = Path(f)
        if p.is_dir():
            for q in sorted(p.glob("*.json")):
                r = json.loads(q.read_text())
                by_part[r["part"]] = r
            continue
        for line in p.read_text().splitlines():
            if line:
                r = json.loads(line)
                by_part[r["part"]] = r
    return sorted(by_part.values(), key=lambda r: r.get("index", 0))


def dxf_layout(layout: Any, path: Path) -> tuple[Any, float]:
    """Write ``layout`` as DXF, read it back, and return the layout whose fence
    faces are the DXF's ``FENCE_FACES`` polylines (and their largest deviation
    from the computed faces)."""
    from dataclasses import replace

    from partfeeder.io.layout_dxf import read_layout_dxf, write_layout_dxf

    write_layout_dxf(layout, path)
    faces = read_layout_dxf(path)["FENCE_FACES"]
    fences = layout.fences
    assert len(faces) == len(fences)
    dev = max(float(np.abs(np.asarray(f.points) - q).max()) for f, q in zip(fences, faces,
                                                                             strict=True))
    new = tuple(replace(f, points=q) for f, q in zip(fences, faces, strict=True))
    return replace(layout, fences=new), dev


def main() -> None:
    import json
    import tempfile

    if "--merge" in sys.argv:
        rows = _load(sys.argv[sys.argv.index("--merge") + 1:])
        print(HEADER)
        for r in rows:
            print_row(r)
        print()
        summary(rows)
        return
    argv = sys.argv[1:]
    args = []
    i = 0
    while i < len(argv):  # positional arguments, skipping each option and its value
        if argv[i] in ("--friction", "--check", "--range", "--jsonl", "--only", "--out"):
            i += 2
            continue
        args.append(argv[i])
        i += 1
    mu = float(_opt("--friction", "0") or 0)
    check = int(_opt("--check", "24") or 24)
    n_parts = int(args[0]) if args else 40
    n_trav = int(args[1]) if len(args) > 1 else 30
    a, b = (int(x) for x in (_opt("--range", f"0:{n_parts}") or "").split(":"))
    jsonl = _opt("--jsonl", None)
    out_dir = _opt("--out", None)
    if out_dir:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
    only = _opt("--only", None)
    named = list(enumerate(ordinary_parts(n_parts)))[a:b]
    if only:
        named = [(i, p) for i, p in named if p.name in only.split(",")]
    print(HEADER)
    rows = []
    for i, part in named:
        target = Path(out_dir) / f"{i:03d}-{part.name}.json" if out_dir else None
        if target is not None and target.exists():
            row = json.loads(target.read_text())
            rows.append(row)
            print_row(row)
            continue
        t0 = time.process_time()
        design, _sim, data, rec = design_to_build(part, practical_model(mu), seed=0,
                                                  physics_trials=check)
        c = rec.chosen
        dxf = (Path(out_dir) / f"{i:03d}-{part.name}.dxf" if out_dir
               else Path(tempfile.mkdtemp()) / "layout.dxf")
        lay, dev = dxf_layout(c.layout, dxf)
        bench = physics_check(design, lay, n_trav, seed=1000 + i)
        sides = "".join("L" if f.side == "left" else "R" for f in design.fences)
        mm = None if math.isinf(c.min_margin) else math.degrees(c.min_margin)
        chk = "—" if rec.physics is None else f"{rec.physics.successes}/{rec.physics.trials}"
        row = {"index": i, "part": part.name, "fences": design.length, "sides": sides,
               "angles": [math.degrees(f.angle) for f in design.fences], "margin": mm,
               "width_d": c.width_diameters, "length_d": c.belt_length / c.diameter,
               "check": chk, "recommended": rec.recommended, "ok": bench.successes,
               "n": bench.trials, "seed": 1000 + i, "friction": mu, "dxf_deviation": dev,
               "cpu_seconds": time.process_time() - t0}
        rows.append(row)
        if jsonl:
            with open(jsonl, "a") as fh:
                fh.write(json.dumps(row) + "\n")
        if target is not None:
            tmp = target.with_suffix(".part")
            tmp.write_text(json.dumps(row, indent=1))
            tmp.replace(target)
        print_row(row)
    print()
    summary(rows)


if __name__ == "__main__":
    main()
