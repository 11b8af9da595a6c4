"""Benchmark: CPU time of the layout part of a fences row (spec 3.1's
designs laid out on a belt, docs/layout.md), per row of ``partfeeder batch``.

The rows are those of ``benchmarks/bench_batch.py`` (random convex 20-gons
``random_convex_part(20, 20261217 + i)``, ``devices.design("fences", part,
physics_trials=0)``, infeasible parts included).  Each stage of the layout
is timed by a wrapper (``time.process_time``) around its function in
``partfeeder.feeders.fences.layout``:

* widths: ``layout_widths`` (tips, contact ranges, tip ends across the belt,
  the belt width) of every candidate design of the trade-off;
* placement: ``LayoutWidths.place`` (the fences placed along the belt) and
  what the trade-off table asks for a design's belt length without its
  layout (``placed_belt_length``, or ``unplaced_belt_length`` on code from
  before it), and ``belt_length_floor``.

The same script times earlier code (whichever of those functions exist):
run it with ``PYTHONPATH`` on an export of an older commit to compare, in
alternating runs (CPU times rise with the load of a shared machine; the
ratio of alternating runs is the measure).  ``--table`` off is
``--set fences.tradeoff_table=false``.  The wrappers cost about 1 us per
call (a few hundredths of a ms per row).

Run:  nice -n 15 python3 benchmarks/bench_fences_layout.py [--parts 100] [--no-table] [--repeat 2]
"""

from __future__ import annotations

import argparse
import functools
import time
from collections.abc import Callable
from typing import Any

SEED = 20261217


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--parts", type=int, default=100)
    ap.add_argument("--no-table", action="store_true",
                    help="fences.tradeoff_table=false (only the layouts the choice needs)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="run N times, keep the run with the least CPU per row")
    args = ap.parse_args()

    from partfeeder import devices
    from partfeeder.errors import PartfeederError
    from partfeeder.feeders.fences import layout as L
    from partfeeder.geometry.random import random_convex_part

    acc: dict[str, float] = {}

    def timed(stage: str, f: Callable[..., Any]) -> Callable[..., Any]:
        @functools.wraps(f)
        def g(*a: Any, **k: Any) -> Any:
            t = time.process_time()
            try:
                return f(*a, **k)
            finally:
                acc[stage] = acc.get(stage, 0.0) + time.process_time() - t
        return g

    L.layout_widths = timed("widths", L.layout_widths)  # type: ignore[assignment]
    for name in ("place", "placed_belt_length", "unplaced_belt_length", "belt_length_floor"):
        f = getattr(L.LayoutWidths, name, None)
        if f is not None:
            setattr(L.LayoutWidths, name, timed("placement", f))
    # the trade-off imports layout_widths inside its functions: the wrapper is
    # the module attribute it finds
    parts = [random_convex_part(20, SEED + i) for i in range(args.parts)]
    opts: dict[str, Any] = {"physics_trials": 0}
    if args.no_table:
        opts["tradeoff_table"] = False
    devices.design("fences", parts[0], opts)  # imports, first-call set-up
    best: tuple[float, dict[str, float]] | None = None
    for _ in range(args.repeat):
        for cache in ("_TRANSITIONS", "_EXIT_HULLS", "_ROTATED", "_CENTRED", "_WIDTHS"):
            getattr(L, cache, {}).clear()
        if hasattr(L, "_tip"):
            L._tip.cache_clear()
        acc.clear()
        t0 = time.process_time()
        for p in parts:
            try:
                devices.design("fences", p, opts)
            except PartfeederError:
                pass
        row = (time.process_time() - t0) / len(parts) * 1e3
        if best is None or row < best[0]:
            best = (row, {k: v / len(parts) * 1e3 for k, v in acc.items()})
    assert best is not None
    row, st = best
    lay = st.get("widths", 0.0) + st.get("placement", 0.0)
    print(f"{args.parts} random convex 20-gons, fences rows, tradeoff_table="
          f"{not args.no_table}, CPU ms per row (best of {args.repeat})")
    print(f"row {row:.2f}  layout {lay:.2f}  (widths {st.get('widths', 0.0):.2f}, "
          f"placement {st.get('placement', 0.0):.2f})  rest {row - lay:.2f}")


if __name__ == "__main__":
    main()
