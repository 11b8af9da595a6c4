"""Fast analysis for a convex part over a convex trap (spec 6.2.2).

Lemma 6.7: the part is unsafe only while the centre of mass ``c`` is in the
interior of the trap, and then it is safe iff ``c`` lies in the convex hull
of ``P ∩ ∂T(q)``.  The points of ``P ∩ ∂T`` lie on the convex curve ``∂T``,
so that hull is ``T`` minus the *caps* cut off by the chords joining
consecutive crossings of ``∂P`` and ``∂T`` where ``∂T`` runs outside ``P``:
``c`` is unsafe iff it lies strictly inside ``T`` and strictly beyond one
chord.

Lemma 6.8: the crossings change only at vertex-edge events.  There are
O(n + m) of them (every vertex of one convex polygon crosses the boundary of
the other at most twice); each is found by binary search on the monotone
chains of the other polygon (O((n + m) log(n + m)) in all), and each changes
the set of crossing edge pairs locally (Lemma 6.9): a vertex between edges
``a`` and ``b`` crossing edge ``e`` toggles the pairs ``(a, e)`` and
``(b, e)``.  Between events the endpoints of each chord move linearly, so the
placements where ``c`` crosses a chord are roots of a quadratic.

A degenerate configuration (a vertex of one polygon at the height of a vertex
of the other: vertex-vertex contact or overlapping horizontal edges) makes
the toggles ambiguous; :func:`analyse_convex` then returns ``None`` and
:func:`partfeeder.traps.analysis.analyse` uses the general algorithm.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance
from partfeeder.traps.analysis import TrapVerdict
from partfeeder.traps.model import PlacedPart, Trap

__all__ = ["analyse_convex", "chain_crossings"]


def chain_crossings(V: NDArray[np.float64], ys: NDArray[np.float64]) -> tuple[
        NDArray[np.float64], NDArray[np.int64], NDArray[np.float64], NDArray[np.int64]]:
    """Where horizontal lines ``y = ys`` cross a convex ccw polygon ``V``.

    Returns ``(x_left, edge_left, x_right, edge_right)``; lines not strictly
    between the lowest and highest vertex get ``nan`` and ``-1``.  Binary
    search on the two y-monotone chains: O(log n) per line.

    Examples
    --------
    >>> V = np.array([[0.0, 0], [2, 0], [2, 2], [0, 2]])
    >>> xl, el, xr, er = chain_crossings(V, np.array([1.0, 3.0]))
    >>> xl.tolist(), el.tolist(), xr.tolist(), er.tolist()
    ([0.0, nan], [3, -1], [2.0, nan], [1, -1])
    """
    n = len(V)
    y = V[:, 1]
    lo, hi = int(np.argmin(y)), int(np.argmax(y))
    # right chain lo -> hi (ccw), left chain hi -> lo (ccw)
    r_idx = np.array([(lo + k) % n for k in range((hi - lo) % n + 1)])
    l_idx = np.array([(hi + k) % n for k in range((lo - hi) % n + 1)])
    ys = np.asarray(ys, dtype=np.float64)
    ok = (ys > y[lo]) & (ys < y[hi])
    out = []
    for idx, rev in ((l_idx, True), (r_idx, False)):
        cy = y[idx][::-1] if rev else y[idx]
        ci = idx[::-1] if rev else idx
        k = np.clip(np.searchsorted(cy, ys, side="right") - 1, 0, len(ci) - 2)
        a, b = ci[k], ci[k + 1]
        t = (ys - y[a]) / np.where(y[b] != y[a], y[b] - y[a], 1.0)
        x = V[a, 0] + t * (V[b, 0] - V[a, 0])
        # edge index in V's numbering: edge e joins e and e+1 (ccw)
        e = np.where(rev, b, a) if rev else a
        out.append((np.where(ok, x, np.nan), np.where(ok, e, -1)))
    (xl, el), (xr, er) = out
    return xl, el.astype(np.int64), xr, er.astype(np.int64)


def _cross(ax: float, ay: float, bx: float, by: float) -> float:
    return ax * by - ay * bx


def _quadratic_roots(a: float, b: float, c: float) -> list[float]:
    """Real roots of ``a q^2 + b q + c`` (sorted; a linear or constant
    polynomial has at most one / no root)."""
    if a == 0.0:
        return [] if b == 0.0 else [-c / b]
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return []
    sq = math.sqrt(disc)
    qq = -0.5 * (b + math.copysign(sq, b))
    r1 = qq / a
    r2 = c / qq if qq != 0.0 else r1
    return sorted((r1, r2))


def analyse_convex(pp: PlacedPart, trap: Trap,
                   tol: Tolerance = DEFAULT_TOLERANCE) -> TrapVerdict | None:
    """Fed or rejected for a convex part and a convex trap (spec 6.2.2,
    Theorem 6.10), or ``None`` in degenerate position.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> pp = PlacedPart.of(Part.from_vertices([[0, 0], [4, 0], [4, 2], [0, 2]]), math.pi / 2)
    >>> v = analyse_convex(pp, Trap.from_polygons([[[10, -1], [13, -1], [13, 5], [10, 5]]]))
    >>> v.fed, round(v.falls_at, 6), v.method
    (False, 10.0, 'convex')
    """
    P = np.asarray(pp.vertices) - pp.com
    T = np.asarray(trap.polygons[0]) - pp.com
    n, m = len(P), len(T)
    scale = max(1.0, float(np.max(np.abs(pp.vertices))))
    eps = tol.length * scale
    # degenerate heights: a vertex of one at the height of a vertex of the other
    ally = np.sort(np.concatenate([P[:, 1], T[:, 1]]))
    if np.any(np.diff(ally) <= eps):
        # equal heights within one polygon are fine (e.g. a horizontal edge)
        py, ty = np.sort(P[:, 1]), np.sort(T[:, 1])
        j = np.searchsorted(py, ty)
        near = np.minimum(np.abs(ty - py[np.clip(j, 0, n - 1)]),
                          np.abs(ty - py[np.clip(j - 1, 0, n - 1)]))
        if np.any(near <= eps):
            return None
    # events: trap vertex j on part edge e ; part vertex i on trap edge e
    ev_q: list[NDArray[np.float64]] = []
    ev_kind: list[NDArray[np.int64]] = []
    ev_a: list[NDArray[np.int64]] = []
    ev_b: list[NDArray[np.int64]] = []
    xl, el, xr, er = chain_crossings(P, T[:, 1])
    jj = np.arange(m)
    for x, e in ((xl, el), (xr, er)):
        ok = e >= 0
        ev_q.append(T[ok, 0] - x[ok])
        ev_kind.append(np.zeros(int(ok.sum()), dtype=np.int64))
        ev_a.append(jj[ok])
        ev_b.append(e[ok])
    xl, el, xr, er = chain_crossings(T, P[:, 1])
    ii = np.arange(n)
    for x, e in ((xl, el), (xr, er)):
        ok = e >= 0
        ev_q.append(x[ok] - P[ok, 0])
        ev_kind.append(np.ones(int(ok.sum()), dtype=np.int64))
        ev_a.append(ii[ok])
        ev_b.append(e[ok])
    q = np.concatenate(ev_q)
    if len(q) == 0:
        return TrapVerdict(pp.orientation, True, None, method="convex")
    kind = np.concatenate(ev_kind)
    ea, eb = np.concatenate(ev_a), np.concatenate(ev_b)
    order = np.argsort(q, kind="stable")
    q, kind, ea, eb = q[order], kind[order], ea[order], eb[order]
    # simultaneous events (parallel edges meeting) are fine: their toggles commute
    # and the interval between them is skipped -- also when rounding puts them
    # a few ulps apart: an interval no longer than the length tolerance holds
    # a single placement, where only some of the simultaneous toggles are
    # applied (its crossing set is meaningless).
    # placements with c strictly inside T(q)
    txl, _, txr, _ = chain_crossings(T, np.array([0.0]))
    if not np.isfinite(txl[0]):
        return TrapVerdict(pp.orientation, True, None, method="convex")
    cin = (float(txl[0]), float(txr[0]))
    dP = np.roll(P, -1, axis=0) - P
    dT = np.roll(T, -1, axis=0) - T
    crossing: set[tuple[int, int]] = set()
    unsafe: list[tuple[float, float]] = []
    crit: list[float] = []

    Pl, Tl = P.tolist(), T.tolist()
    dPl, dTl = dP.tolist(), dT.tolist()

    def point(i: int, j: int, qq: float) -> tuple[float, float, float, float]:
        """Crossing of part edge i and trap edge j: position at ``qq`` and velocity."""
        (px, py), (ex, ey) = Pl[i], dPl[i]
        (tx, ty), (fx, fy) = Tl[j], dTl[j]
        den = ex * fy - ey * fx
        wx, wy = tx - qq - px, ty - py
        s = (wx * fy - wy * fx) / den
        rate = -fy / den
        return px + s * ex, py + s * ey, rate * ex, rate * ey

    for k in range(len(q)):
        a, b = int(ea[k]), int(eb[k])
        if kind[k] == 0:  # trap vertex a (edges a-1, a) on part edge b
            pairs = ((b, (a - 1) % m), (b, a))
        else:  # part vertex a (edges a-1, a) on trap edge b
            pairs = (((a - 1) % n, b), (a, b))
        for pr in pairs:
            crossing ^= {pr}
        if k + 1 == len(q):
            break
        lo, hi = max(float(q[k]), cin[0]), min(float(q[k + 1]), cin[1])
        if hi - lo <= eps:
            continue
        qm = 0.5 * (lo + hi)
        if not crossing:
            # no crossings: P inside T (unsafe) or T inside P (safe)
            Tq = T - np.array([qm, 0.0])
            d = np.roll(Tq, -1, axis=0) - Tq
            w = P[0] - Tq
            if np.all(d[:, 0] * w[:, 1] - d[:, 1] * w[:, 0] > 0):
                unsafe.append((lo, hi))
            continue
        # order the crossings along ∂T (ccw) and find where ∂T leaves P
        pts = []
        for i, j in crossing:  # type: ignore[assignment]
            if dPl[i][0] * dTl[j][1] - dPl[i][1] * dTl[j][0] == 0:
                return None  # parallel crossing edges: degenerate, use the general path
            x, y, vx, vy = point(i, j, qm)  # type: ignore[arg-type,assignment]
            (tx, ty), (fx, fy) = Tl[j], dTl[j]
            tpar = ((x - (tx - qm)) * fx + (y - ty) * fy) / (fx * fx + fy * fy)
            leaves = fx * dPl[i][1] - fy * dPl[i][0] > 0
            pts.append((j + tpar, bool(leaves), x - qm * vx, y - qm * vy, vx, vy))
        pts.sort()
        for idx in range(len(pts)):
            p1 = pts[idx]
            if not p1[1]:
                continue
            p2 = pts[(idx + 1) % len(pts)]
            # f(q) = cross(X1(q), X2(q)); c beyond the chord iff f < 0
            ax, ay, bx, by = p1[2], p1[3], p1[4], p1[5]
            cx, cy, dx, dy = p2[2], p2[3], p2[4], p2[5]
            c0 = _cross(ax, ay, cx, cy)  # type: ignore[arg-type]
            c1 = _cross(ax, ay, dx, dy) + _cross(bx, by, cx, cy)  # type: ignore[arg-type]
            c2 = _cross(bx, by, dx, dy)
            roots = _quadratic_roots(c2, c1, c0)
            cuts = [lo] + [r for r in roots if lo < r < hi] + [hi]
            crit += cuts[1:-1]
            for u, v in zip(cuts[:-1], cuts[1:], strict=True):
                if v - u <= eps:
                    continue  # a single (critical, hence safe) placement: a double root
                s = 0.5 * (u + v)
                f = c0 + c1 * s + c2 * s * s
                if f < -tol.angle * scale * scale:
                    unsafe.append((u, v))
    if not unsafe:
        return TrapVerdict(pp.orientation, True, None, (), tuple(crit), "convex")
    unsafe.sort()
    merged = [unsafe[0]]
    for u, v in unsafe[1:]:
        if u <= merged[-1][1] + eps:
            merged[-1] = (merged[-1][0], max(merged[-1][1], v))
        else:
            merged.append((u, v))
    return TrapVerdict(pp.orientation, False, merged[0][0], tuple(merged), tuple(crit), "convex")


_ = math
