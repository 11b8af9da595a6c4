"""Seeded fuzz of the planar pipeline: reading, cleaning, planning, verifying.

Parts come from :mod:`partfeeder.geometry.fuzz` (convex, star, lattice, nearly
collinear, slivers, split vertices, huge and offset coordinates, near-regular,
centres of mass near the boundary or in the meta-stable band).  For each part
file:

* **read**: :func:`partfeeder.io.parts.part_from_json`; a refusal is one
  :class:`~partfeeder.errors.PartfeederError` (counted by reason); any other
  exception is an *internal error* (the CLI's exit 1);
* **changed**: the part silently differs from the input: a vertex that is not
  an input vertex, an input vertex farther than ``tol.length`` x size from the
  part's boundary (exact), or a default centre of mass farther than that from
  the exact centroid of the input polygon;
* **push**: :func:`partfeeder.feeders.jaw.plan_push`, the CLI's own check
  (:func:`partfeeder.simulation.push.simulate_push_plan`), and the judgement in
  exact rational arithmetic on the *input* polygon
  (:mod:`partfeeder.simulation.exact`), with every reorientation as planned and
  shifted by +-0.99 ``tol.margin`` (the documented guarantee);
* **squeeze** and **fences** (frictionless): planned and verified in their
  exact models; margins checked against ``tol.margin``.

A push plan, squeeze plan and frictionless fence design exist for every part
(spec 2.2, 3.1), so any "no design" is false.

Run (sharded and resumable: one JSON per shard in ``--out``)::

    nice -n 15 python3 benchmarks/bench_fuzz.py --seeds 0:20250 --shard 450 --out /tmp/fuzz
    python3 benchmarks/bench_fuzz.py --out /tmp/fuzz --summary

Prints a table of counts per family and the totals (the numbers of
``docs/reliability.md``); exit status 1 when any column but ``refused`` is
not zero.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import Counter, defaultdict
from fractions import Fraction
from typing import Any

import numpy as np

from partfeeder.errors import NoDesignExists, PartfeederError
from partfeeder.geometry.fuzz import FAMILIES, fuzz_part
from partfeeder.simulation.exact import ExactPart, exact_centroid
from partfeeder.tolerance import DEFAULT_TOLERANCE as TOL

COLUMNS = ["parts", "refused", "changed", "internal", "no_design", "unverified",
           "exact_fail", "margin_low"]


def _dist2_to_segment(p: tuple[Fraction, Fraction], a: tuple[Fraction, Fraction],
                      b: tuple[Fraction, Fraction]) -> Fraction:
    dx, dy = b[0] - a[0], b[1] - a[1]
    px, py = p[0] - a[0], p[1] - a[1]
    L2 = dx * dx + dy * dy
    t = (px * dx + py * dy) / L2 if L2 else Fraction(0)
    t = min(max(t, Fraction(0)), Fraction(1))
    ex, ey = px - t * dx, py - t * dy
    return ex * ex + ey * ey


def changed_reason(data: dict[str, Any], part: Any) -> str | None:
    """Why ``part`` silently differs from the input file, or ``None``."""
    vin = np.asarray(data["vertices"], dtype=np.float64)
    vout = np.asarray(part.vertices)
    inputs = {(float(x), float(y)) for x, y in vin}
    if any((float(x), float(y)) not in inputs for x, y in vout):
        return "vertex not in the input"
    scale = float(np.max(np.ptp(vin, axis=0)))
    eps = TOL.length * scale
    # float screen in centred coordinates, exact where it is close
    ref = vin.mean(axis=0)
    wi, wo = vin - ref, vout - ref
    a, b = wo, np.roll(wo, -1, axis=0)
    d = b - a
    L2 = np.einsum("ij,ij->i", d, d)
    for k, p in enumerate(wi):
        t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.where(L2 > 0, L2, 1), 0, 1)
        dist = float(np.min(np.hypot(*(p - a - t[:, None] * d).T)))
        if dist < 0.9 * eps:
            continue
        q = (Fraction(vin[k][0]), Fraction(vin[k][1]))
        qs = [(Fraction(x), Fraction(y)) for x, y in vout]
        best = min(_dist2_to_segment(q, qs[i], qs[(i + 1) % len(qs)]) for i in range(len(qs)))
        if best > Fraction(eps) ** 2:
            return f"input vertex {k} is {math.sqrt(best) / scale:.2g} x size from the part"
    c = np.asarray(part.center_of_mass)
    if data.get("center_of_mass") is not None:
        if tuple(float(x) for x in data["center_of_mass"]) != (float(c[0]), float(c[1])):
            return "centre of mass changed"
    else:
        # the rule: the exact centroid of the input polygon, carried exactly
        # by the part, and printed as its correctly rounded float
        ce = exact_centroid([(Fraction(x), Fraction(y)) for x, y in vin])
        if tuple(part.exact_center_of_mass) != ce:
            return "centre of mass moved"
        if (float(c[0]), float(c[1])) != (float(ce[0]), float(ce[1])):
            return "centre of mass not the rounded centroid"
    return None


def _mark(out: dict[str, Any], col: str, device: str, why: str) -> None:
    """Count ``col`` for this part (once) and record it per device."""
    out.setdefault(col, f"{device}: {why}")
    out["by_device"].append((device, col, why))


def judge(data: dict[str, Any], devices: tuple[str, ...]) -> dict[str, Any]:
    """Every count of one part file (the keys of ``COLUMNS`` that apply)."""
    from partfeeder.io.parts import part_from_json

    out: dict[str, Any] = {"by_device": []}
    try:
        part = part_from_json(data)
    except PartfeederError as exc:
        out["refused"] = str(exc).split(":")[-1].strip()[:60]
        return out
    except Exception as exc:  # noqa: BLE001
        out["internal"] = f"read: {type(exc).__name__}: {exc}"
        return out
    why = changed_reason(data, part)
    if why:
        _mark(out, "changed", "read", why)
    if "push" in devices:
        _judge_push(data, part, out)
    if "squeeze" in devices:
        _judge_squeeze(part, out)
    if "fences" in devices:
        _judge_fences(data, part, out)
    return out


def _judge_push(data: dict[str, Any], part: Any, out: dict[str, Any]) -> None:
    from partfeeder.feeders.jaw import plan_push
    from partfeeder.simulation.push import simulate_push_plan

    dev = "push"
    try:
        pp = plan_push(part)
        sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                                 unstable=pp.function.unstable, n_random=50)
    except NoDesignExists as exc:
        _mark(out, "no_design", dev, str(exc))
        return
    except PartfeederError as exc:
        _mark(out, "no_design", dev, f"refused: {exc}"[:80])  # a valid part: false
        return
    except Exception as exc:  # noqa: BLE001
        _mark(out, "internal", dev, f"{type(exc).__name__}: {exc}")
        return
    if not sim.verified:
        _mark(out, "unverified", dev, "the project's own check fails")
    _exact(data, pp.reorientations, pp.period, pp.final_orientation, pp.plan, dev, out)


def _exact(data: dict[str, Any], reo: list[float], period: float, final: float, plan: Any,
           dev: str, out: dict[str, Any]) -> None:
    """Judge a sequence of pushes in exact arithmetic on the input polygon, as
    planned and with every reorientation moved by +-0.99 margins."""
    ex = out.get("_exact")
    if ex is None:  # once per part (push and fences share it)
        ex = out["_exact"] = ExactPart.of(data["vertices"], data.get("center_of_mass"))
    if not ex.judge_plan(reo, period, final).ok:
        _mark(out, "exact_fail", dev, f"{len(reo) + 1} actions, period {period:.6g}")
    if plan.length > 1:
        g = 0.99 * TOL.margin
        low = plan.min_margin < TOL.margin
        if not low and not all(ex.judge_plan(reo, period, final, s).ok for s in (g, -g)):
            low = True
        if low:
            _mark(out, "margin_low", dev, f"{plan.min_margin:.3g}")


def _judge_squeeze(part: Any, out: dict[str, Any]) -> None:
    from partfeeder.feeders.gripper import plan_squeeze, verify

    dev = "squeeze"
    try:
        gp = plan_squeeze(part)
        sim = verify(gp, n_random=50)
    except NoDesignExists as exc:
        _mark(out, "no_design", dev, str(exc))
        return
    except PartfeederError as exc:
        _mark(out, "no_design", dev, f"refused: {exc}"[:80])  # a valid part: false
        return
    except Exception as exc:  # noqa: BLE001
        _mark(out, "internal", dev, f"{type(exc).__name__}: {exc}")
        return
    if not sim.verified:
        _mark(out, "unverified", dev, "the project's own check fails")
    if gp.plan.length > 1 and gp.plan.min_margin < TOL.margin:
        _mark(out, "margin_low", dev, f"{gp.plan.min_margin:.3g}")


def _judge_fences(data: dict[str, Any], part: Any, out: dict[str, Any]) -> None:
    from partfeeder.feeders.fences.design import design_fences, verify_design
    from partfeeder.feeders.fences.model import reorientation

    dev = "fences"
    try:
        d = design_fences(part)
        sim = verify_design(d, n_random=50)
    except NoDesignExists as exc:
        _mark(out, "no_design", dev, str(exc))
        return
    except PartfeederError as exc:
        _mark(out, "no_design", dev, f"refused: {exc}"[:80])  # a valid part: false
        return
    except Exception as exc:  # noqa: BLE001
        _mark(out, "internal", dev, f"{type(exc).__name__}: {exc}")
        return
    if not sim.verified:
        _mark(out, "unverified", dev, "the project's own check fails")
    # frictionless fences are pushes: the reorientation between two fences
    # (spec 3.1) makes the design a push plan, judged exactly
    sides = d.sides
    reo = [reorientation(sides[k - 1][0], a, d.model.exit_angle)
           for k, (_side, a) in enumerate(sides) if k > 0]
    _exact(data, reo, d.period, d.final_orientation, d.plan, dev, out)


def run(n: int, start: int, devices: tuple[str, ...], verbose: bool,
        checkpoint: str | None = None) -> dict[str, Counter]:
    """Judge parts ``start .. start + n - 1`` (one process); with
    ``checkpoint``, the counts so far are written there (JSON) every 100
    parts."""
    table, _fails, _dt = judge_range(start, start + n, devices, verbose, checkpoint)
    return table


def judge_range(a: int, b: int, devices: tuple[str, ...], verbose: bool = False,
                checkpoint: str | None = None
                ) -> tuple[dict[str, Counter], list[dict[str, Any]], float]:
    """Counts per family, every failing part (family, seed, column, reason)
    and the CPU seconds of parts ``a .. b - 1``.  Part ``i`` is
    ``fuzz_part(families[i % 9], i // 9)``."""
    names = sorted(FAMILIES)
    table: dict[str, Counter] = defaultdict(Counter)
    fails: list[dict[str, Any]] = []
    t0 = time.process_time()
    for i in range(a, b):
        if checkpoint and (i - a) % 100 == 0 and i > a:
            _write(checkpoint, {"seeds": [a, b], "done": i - a, "devices": list(devices),
                                "cpu_seconds": time.process_time() - t0, "complete": False,
                                "table": {k: dict(v) for k, v in table.items()},
                                "failures": fails})
        fam = names[i % len(names)]
        seed = i // len(names)
        data = fuzz_part(fam, seed)
        res = judge(data, devices)
        table[fam]["parts"] += 1
        for col in COLUMNS[1:]:
            if col in res:
                table[fam][col] += 1
        for dev, col, why in res.get("by_device", []):
            table["_devices"][f"{dev} {col}"] += 1
            if col != "refused" or verbose:
                fails.append({"index": i, "family": fam, "seed": seed, "device": dev,
                              "column": col, "why": str(why)[:200]})
        if "refused" in res:
            table["_reasons"][res["refused"]] += 1
    return table, fails, time.process_time() - t0


def _write(path: str, obj: dict[str, Any]) -> None:
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=1)
    import os

    os.replace(tmp, path)


def run_shards(a: int, b: int, shard: int, out: str, devices: tuple[str, ...]) -> None:
    """Judge parts ``a .. b - 1`` in shards of ``shard`` parts, one JSON per
    shard in ``out`` (``shard-<first>-<end>.json``); a shard whose JSON is
    complete is skipped, so an interrupted run resumes where it stopped."""
    import os

    os.makedirs(out, exist_ok=True)
    for s0 in range(a, b, shard):
        s1 = min(b, s0 + shard)
        path = os.path.join(out, f"shard-{s0:06d}-{s1:06d}.json")
        if os.path.exists(path):
            with open(path) as f:
                if json.load(f).get("complete"):
                    continue
        table, fails, cpu = judge_range(s0, s1, devices, checkpoint=path)
        reasons = table.pop("_reasons", Counter())
        _write(path, {"seeds": [s0, s1], "done": s1 - s0, "devices": list(devices),
                      "cpu_seconds": cpu, "complete": True,
                      "table": {k: dict(v) for k, v in table.items()},
                      "reasons": dict(reasons), "failures": fails})
        print(f"shard {s0}:{s1}: {cpu:.0f} s CPU, "
              f"{sum(1 for x in fails if x['column'] != 'refused')} failures", flush=True)


def summarise(out: str) -> tuple[dict[str, Counter], Counter, list[dict[str, Any]], float, int]:
    """The merged counts of every shard JSON in ``out`` (complete ones and
    the judged prefix of incomplete ones)."""
    import glob
    import os

    table: dict[str, Counter] = defaultdict(Counter)
    reasons: Counter = Counter()
    fails: list[dict[str, Any]] = []
    cpu, incomplete = 0.0, 0
    for path in sorted(glob.glob(os.path.join(out, "shard-*.json"))):
        with open(path) as f:
            d = json.load(f)
        for fam, cnt in d["table"].items():
            table[fam].update(cnt)
        reasons.update(d.get("reasons", {}))
        fails.extend(d.get("failures", []))
        cpu += d.get("cpu_seconds", 0.0)
        incomplete += not d.get("complete")
    return table, reasons, fails, cpu, incomplete


def print_table(table: dict[str, Counter]) -> Counter:
    """Print the counts per family as a markdown table; the totals."""
    print("| family | " + " | ".join(COLUMNS) + " |")
    print("|---|" + "---:|" * len(COLUMNS))
    total: Counter = Counter()
    for fam in sorted(k for k in table if not k.startswith("_")):
        total.update(table[fam])
        print(f"| {fam} | " + " | ".join(str(table[fam][c]) for c in COLUMNS) + " |")
    print("| **all** | " + " | ".join(f"**{total[c]}**" for c in COLUMNS) + " |")
    per = table.get("_devices", Counter())
    print("by device: " + (", ".join(f"{k} {v}" for k, v in sorted(per.items())) or "none"))
    return total


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", help="A:B, the part indices A .. B-1 (part i is family "
                    "i % 9, seed i // 9); with --out, judged in shards")
    ap.add_argument("--out", help="directory of one JSON per shard (resumable)")
    ap.add_argument("--shard", type=int, default=450, help="parts per shard")
    ap.add_argument("--summary", action="store_true",
                    help="only merge and print the shards in --out")
    ap.add_argument("--parts", type=int, default=2000)
    ap.add_argument("--start", type=int, default=0, help="index of the first part (chunks)")
    ap.add_argument("--devices", default="push,squeeze,fences")
    ap.add_argument("--json", help="write the counts to this file")
    ap.add_argument("--verbose", action="store_true")
    a = ap.parse_args(argv)
    devices = tuple(a.devices.split(","))
    if a.seeds:
        lo, hi = (int(x) for x in a.seeds.split(":"))
    else:
        lo, hi = a.start, a.start + a.parts
    if a.out:
        if not a.summary:
            run_shards(lo, hi, a.shard, a.out, devices)
        table, reasons, fails, cpu, incomplete = summarise(a.out)
        n = sum(c["parts"] for c in table.values())
        print(f"fuzz: {n} parts judged in {a.out} ({incomplete} shards incomplete), "
              f"{cpu:.0f} s CPU ({1000 * cpu / max(n, 1):.1f} ms per part)")
    else:
        table, fails, cpu = judge_range(lo, hi, devices, a.verbose, checkpoint=a.json)
        reasons = table.pop("_reasons", Counter())
        print(f"fuzz: parts {lo}..{hi - 1}, devices {a.devices}, "
              f"{cpu:.0f} s CPU ({1000 * cpu / max(hi - lo, 1):.1f} ms per part)")
        if a.json:
            _write(a.json, {"seeds": [lo, hi], "cpu_seconds": cpu, "complete": True,
                            "table": {k: dict(v) for k, v in table.items()},
                            "reasons": dict(reasons), "failures": fails})
    total = print_table(table)
    print("refusals by reason:")
    for r, k in reasons.most_common(12):
        print(f"  {k:6d}  {r}")
    for x in [f for f in fails if f["column"] != "refused"][:40]:
        print(f"  [{x['column']}] {x['family']}-{x['seed']}: {x['why']}", file=sys.stderr)
    bad = sum(total[c] for c in COLUMNS[2:])
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
