"""Dump the fences device's JSON for seeded random parts, one line per part,
to check that a change of the planner's or the layout's speed leaves every
printed field as it was (timing fields left out).

460 parts: 300 random convex 20-gons (the batch benchmark's catalogue seed),
40 star-shaped 12-gons, 40 convex 20-gons and 20 stars with friction 0.2,
30 convex 20-gons with ``tradeoff_table=false``, and 10 convex 12-gons each
with ``alternate``, ``max_same_side=2`` and ``robust``; the pymunk check off
(every design still verified in its exact model).  A part without a design
writes its error instead.

``--lean`` dumps every part with ``tradeoff_table=false`` (the default of
``partfeeder batch``, ``partfeeder.batch.tasks.BATCH_DEFAULTS``) instead.

Run:  nice -n 15 python3 benchmarks/dump_fences_json.py OUT.jsonl [--lean]
      (before and after a change; then ``cmp`` the two files)
"""

from __future__ import annotations

import json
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


def main() -> None:
    from partfeeder.devices.fences import design_fences
    from partfeeder.errors import PartfeederError
    from partfeeder.geometry.random import random_convex_part, random_simple_part

    lean = "--lean" in sys.argv[2:]
    t0 = time.process_time()
    with open(sys.argv[1], "w") as f:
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
