"""A practical search for k-vertex polygonal traps (spec 6.3.5).

The spec's route -- quantifier elimination over the 2k trap coordinates
(Theorem 6.20, O((nk)^O(k^2))) -- is not practical.  Instead:

1. **Seeds from caps.**  A part in orientation ``j`` is rejected as soon as
   some half-plane cap ``P_j ∩ K`` (``K`` bounded by a line through the
   centre of mass, see :mod:`partfeeder.traps.design`) fits inside the
   cut-out.  Each cap of each orientation to be rejected, slightly enlarged
   and reduced to at most ``k`` vertices (smallest-area enclosing polygon by
   greedy edge extension), is a candidate trap.  It rejects ``j`` by
   construction; the exact analysis (spec 6.2) decides the rest.
2. **Optimisation.**  ``scipy.optimize.differential_evolution`` (seeded)
   over the 2k vertex coordinates around the best seeds, minimising the
   number of wrongly fed/rejected orientations minus a bounded margin term
   (the signed distance of the centre of mass to the hull of the supported
   area, sampled over placements), within an evaluation budget.
3. **Judge.**  Only traps whose every orientation passes the exact
   analysis are returned; otherwise :class:`~partfeeder.errors.NoDesignExists`
   says no trap was found within the budget (which is not a proof that none
   exists).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.errors import InternalCheckFailed, InvalidInput, NoDesignExists
from partfeeder.geometry.part import Part, convex_hull
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance
from partfeeder.traps.analysis import analyse
from partfeeder.traps.model import PlacedPart, Trap, stable_placements

__all__ = ["search_polygon_trap", "reduce_polygon", "cap_polygon", "DEFAULT_BUDGET"]

#: default number of objective evaluations of the optimiser
DEFAULT_BUDGET = 600

#: the seed stage stops after this many traps with the feeding property
MAX_CANDIDATES = 6


def cap_polygon(pp: PlacedPart, theta: float) -> NDArray[np.float64]:
    """Convex hull of the cap ``P ∩ K(theta)`` in track coordinates (placement 0)."""
    import shapely

    P = shapely.Polygon(pp.vertices)
    u = np.array([math.cos(theta), math.sin(theta)])
    c = np.asarray(pp.com)
    R = 4.0 * max(1.0, float(np.max(np.abs(pp.vertices))))
    t = np.array([-u[1], u[0]])
    half = shapely.Polygon([c + R * t, c + R * t - R * u, c - R * t - R * u, c - R * t])
    cap = P.intersection(half)
    if cap.is_empty:
        return np.zeros((0, 2))
    return convex_hull(shapely.get_coordinates(cap))


def reduce_polygon(V: NDArray[np.float64], k: int) -> NDArray[np.float64]:
    """A convex polygon with at most ``k`` vertices containing convex ``V``:
    repeatedly drop the edge whose removal (extending its neighbours to meet)
    adds the least area.

    Examples
    --------
    >>> sq = np.array([[0.0, 0], [1, 0], [1, 1], [0.5, 1.2], [0, 1]])
    >>> reduce_polygon(sq, 4).shape
    (4, 2)
    """
    V = [np.asarray(v, dtype=np.float64) for v in V]  # type: ignore[assignment]
    while len(V) > k:
        n = len(V)
        best, bi, bp = math.inf, -1, None
        for i in range(n):
            a, b, c, d = V[i - 1], V[i], V[(i + 1) % n], V[(i + 2) % n]
            # replace edge (b, c) by the meeting point of lines (a, b) and (d, c)
            r, s = b - a, c - d
            den = r[0] * s[1] - r[1] * s[0]
            if abs(den) < 1e-15:
                continue
            w = d - a
            t = (w[0] * s[1] - w[1] * s[0]) / den
            if t <= 1.0:
                continue
            p = a + t * r
            area = 0.5 * abs((c[0] - b[0]) * (p[1] - b[1]) - (c[1] - b[1]) * (p[0] - b[0]))
            if area < best:
                best, bi, bp = area, i, p
        if bp is None:
            break
        V = V[:bi] + [bp] + V[bi + 2:] if bi + 1 < n else [bp] + V[1:bi]
    return np.array(V)


def _margin_proxy(pls: list[PlacedPart], trap: Any, want: int, qs: list[NDArray[np.float64]]
                  ) -> float:
    """Smallest signed distance (in the right sense) over orientations: for the
    wanted one, min over placements of the depth of c in CH(S); for the
    others, max over placements of its distance outside."""
    import shapely

    worst = math.inf
    for i, pp in enumerate(pls):
        best_out, min_in = -math.inf, math.inf
        for q in qs[i]:
            S = shapely.Polygon(pp.at(float(q))).difference(trap)
            c = shapely.Point(float(q), float(pp.com[1]))
            if S.is_empty:
                d = 1.0
            else:
                H = S.convex_hull
                d = H.exterior.distance(c) if H.geom_type == "Polygon" else 0.0
                d = -d if H.contains(c) else d  # >0 outside (unsafe)
            best_out, min_in = max(best_out, d), min(min_in, -d)
        worst = min(worst, min_in if i == want else best_out)
    return worst


def _judge(pls: list[PlacedPart], V: NDArray[np.float64], W: float,
           tol: Tolerance) -> tuple[list[bool], Trap] | None:
    try:
        trap = Trap.from_polygons([V], kind="polygon", track_width=W, tol=tol)
    except InvalidInput:
        return None
    fed: list[bool] = []
    for p in pls:
        fed.append(analyse(p, trap, tol).fed)
        if sum(fed) > 1:  # already two fed: not a feeder
            fed += [True] * (len(pls) - len(fed))
            break
    return fed, trap


def search_polygon_trap(part: Part, track_width: float, k: int = 4, seed: int = 0,
                        budget: int = DEFAULT_BUDGET, tol: Tolerance = DEFAULT_TOLERANCE,
                        n_directions: int = 24, accept_seeds: bool = True,
                        only: int | None = None) -> Any:
    """Search a trap with at most ``k`` vertices that feeds exactly one
    orientation (spec 6.3.5); returns a :class:`~partfeeder.traps.design.TrapDesign`.

    ``only`` (an index into the stable orientations) restricts the search to
    traps feeding that orientation.  ``accept_seeds=False`` uses the caps only
    as starting points of the optimiser (to exercise it in tests).

    Raises
    ------
    NoDesignExists
        Nothing found within ``budget`` evaluations.
    InvalidInput
        ``k < 3``.
    """
    from scipy.optimize import differential_evolution

    from partfeeder.traps.design import evaluate

    if k < 3:
        raise InvalidInput(f"a polygonal trap needs at least 3 vertices, got k={k}")
    pls, _ = stable_placements(part, tol)
    W = float(track_width)
    size = max(p.height for p in pls)
    thetas = np.linspace(0, 2 * math.pi, n_directions, endpoint=False) + 1e-3
    found: list[tuple[float, int, NDArray[np.float64]]] = []
    tried: list[tuple[int, int, NDArray[np.float64]]] = []
    for j, pj in enumerate(pls):
        for th in thetas:
            cap = cap_polygon(pj, float(th))
            if len(cap) < 3:
                continue
            cen = cap.mean(axis=0)
            for grow in (0.02, 0.08):
                V = reduce_polygon(cen + (cap - cen) * (1 + grow) + 0.0, k)
                V = V + np.sign(V - cen) * grow * 0.05 * size
                res = _judge(pls, V, W, tol)
                if res is None:
                    continue
                fed, trap = res
                tried.append((sum(fed), j, V))
                if sum(fed) == 1 and accept_seeds and (only is None or fed[only]):
                    want = fed.index(True)
                    found.append((0.0, want, V))
            if len(found) >= MAX_CANDIDATES:
                break
        if len(found) >= MAX_CANDIDATES:
            break
    if not found:
        # optimise around the seeds that rejected the most orientations
        rng = np.random.default_rng(seed)
        tried.sort(key=lambda t: t[0])
        evals = 0
        for want in range(len(pls)) if only is None else [only]:
            if evals >= budget:
                break
            pool = [t[2] for t in tried if t[0] >= 1][: 4]
            if not pool:
                pool = [t[2] for t in tried[:4]]
            for V0 in pool:
                if evals >= budget or found:
                    break
                span = 0.25 * size
                bounds = [(float(x) - span, float(x) + span) for x in np.ravel(V0)]
                qs = [np.linspace(float(V0[:, 0].min()) - p.x_range[1],
                                  float(V0[:, 0].max()) - p.x_range[0], 25) for p in pls]

                def obj(z: NDArray[np.float64], want: int = want,
                        qs: list[NDArray[np.float64]] = qs) -> float:
                    import shapely

                    V = z.reshape(-1, 2)
                    g = shapely.Polygon(V)
                    if not g.is_valid or g.area <= 0:
                        return 1e3
                    return -math.tanh(_margin_proxy(pls, g, want, qs) / size)

                per = max(8, (budget - evals) // max(1, len(pool)))
                r = differential_evolution(obj, bounds, seed=int(rng.integers(2**31)),
                                           maxiter=max(1, per // (5 * len(bounds))),
                                           popsize=5, tol=0, polish=False,
                                           init="latinhypercube", x0=np.ravel(V0))
                evals += int(r.nfev)
                V = r.x.reshape(-1, 2)
                res = _judge(pls, V, W, tol)
                if res is not None and sum(res[0]) == 1 and res[0][want]:
                    found.append((float(r.fun), want, V))
    if not found:
        raise NoDesignExists(
            f"no polygonal trap with at most {k} vertices was found within the search budget "
            f"({budget} evaluations; seeds from {len(tried)} half-plane caps); this is not a "
            "proof that none exists")
    # keep the candidate whose margin proxy is largest
    best = None
    for _, want, V in found:
        import shapely

        qs = [np.linspace(float(V[:, 0].min()) - p.x_range[1],
                          float(V[:, 0].max()) - p.x_range[0], 25) for p in pls]
        m = _margin_proxy(pls, shapely.Polygon(V), want, qs)
        if best is None or m > best[0]:
            best = (m, want, V)
    assert best is not None
    m, want, V = best
    params = {"vertices": [[float(x), float(y)] for x, y in V]}
    trap = Trap.from_polygons([V], kind="polygon", parameters=params, track_width=W, tol=tol)
    d = evaluate(part, trap, tol, kind="polygon", parameters=params,
                 region={"k": k, "candidates_feeding_one": len(found),
                         "seeds": len(tried)}, margin=float(m))
    if not d.verified:
        raise InternalCheckFailed("internal check failed: the polygonal trap does not verify")
    return d
