"""Benchmark: trap designs on the MuJoCo vibratory track against the exact model.

For the demo bracket and twelve other parts (scaled to a 40 mm hull
diameter, units mm) every trap kind the project designs for the part is
built (``design_trap``, default choices) and run on the track of
:mod:`partfeeder.physics.track` with its default drive (50 Hz, 0.35 mm,
20°, tilt 3°): ``--trials`` runs per stable orientation (default 100), and,
once per part, ``--trials`` random arrivals that measure the orientation
probabilities and the yield.  Seeded.

Resumable and shardable: one JSON file per (part, kind) in the ``--out``
directory (``PART__KIND.json``, written when the design finishes, with a
fingerprint of the design: a record whose design changed is re-run, the
others are kept), one ``PART__random.json`` per part; ``--shard I/N`` runs
every N-th task, ``--parts`` / ``--kinds`` select, ``--estimate`` prints
the runs left and their CPU estimate.  The tables (prediction against
physics per orientation with Wilson intervals, jams, and the cause of each
disagreement) are printed at the end, or from a directory with
``--summarise DIR``.

Run: ``nice -n 15 python benchmarks/bench_traps_physics.py --trials 100 --out DIR``
"""

from __future__ import annotations

import argparse
import hashlib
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


#: order of the runs: kinds whose design is independent of the track's limits
#: first (a changed design of a later kind re-runs only that kind)
RUN_ORDER = ("canyon", "slot", "balcony", "reverse-balcony", "gap", "balcony-pair", "polygon")

#: CPU seconds per track run, measured (docs/traps.md), for the estimate
CPU_PER_RUN = 0.06


def _key(data: dict[str, Any], trials: int, seed: int) -> str:
    """Fingerprint of what a record measured: the design's cut-out and
    parameters, trials and seed (a changed design rule re-runs the kind)."""
    blob = json.dumps({"trap": data.get("trap"), "parameters": data.get("parameters"),
                       "trials": trials, "seed": seed}, sort_keys=True, default=float)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _tasks(only: list[str] | None, kinds: list[str] | None, shard: tuple[int, int]
           ) -> list[tuple[Part, str]]:
    ps = [p for p in parts() if not only or p.name in only]
    ks = [k for k in RUN_ORDER if not kinds or k in kinds]
    tasks = [(p, k) for k in ks for p in ps]
    i, n = shard
    return tasks[i::n]


def _write(path: Path, rec: dict[str, Any]) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(rec, default=float))
    tmp.replace(path)


def run(trials: int, out: Path, only: list[str] | None = None, kinds: list[str] | None = None,
        shard: tuple[int, int] = (0, 1), seed: int = 0, estimate: bool = False,
        midpoint: bool = False) -> None:
    """Design every (part, kind) task of this shard and run it on the track;
    one JSON file per (part, kind) in ``out`` (``PART__KIND.json``), skipped
    when it exists with the same design fingerprint (resumable), and one
    ``PART__random.json`` per part (random arrivals over its first design)."""
    from partfeeder.errors import InternalCheckFailed
    from partfeeder.traps import design_trap, trap_json
    from partfeeder.validation.traps import run_trap_physics

    out.mkdir(parents=True, exist_ok=True)
    tasks = _tasks(only, kinds, shard)
    designs: dict[tuple[str, str], Any] = {}

    def design(part: Part, kind: str) -> Any:
        """(design, JSON, fingerprint, CPU s), or ``None`` (recorded) when none exists."""
        path = out / f"{part.name}__{kind}.json"
        t0 = time.process_time()
        try:
            d = design_trap(part, kind, physical=not midpoint)
        except (NoDesignExists, InternalCheckFailed) as exc:
            if not path.exists():
                _write(path, {"part": part.name, "kind": kind, "status": "no design",
                              "reason": str(exc), "error": type(exc).__name__})
            return None
        data = trap_json(d)
        designs[(part.name, kind)] = (d, data)
        return d, data, _key(data, trials, seed), time.process_time() - t0

    def done(part: Part, kind: str, key: str) -> bool:
        path = out / f"{part.name}__{kind}.json"
        return path.exists() and json.loads(path.read_text()).get("key") == key

    if estimate:
        n_runs = n_designs = 0
        for part, kind in tasks:
            got = design(part, kind)
            if got is not None and not done(part, kind, got[2]):
                n_designs += 1
                n_runs += trials * len(got[0].verdicts)
        print(f"{n_designs} designs to run: {n_runs} track runs, about "
              f"{n_runs * CPU_PER_RUN / 60:.0f} CPU minutes at {CPU_PER_RUN} s per run "
              f"(plus {trials} random arrivals per part without a record)", file=sys.stderr)
        return
    for part, kind in tasks:
        got = design(part, kind)
        if got is None or done(part, kind, got[2]):
            continue
        d, data, key, t_design = got
        t0 = time.process_time()
        res = run_trap_physics(data, trials, seed=seed, run_random=False)
        rec = {"part": part.name, "kind": kind, "status": "measured", "key": key,
               "trials": trials, "seed": seed, "parameters": d.parameters,
               "margin": d.margin, "cpu_seconds": time.process_time() - t0,
               "design_cpu_seconds": t_design,
               "physical": data.get("physical_margins"),
               **{k: v for k, v in res.extra.items()}}
        _write(out / f"{part.name}__{kind}.json", rec)
        print(f"{part.name:12s} {kind:16s} {rec['cpu_seconds']:6.1f} s CPU", file=sys.stderr,
              flush=True)
    randoms = []
    for part in {p.name: p for p, _ in tasks}.values():
        path = out / f"{part.name}__random.json"
        first = next((k for k in KINDS if (part.name, k) in designs), None)
        if first is None or path.exists() and \
                json.loads(path.read_text()).get("trials") == trials:
            continue
        randoms.append((part, first))
    for part, kind in randoms:
        d, data = designs[(part.name, kind)]
        t0 = time.process_time()
        res = run_trap_physics(data, 1, seed=seed + 1, random_trials=trials, run_random=True)
        rec = {"part": part.name, "kind": kind, "trials": trials, "seed": seed,
               "cpu_seconds": time.process_time() - t0,
               "random": res.extra.get("random"),
               "conveying_speed": res.extra.get("conveying_speed"),
               "feed_rate": res.extra.get("feed_rate")}
        _write(out / f"{part.name}__random.json", rec)
        print(f"{part.name:12s} random arrivals {rec['cpu_seconds']:6.1f} s CPU",
              file=sys.stderr, flush=True)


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


def _records(path: Path) -> tuple[list[dict[str, Any]], list[dict[str, Any]],
                                   list[dict[str, Any]]]:
    """(measured designs, designs that do not exist, random-arrival sets) from
    an ``--out`` directory (or a JSON-lines file of an older run)."""
    if path.is_dir():
        recs = [json.loads(f.read_text()) for f in sorted(path.glob("*.json"))]
    else:
        recs = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
    order = {p.name: i for i, p in enumerate(parts())}

    def key(r: dict[str, Any]) -> tuple[int, int]:
        return (order.get(r["part"], 99),
                KINDS.index(r["kind"]) if r.get("kind") in KINDS else 99)

    meas = sorted((r for r in recs if "per_orientation" in r), key=key)
    none = sorted((r for r in recs if r.get("status") == "no design"), key=key)
    rnd = sorted((r for r in recs if r.get("random") and "per_orientation" not in r), key=key)
    rnd += [r for r in meas if r.get("random")]
    return meas, none, rnd


def _category(cause: str) -> str:
    """Short name of a :func:`disagreement_cause` sentence."""
    for key, name in (("jam", "jams (wedged in the cut-out)"),
                      ("held by the railing", "held by the railing (rule 2)"),
                      ("crosses the cut-out", "crosses before it falls (rule 3)"),
                      ("turn", "turns over the cut-out (rule 5)"),
                      ("falls: static", "fed orientation falls: static margin (rule 1)"),
                      ("falls: bounces", "fed orientation falls while hopping (rule 6)"),
                      ("passes: unsafe by less", "rejected passes: static margin (rule 1)"),
                      ("passes while hopping", "rejected passes while hopping"),
                      ("stuck", "stuck before the trap")):
        if key in cause:
            return name
    return cause


def summarise(path: Path) -> None:
    from partfeeder.stats import wilson_interval
    from partfeeder.validation.traps import disagreement_cause

    rows, none, rnds = _records(path)
    _add_depths(rows)
    print("| part | trap | margin (its side) | delta | orientation | predicted | runs | fed | "
          "fell | jammed "
          "| stuck | turned | unsafe length | depth | fed rate (Wilson 95 %) | agrees | cause |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    n_or = n_ok = 0
    by_kind: dict[str, list[int]] = {}
    causes: dict[str, int] = {}
    min_trials = None
    by_rule: dict[tuple[str, bool], list[int]] = {}
    for r in rows:
        kk = by_kind.setdefault(r["kind"], [0, 0, 0, 0, 0])
        if r.get("physical"):
            rr = by_rule.setdefault((r["kind"], bool(r["physical"]["satisfied"])), [0, 0, 0])
            rr[0] += 1
            rr[1] += len(r["per_orientation"])
            rr[2] += sum(int(o["agrees"]) for o in r["per_orientation"])
        for o in r["per_orientation"]:
            n_or += 1
            n_ok += int(o["agrees"])
            jam = int(o.get("jammed", 0))
            stuck = int(o["stuck"])
            if "jammed" not in o:  # older records: every stuck run ended at the trap
                jam, stuck = stuck, 0
            kk[0] += 1
            kk[1] += int(o["agrees"])
            kk[2] += int(o["trials"])
            kk[3] += jam
            kk[4] += int(o["trials"]) - int(o["fed"] if o["predicted"] == "fed" else o["fell"])
            min_trials = int(o["trials"]) if min_trials is None else min(min_trials,
                                                                        int(o["trials"]))
            lo, hi = o["fed_interval"]
            lim = r["limits"]
            need = lim["min_unsafe_length"] if lim["min_unsafe_length"] is not None else math.nan
            tr = r["track"]
            hold = tr["thickness"] * (tr["friction"] + 0.5 * math.tan(tr["tilt"]))
            # one-parameter kinds: the margin on the side the orientation fails on
            ph = r.get("physical") or {}
            side = ph.get("fed_margin" if o["predicted"] == "fed" else "reject_margin",
                          r["margin"])
            cause = "" if o["agrees"] else disagreement_cause(
                {**o, "jammed": jam, "stuck": stuck}, side, lim["static_margin"],
                need, hold)
            if cause:
                head = _category(cause)
                causes[head] = causes.get(head, 0) + 1
            print(f"| {r['part']} | {r['kind']} | {side:.3g} | "
                  f"{r['limits']['static_margin']:.2f} | {math.degrees(o['orientation']):.1f}° | "
                  f"{o['predicted']} | {o['trials']} | {o['fed']} | {o['fell']} | {jam} | "
                  f"{stuck} | {o['turned']} | {o['unsafe_length']:.3g} | "
                  f"{o.get('rejection_depth', math.nan):.3g}"
                  f"{' R' if o.get('tips_towards_railing') else ''} | "
                  f"{o['fed_rate']:.2f} ({lo:.2f}-{hi:.2f}) | {'yes' if o['agrees'] else 'NO'} | "
                  f"{cause} |")
    print(f"\n{n_ok}/{n_or} (design, orientation) pairs agree in every run; "
          f"{len(rows)} designs, {len({r['part'] for r in rows})} parts, at least "
          f"{min_trials} runs per orientation")
    print("\n| kind | orientations | agree in every run | runs | disagreeing runs | jammed runs "
          "(Wilson 95 %) |")
    print("|---|---|---|---|---|---|")
    for k in KINDS:
        if k in by_kind:
            n, ok, runs, jam, bad = by_kind[k]
            lo, hi = wilson_interval(jam, runs)
            print(f"| {k} | {n} | {ok} | {runs} | {bad} | {jam} ({lo:.3f}-{hi:.3f}) |")
    if by_rule:
        print("\n| kind | track margins met | designs | orientations | agree in every run |")
        print("|---|---|---|---|---|")
        for (k, ok), (nd, no, na) in sorted(by_rule.items()):
            print(f"| {k} | {'yes' if ok else 'no'} | {nd} | {no} | {na} |")
    print("\nCauses of the disagreements (largest group of disagreeing runs per orientation):")
    for c, n in sorted(causes.items(), key=lambda x: -x[1]):
        print(f"- {c}: {n}")
    if none:
        print("\nNo design: " + "; ".join(f"{r['part']} {r['kind']} ({r.get('error')})"
                                          for r in none))
    print("\n| part | orientation | quasi-static P | measured P (Wilson 95 %) | measured P of "
          "the settled | yield of the design | speed mm/s |")
    print("|---|---|---|---|---|---|---|")
    for r in rnds:
        rnd = r["random"]
        for o in rnd["orientation_probability"]:
            lo, hi = o["interval"]
            n_set = rnd["trials"] * (1 - rnd["unsettled"])
            ms = o["measured"] * rnd["trials"] / n_set if n_set > 0 else math.nan
            print(f"| {r['part']} | {math.degrees(o['orientation']):.1f}° | "
                  f"{o['quasi_static']:.2f} | {o['measured']:.2f} ({lo:.2f}-{hi:.2f}) | "
                  f"{ms:.2f} | {r['kind']} {rnd['yield']:.2f} | "
                  f"{r.get('conveying_speed') or math.nan:.0f} |")
        print(f"| {r['part']} | unsettled | | {rnd['unsettled']:.2f} | | | |")


def _shard(text: str) -> tuple[int, int]:
    i, n = (int(x) for x in text.split("/"))
    if not 0 <= i < n:
        raise argparse.ArgumentTypeError("shard is I/N with 0 <= I < N")
    return i, n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=100, help="runs per orientation")
    ap.add_argument("--out", type=Path, default=Path("traps-physics"),
                    help="directory of per-(part, kind) JSON records (resumable)")
    ap.add_argument("--parts", nargs="*", default=None)
    ap.add_argument("--kinds", nargs="*", default=None, choices=KINDS)
    ap.add_argument("--shard", type=_shard, default=(0, 1), help="I/N: every N-th task from I")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--midpoint", action="store_true",
                    help="one-parameter kinds at the interval's midpoint (spec 6.3) instead "
                    "of the track's margins (design_trap(physical=False)), for comparison")
    ap.add_argument("--estimate", action="store_true",
                    help="print what is left to run and its CPU estimate, run nothing")
    ap.add_argument("--summarise", type=Path, default=None,
                    help="print the tables of a finished --out directory")
    a = ap.parse_args()
    if a.summarise is not None:
        summarise(a.summarise)
        return
    run(a.trials, a.out, a.parts, a.kinds, a.shard, a.seed, a.estimate, a.midpoint)
    if not a.estimate:
        summarise(a.out)


if __name__ == "__main__":
    main()
