"""Push, squeeze, push-grasp and pull plans in pymunk (seeded).

For each device: the demo bracket plus random parts (star-shaped for the jaw
and the gripper, convex for the finger: spec 4.4's non-convex parts need not
be feedable), scaled to 40-80 mm, planned by the library as the CLI does
(shortest plans), then run in :func:`partfeeder.physics.planar.run_planar_plan`
from random initial orientations.  Prints one row per part (smallest margin,
successes) and per device the totals with Wilson intervals and the success
rate split by smallest margin.

Usage::

    python benchmarks/bench_planar_physics.py [N_PARTS] [TRIALS] [DEVICE ...]

Defaults: 20 random parts + the bracket, 10 runs each, all four devices.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.parts import random_convex, random_star  # noqa: E402

from partfeeder.errors import NoDesignExists, PartfeederError  # noqa: E402
from partfeeder.geometry import Part  # noqa: E402
from partfeeder.io.parts import example_part  # noqa: E402
from partfeeder.validation.physics import run_physics  # noqa: E402
from partfeeder.validation.tolerance import wilson_interval  # noqa: E402

DEVICES = ("push", "squeeze", "push-grasp", "pull")


def scaled(part: Part, d: float, name: str) -> Part:
    h = np.asarray(part.hull)
    diam = float(np.sqrt(((h[:, None] - h[None]) ** 2).sum(-1).max()))
    return Part.from_vertices(np.asarray(part.vertices) * (d / diam), name=name)


def design(device: str, part: Part) -> dict:
    if device == "push":
        from partfeeder.feeders.jaw import MODEL, plan_push, push_plan_json

        return push_plan_json(plan_push(part), True, MODEL)
    if device in ("squeeze", "push-grasp"):
        from partfeeder.feeders.gripper import plan_grasp, squeeze_plan_json

        return squeeze_plan_json(plan_grasp(part, device), True)
    from partfeeder.feeders.finger import MODEL, plan_pull, pull_plan_json

    return pull_plan_json(plan_pull(part), True, MODEL)


def main() -> None:
    args = [a for a in sys.argv[1:]]
    n_parts = int(args[0]) if args else 20
    trials = int(args[1]) if len(args) > 1 else 10
    devices = [a for a in args[2:] if a in DEVICES] or list(DEVICES)
    for device in devices:
        rng = np.random.default_rng(7)
        parts = [example_part()]
        k = 0
        while len(parts) < n_parts + 1:
            d = float(rng.uniform(40, 80))
            gen = random_convex(rng, int(rng.integers(5, 9))) if device == "pull" \
                else random_star(rng, int(rng.integers(6, 10)))
            parts.append(scaled(gen, d, f"{'convex' if device == 'pull' else 'star'}-{k}"))
            k += 1
        print(f"\n{device}: {'part':<12} {'actions':>7} {'margin':>8} {'ok':>6} {'s':>5}")
        ok = n = 0
        by_margin: dict[str, list[int]] = {"< 1°": [0, 0], "1-2.5°": [0, 0], ">= 2.5°": [0, 0]}
        for part in parts:
            t0 = time.perf_counter()
            try:
                data = design(device, part)
            except (NoDesignExists, PartfeederError) as exc:
                print(f"{'':8}{part.name:<12} no plan: {exc}")
                continue
            res = run_physics(data, trials, seed=0)
            mm = data.get("min_margin")
            mdeg = math.degrees(mm) if isinstance(mm, int | float) else math.inf
            key = "< 1°" if mdeg < 1 else "1-2.5°" if mdeg < 2.5 else ">= 2.5°"
            by_margin[key][0] += res.successes
            by_margin[key][1] += res.trials
            ok += res.successes
            n += res.trials
            acts = len(data.get("reorientations", [])) + 1
            print(f"{'':8}{part.name:<12} {acts:>7} {mdeg:>7.2f}° "
                  f"{res.successes:>2}/{res.trials:<3} {time.perf_counter() - t0:>5.0f}",
                  flush=True)
        lo, hi = wilson_interval(ok, n)
        split = ", ".join(f"margin {k}: {a}/{b}" for k, (a, b) in by_margin.items() if b)
        print(f"{device}: {ok}/{n} = {ok / max(n, 1):.1%} (95% Wilson {lo:.1%}-{hi:.1%}); {split}")


if __name__ == "__main__":
    main()
