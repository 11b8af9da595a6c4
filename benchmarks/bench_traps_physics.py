"""Benchmark: trap designs on the MuJoCo vibratory track against the exact model.

For the demo bracket and twelve other parts (scaled to a 40 mm hull
diameter, units mm) every trap kind the project designs for the part is
built (``design_trap``, default choices) and run on the track of
:mod:`partfeeder.physics.track` with its default drive (50 Hz, 0.35 mm,
20°, tilt 3°): ``--trials`` runs per stable orientation (default 100), and,
once per part, ``--trials`` random arrivals that measure the orientation
probabilities and the yield.  Seeded.  One JSON line per design is appended
to ``--out`` as it finishes; the table (prediction against physics per
orientation, with the cause of each disagreement) is printed at the end, or
from a finished file with ``--summarise FILE``.

Run: ``nice -n 10 python benchmarks/bench_traps_physics.py --out traps-physics.jsonl``
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from partfeeder.errors import NoDesignExists
from partfeeder.geometry import Part, convex_hull

KINDS = ("balcony", "reverse-balcony", "balcony-pair", "gap", "canyon", "slot", "polygon")


def _scaled(name: str, v: Any, com: Any = None, diameter: float = 40.0) -> Part:
    v = np.asarray(v, dtype=np.float64)
    h = convex_hull(v)
    D = float(np.max(np.linalg.norm(h[:, None] - h[None], axis=2)))
    k = diameter / D
    return Part.from_vertices(v * k, name=name,
                              center_of_mass=None if com is None else np.asarray(com) * k)


def parts() -> list[Part]:
    """The demo bracket and twelve others (seeded random ones included)."""
    from partfeeder.io.parts import example_part

    rng = np.random.default_rng(7)
    out = [example_part()]
    out.append(_scaled("rectangle", [[0, 0], [3, 0], [3, 1], [0, 1]]))
    out.append(_scaled("triangle", [[0, 0], [4, 0], [1, 2]]))
    out.append(_scaled("square-off", [[0, 0], [2, 0], [2, 2], [0, 2]], [0.7, 0.9]))
    out.append(_scaled("pocket", [[-4, 0], [-3, -1.5], [3, -1.5], [4, 0], [0.8, 0], [0.8, 2.0],
                                  [2.5, 2.0], [2.5, 2.3], [0.5, 2.3], [0.5, 0]]))
    out.append(_scaled("trapezoid", [[0, 0], [5, 0], [4, 2], [1.5, 2]]))
    out.append(_scaled("tee", [[0, 0], [1, 0], [1, 2], [2.5, 2], [2.5, 2.8], [-1.5, 2.8],
                               [-1.5, 2], [0, 2]]))
    out.append(_scaled("rhombus", [[0, 0], [3, 0], [4.5, 1.5], [1.5, 1.5]]))
    a = 2 * math.pi * np.arange(5) / 5
    out.append(_scaled("pentagon-off", np.c_[np.cos(a), np.sin(a)], [0.25, 0.1]))
    for n in (7, 9):
        while True:
            h = convex_hull(rng.normal(size=(n, 2)) * [2.0, 1.0])
            if len(h) >= 4:
                break
        out.append(_scaled(f"convex-{n}", h))
    for n in (8, 10):
        while True:
            t = np.sort(rng.uniform(0, 2 * math.pi, n))
            r = rng.uniform(0.45, 1.0, n)
            try:
                out.append(_scaled(f"star-{n}", np.c_[r * np.cos(t), r * np.sin(t)]))
                break
            except Exception:  # noqa: BLE001 - retry self-intersecting samples
                continue
    return out


def run(trials: int, out: Path, only: list[str] | None = None) -> None:
    from partfeeder.traps import design_trap, trap_json
    from partfeeder.validation.traps import run_trap_physics

    done = set()
    if out.exists():
        for line in out.read_text().splitlines():
            r = json.loads(line)
            done.add((r["part"], r["kind"]))
    for part in parts():
        if only and part.name not in only:
            continue
        first = True
        for kind in KINDS:
            if (part.name, kind) in done:
                first = False
                continue
            try:
                d = design_trap(part, kind)
            except NoDesignExists:
                continue
            data = trap_json(d)
            t0 = time.perf_counter()
            res = run_trap_physics(data, trials, seed=0, run_random=first)
            first = False
            rec = {"part": part.name, "kind": kind, "parameters": d.parameters,
                   "margin": d.margin, "seconds": time.perf_counter() - t0,
                   **{k: v for k, v in res.extra.items()}}
            with out.open("a") as f:
                f.write(json.dumps(rec, default=float) + "\n")
            print(f"{part.name:12s} {kind:16s} {rec['seconds']:6.1f} s", file=sys.stderr,
                  flush=True)


def _add_depths(rows: list[dict[str, Any]]) -> None:
    """Rejection depths (``validation.traps.rejection_depths``) for records
    written before they were stored: the design is rebuilt (deterministic)."""
    from partfeeder.traps import design_trap
    from partfeeder.validation.traps import rejection_depths

    by_name = {p.name: p for p in parts()}
    for r in rows:
        po = r["per_orientation"]
        if all("rejection_depth" in o for o in po) or all(o["agrees"] for o in po):
            continue
        d = design_trap(by_name[r["part"]], r["kind"])
        for o, (dep, tow) in zip(po, rejection_depths(d.placements, d.verdicts, d.trap),
                                 strict=True):
            o.setdefault("rejection_depth", dep)
            o.setdefault("tips_towards_railing", tow)


def summarise(path: Path) -> None:
    from partfeeder.validation.traps import disagreement_cause

    rows = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
    _add_depths(rows)
    print("| part | trap | margin | delta | orientation | predicted | fed | fell | stuck | "
          "turned | unsafe length | depth | fed rate (Wilson 95 %) | agrees | cause |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    n_or = n_ok = 0
    for r in rows:
        for o in r["per_orientation"]:
            n_or += 1
            n_ok += int(o["agrees"])
            lo, hi = o["fed_interval"]
            lim = r["limits"]
            need = lim["min_unsafe_length"] if lim["min_unsafe_length"] is not None else math.nan
            tr = r["track"]
            hold = tr["thickness"] * (tr["friction"] + 0.5 * math.tan(tr["tilt"]))
            cause = "" if o["agrees"] else disagreement_cause(
                o, r["margin"], lim["static_margin"], need, hold)
            print(f"| {r['part']} | {r['kind']} | {r['margin']:.3g} | "
                  f"{r['limits']['static_margin']:.2f} | {math.degrees(o['orientation']):.1f}° | "
                  f"{o['predicted']} | {o['fed']} | {o['fell']} | {o['stuck']} | "
                  f"{o['turned']} | {o['unsafe_length']:.3g} | "
                  f"{o.get('rejection_depth', math.nan):.3g}"
                  f"{' R' if o.get('tips_towards_railing') else ''} | "
                  f"{o['fed_rate']:.2f} ({lo:.2f}-{hi:.2f}) | {'yes' if o['agrees'] else 'NO'} | "
                  f"{cause} |")
    print(f"\n{n_ok}/{n_or} (design, orientation) pairs agree in every run; "
          f"{len(rows)} designs, {len({r['part'] for r in rows})} parts")
    print("\n| part | orientation | quasi-static P | measured P (Wilson 95 %) | measured P of "
          "the settled | yield of the first design | speed mm/s |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        rnd = r.get("random")
        if not rnd:
            continue
        for o in rnd["orientation_probability"]:
            lo, hi = o["interval"]
            n_set = rnd["trials"] * (1 - rnd["unsettled"])
            ms = o["measured"] * rnd["trials"] / n_set if n_set > 0 else math.nan
            print(f"| {r['part']} | {math.degrees(o['orientation']):.1f}° | "
                  f"{o['quasi_static']:.2f} | {o['measured']:.2f} ({lo:.2f}-{hi:.2f}) | "
                  f"{ms:.2f} | {r['kind']} {rnd['yield']:.2f} | {r['conveying_speed']:.0f} |")
        print(f"| {r['part']} | unsettled | | {rnd['unsettled']:.2f} | | | |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--out", type=Path, default=Path("traps-physics.jsonl"))
    ap.add_argument("--parts", nargs="*", default=None)
    ap.add_argument("--summarise", type=Path, default=None)
    a = ap.parse_args()
    if a.summarise is not None:
        summarise(a.summarise)
        return
    run(a.trials, a.out, a.parts)
    summarise(a.out)


if __name__ == "__main__":
    main()
