"""Why planar plans leave their quasi-static models in pymunk (seeded).

Two diagnoses behind docs/validation.md, section 4, on the parts of
``benchmarks/bench_planar_physics.py``:

``push-grasp PART [RUNS]``
    Runs PART's push-grasp plan RUNS times (default 8) grasp by grasp: jaw 1
    pushes (compared with the push function ``P``), then jaw 2 closes
    (compared with ``H = S o P``).  Counts the grasps whose push-stable
    orientation lies within 2° of a squeeze maximum
    (:func:`partfeeder.validation.physics.narrow_squeeze_basins`) and how many
    of them, and of the others, ended as modelled (within 3°).

``pull``
    For every pull plan of the finger benchmark, per planned pull after the
    first: does the direction point, for some vertex the finger may hold,
    outward but outside that vertex's normal cone (where a frictionless
    finger slides along the rim), and does the admissible interval hold a
    direction that avoids this for every possible vertex, 5° inside the
    cones and 2.5° from the interval's ends?

Usage::

    python benchmarks/diagnose_planar_physics.py push-grasp star-14 12
    python benchmarks/diagnose_planar_physics.py pull
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_planar_physics import scaled  # noqa: E402
from tests.parts import random_convex, random_star  # noqa: E402

from partfeeder.geometry import Part  # noqa: E402
from partfeeder.io.parts import example_part  # noqa: E402

TWO_PI = 2 * math.pi


def parts(device: str) -> list[Part]:
    """The benchmark's parts for ``device`` (the same seeded sequence)."""
    rng = np.random.default_rng(7)
    out = [example_part()]
    k = 0
    while len(out) < 21:
        d = float(rng.uniform(40, 80))
        gen = random_convex(rng, int(rng.integers(5, 9))) if device == "pull" \
            else random_star(rng, int(rng.integers(6, 10)))
        out.append(scaled(gen, d, f"{'convex' if device == 'pull' else 'star'}-{k}"))
        k += 1
    return out


def _dist(x: float, pts: np.ndarray, c: float) -> float:
    return float(np.min(np.abs((x - np.asarray(pts) + c / 2) % c - c / 2)))


def push_grasp(name: str, runs: int) -> None:
    from partfeeder.feeders.gripper import plan_grasp, squeeze_plan_json
    from partfeeder.mechanics.push import push_function
    from partfeeder.mechanics.squeeze import on_full_circle, push_grasp_function, squeeze_function
    from partfeeder.physics.conveyor import scaled_speed
    from partfeeder.physics.planar import TableScene, _diameter, _extent, _settle
    from partfeeder.validation.physics import NARROW_SQUEEZE_BASIN

    part = next(p for p in parts("push-grasp") if p.name == name)
    data = squeeze_plan_json(plan_grasp(part, "push-grasp"), True)
    P, H = push_function(part), push_grasp_function(part)
    S2 = on_full_circle(squeeze_function(part))
    reo = [float(a) for a in data["reorientations"]]
    v, dt = scaled_speed(_diameter(part))
    rho = part.scale

    def grasp(angle: float) -> tuple[float, float]:
        # physics.planar.squeeze_action(kind="push-grasp"), angle after each jaw
        sc = TableScene(part, angle, mu_table=0.5, mu_jaw=0.0, speed=v, dt=dt)
        n = np.array([0.0, 1.0])
        lo, hi = _extent(sc.local, angle, n)
        gap = 0.05 * rho
        g2 = 1.5 * 4.0 * rho + gap
        sc.add_jaw(np.array([-3 * rho, lo - gap]), np.array([3 * rho, lo - gap]), n, grip=5.0)
        sc.add_jaw(np.array([-3 * rho, hi + g2]), np.array([3 * rho, hi + g2]), -n, grip=5.0)
        _settle(sc, [v, 0.0], (gap + 4.0 * rho) / v)
        a1 = float(sc.body.angle)
        _settle(sc, [0.0, v], (g2 + 2.5 * rho) / v)
        return a1, float(sc.body.angle)

    rng = np.random.default_rng(0)
    near = [0, 0]
    other = [0, 0]
    push_err = 0.0
    for _ in range(runs):
        ang = float(rng.uniform(0, TWO_PI))
        for r in [None, *reo]:
            start = ang if r is None else ang - r
            phi = (math.pi / 2 - start) % TWO_PI
            a1, ang = grasp(start)
            p = float(P(phi))
            push_err = max(push_err, _dist((math.pi / 2 - a1) % TWO_PI, np.array([p]), TWO_PI))
            ok = _dist((math.pi / 2 - ang) % TWO_PI, np.array([float(H(phi))]), TWO_PI) \
                < math.radians(3)
            box = near if _dist(p, S2.unstable, S2.circumference) < NARROW_SQUEEZE_BASIN \
                else other
            box[0] += ok
            box[1] += 1
    print(f"{name}: {runs} runs; pushes within {math.degrees(push_err):.2f}° of P; grasps from a "
          f"push-stable orientation within 2° of a squeeze maximum: {near[0]}/{near[1]} as "
          f"modelled; others {other[0]}/{other[1]}")


def pull() -> None:
    from partfeeder.errors import PartfeederError
    from partfeeder.feeders.finger import plan_pull

    def within(x: float, lo: float, hi: float) -> bool:  # x on the ccw arc lo -> hi
        return (x - lo) % TWO_PI <= (hi - lo) % TWO_PI

    m5, m25 = math.radians(5), math.radians(2.5)
    total = risky = fixable = 0
    for part in parts("pull"):
        try:
            pp = plan_pull(part)
        except PartfeederError as exc:
            print(f"{part.name}: no plan ({exc})")
            continue
        model = pp.model
        V = np.asarray(model.vertices)
        n = len(V)
        row = []
        for k in range(1, pp.plan.length):
            st = pp.plan.steps[k]
            assert st.interval is not None and st.reorientation is not None
            a, b = st.interval
            grid = np.linspace(a, b, 721)[1:-1]
            safe = np.ones(len(grid), dtype=bool)
            bad = False
            for s in pp.plan.steps[k - 1].possible:
                i = int(model.stable[s])
                e_next, e_prev = V[(i + 1) % n] - V[i], V[(i - 1) % n] - V[i]
                sig = float(model.sigma[s])
                # outward normals of the edges (i, i+1) and (i-1, i) of the ccw rim
                n_next = math.atan2(-e_next[0], e_next[1])
                n_prev = math.atan2(e_prev[0], -e_prev[1])
                lo_in, hi_in = math.atan2(e_next[1], e_next[0]), math.atan2(e_prev[1], e_prev[0])

                def ok(th: float, sig: float = sig, lo_in: float = lo_in, hi_in: float = hi_in,
                       n_prev: float = n_prev, n_next: float = n_next) -> bool:
                    d = (sig + th) % TWO_PI
                    return within(d, lo_in + m5, hi_in - m5) or within(d, n_prev + m5, n_next - m5)

                safe &= np.array([ok(float(t)) for t in grid])
                bad |= not ok(st.reorientation)
            room = safe & (np.minimum(grid - a, b - grid) >= m25)
            total += 1
            risky += bad
            fixable += bool(bad and room.any())
            row.append("risky" + (" (fixable)" if bad and room.any() else "") if bad else "ok")
        print(f"{part.name}: margin {math.degrees(pp.plan.min_margin):.2f}°, pulls after the "
              f"first: {', '.join(row)}")
    print(f"{total} pulls after the first; {risky} outward outside a possible vertex's normal "
          f"cone; {fixable} could be moved inside their admissible interval to avoid that")


def main() -> None:
    args = sys.argv[1:]
    if args and args[0] == "push-grasp":
        push_grasp(args[1] if len(args) > 1 else "star-14", int(args[2]) if len(args) > 2 else 8)
    elif args and args[0] == "pull":
        pull()
    else:
        print(__doc__)


if __name__ == "__main__":
    main()
