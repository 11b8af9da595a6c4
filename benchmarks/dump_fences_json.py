"""Dump the fences device's JSON for seeded random parts, one line per part,
to check that a change of the planner's or the layout's speed leaves every
printed field as it was (timing fields left out).

460 parts: 300 random convex 20-gons (the batch benchmark's catalogue seed),
40 star-shaped 12-gons, 40 convex 20-gons and 20 stars with friction 0.2,
30 convex 20-gons with ``tradeoff_table=false``, and 10 convex 12-gons each
with ``alternate``, ``max_same_side=2`` and ``robust``; the pymunk check off
(every design still verified in its exact model).  A part without a design
writes its error instead.

``--device push`` dumps ``partfeeder batch`` rows of the pushing jaw
instead (:func:`partfeeder.batch.tasks.run_task` on part files, so that the
file reader, the part's validation, the planner, the exact verification and
the row are all covered): each line holds the row (timing, worker and
path-dependent fields left out) and the design's JSON text as the batch
writes it.  Parts: the same 300 convex 20-gons and 40 star-shaped 12-gons,
40 convex 12-gons with ``robust``, 20 with ``robust_extra=1``, and
hand-made files: duplicate, collinear and nearly collinear vertices, a
closing vertex repeated, clockwise outlines, regular polygons (symmetric
parts), a part far from the origin, given centres of mass, and broken files
(self-intersecting, too few vertices, a centre of mass outside the part, a
byte-order mark, empty, CRLF line ends, broken JSON, Latin-1, a design).

``--lean`` dumps every fences part with ``tradeoff_table=false`` (the default
of ``partfeeder batch``, ``partfeeder.batch.tasks.BATCH_DEFAULTS``) instead.

Run:  nice -n 15 python3 benchmarks/dump_fences_json.py OUT.jsonl [--lean]
      nice -n 15 python3 benchmarks/dump_fences_json.py --device push OUT.jsonl
      (before and after a change; then ``cmp`` the two files)
"""

from __future__ import annotations

import json
import math
import sys
import time
from typing import Any

SEED = 20261217


def _strip(o: Any) -> Any:
    if isinstance(o, dict):
        return {k: _strip(v) for k, v in o.items()
                if not any(s in k for s in ("seconds", "elapsed", "timing", "cpu"))}
    if isinstance(o, list):
        return [_strip(v) for v in o]
    return o


def cases() -> list[tuple[str, int, int, dict[str, Any]]]:
    out: list[tuple[str, int, int, dict[str, Any]]] = []
    out += [("convex", 20, i, {}) for i in range(300)]
    out += [("simple", 12, i, {}) for i in range(40)]
    out += [("convex", 20, 1000 + i, {"friction": 0.2}) for i in range(40)]
    out += [("simple", 12, 1000 + i, {"friction": 0.2}) for i in range(20)]
    out += [("convex", 20, 2000 + i, {"tradeoff_table": False}) for i in range(30)]
    out += [("convex", 12, 3000 + i, {"alternate": True}) for i in range(10)]
    out += [("convex", 12, 4000 + i, {"max_same_side": 2}) for i in range(10)]
    out += [("convex", 12, 5000 + i, {"robust": True}) for i in range(10)]
    return out


def _push_files() -> list[tuple[str, dict[str, Any], dict[str, Any]]]:
    """(file stem, part file object, push options) of every push case."""
    from partfeeder.geometry.random import random_convex_part, random_simple_part

    def reg(n: int, r: float = 1.0, x0: float = 0.0) -> list[list[float]]:
        return [[x0 + r * math.cos(2 * math.pi * k / n), r * math.sin(2 * math.pi * k / n)]
                for k in range(n)]

    out: list[tuple[str, dict[str, Any], dict[str, Any]]] = []
    for i in range(300):
        out.append((f"convex-{i}", {"vertices": random_convex_part(20, SEED + i).vertices.tolist()},
                    {}))
    for i in range(40):
        out.append((f"simple-{i}", {"vertices": random_simple_part(12, SEED + i).vertices.tolist()},
                    {}))
    for i in range(40):
        v = random_convex_part(12, SEED + 6000 + i).vertices.tolist()
        out.append((f"robust-{i}", {"vertices": v}, {"robust": True}))
    for i in range(20):
        v = random_convex_part(12, SEED + 7000 + i).vertices.tolist()
        out.append((f"extra-{i}", {"vertices": v}, {"robust_extra": 1}))
    hand: list[tuple[str, dict[str, Any]]] = [
        ("dup-collinear", {"vertices": [[0, 0], [0, 0], [1, 0], [2, 0], [2, 0], [2, 1], [2, 2],
                                        [1, 2], [0, 2], [0, 1], [0, 0]]}),
        ("near-collinear", {"vertices": [[0, 0], [1, 1e-13], [2, 0], [2, 2], [2, 2 + 1e-13],
                                         [0, 2]]}),
        ("split-corner", {"vertices": [[0, 0], [1, 0], [1 + 4e-10, 1 - 4e-10],
                                       [1 - 4e-10, 1 + 4e-10], [0, 1]]}),
        ("clockwise-L", {"vertices": [[0, 0], [0, 3], [1, 3], [1, 1], [4, 1], [4, 0]]}),
        ("rectangle", {"vertices": [[0, 0], [3, 0], [3, 1], [0, 1]], "name": "plate"}),
        ("triangle", {"vertices": [[0, 0], [1, 0], [0.3, 0.8]], "units": "in"}),
        ("square-com", {"vertices": [[0, 0], [2, 0], [2, 2], [0, 2]],
                        "center_of_mass": [0.5, 0.7]}),
        ("far", {"vertices": [[1e6 + x, 1e6 + y] for x, y in
                              random_convex_part(10, SEED + 8000).vertices.tolist()]}),
        ("hull-collinear", {"vertices": [[0, 0], [1, 0], [2, 0], [2, 1], [0, 1], [1, 1 + 1e-12]]}),
        ("self-intersecting", {"vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}),
        ("two-vertices", {"vertices": [[0, 0], [1, 0]]}),
        ("com-outside", {"vertices": [[0, 0], [1, 0], [0, 1]], "center_of_mass": [5, 5]}),
        ("collinear-only", {"vertices": [[0, 0], [1, 0], [2, 0], [3, 0]]}),
    ]
    hand += [(f"regular-{n}", {"vertices": reg(n)}) for n in (3, 4, 5, 6, 8, 12)]
    # files that are not plain JSON text or not parts (the bytes as written)
    sq = b'{"vertices": [[0, 0], [2, 0], [2, 2], [0, 2]]}'
    hand += [("bom", {"bytes": b"\xef\xbb\xbf" + sq}), ("empty", {"bytes": b""}),
             ("crlf", {"bytes": sq.replace(b", ", b",\r\n")}), ("broken", {"bytes": sq[:-3]}),
             ("latin1", {"bytes": b'{"name": "\xe4", ' + sq[1:]}),
             ("design", {"schema": "partfeeder/fence-design@1"})]
    hand += [(f"regular-far-{n}", {"vertices": reg(n, 2.0, 50.0)}) for n in (4, 6)]
    out += [(stem, obj, {}) for stem, obj in hand]
    return out


def dump_push(path: str) -> None:
    """The push device's batch rows and design JSON, one line per part file."""
    import tempfile
    from pathlib import Path

    from partfeeder.batch import tasks as T
    from partfeeder.batch.catalogue import read_catalogue

    cases_ = _push_files()
    with tempfile.TemporaryDirectory() as d, open(path, "w") as f:
        root = Path(d)
        for k, (stem, obj, _) in enumerate(cases_):
            part_file = root / f"{k:04d}-{stem}.json"
            if "bytes" in obj:
                part_file.write_bytes(obj["bytes"])
            else:
                part_file.write_text(json.dumps(obj))
        entries = read_catalogue(root)
        t0 = time.process_time()
        for e, (stem, _, opt) in zip(entries, cases_, strict=True):
            for task in T.make_tasks([e], T.parse_devices("push"), {"push": opt}):
                res = T.run_task(task)
                row = {k: v for k, v in _strip(res.row).items()
                       if k not in ("worker", "source", "task_key")}
                # messages name the part file: its temporary folder left out
                line = json.dumps([stem, opt, row], sort_keys=True).replace(str(root), "CAT")
                f.write(line + "\n")
                f.write((res.design or "null") + "\n")
    print(f"CPU {time.process_time() - t0:.1f} s", file=sys.stderr)


def main() -> None:
    args = sys.argv[1:]
    device = "fences"
    if args[:1] == ["--device"]:
        device, args = args[1], args[2:]
    if device == "push":
        dump_push(args[0])
        return
    if device != "fences":
        sys.exit(f"--device: push or fences, not {device!r}")
    from partfeeder.devices.fences import design_fences
    from partfeeder.errors import PartfeederError
    from partfeeder.geometry.random import random_convex_part, random_simple_part

    lean = "--lean" in args[1:]
    t0 = time.process_time()
    with open(args[0], "w") as f:
        for fam, nv, seed, opt in cases():
            if lean:
                opt = {**opt, "tradeoff_table": False}
            make = random_convex_part if fam == "convex" else random_simple_part
            p = make(nv, SEED + seed)
            try:
                js = _strip(design_fences(p, physics_trials=0, **opt).to_json())
            except PartfeederError as e:
                js = {"error": type(e).__name__, "msg": str(e)}
            f.write(json.dumps([fam, nv, seed, opt, js], sort_keys=True) + "\n")
    print(f"CPU {time.process_time() - t0:.1f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
