"""Exact analysis of a part sliding over a polygonal trap (spec 6.2.1).

The part moves in +x over a stationary trap; equivalently the trap slides
under the part.  Between two *events* -- placements where a vertex of the
part lies on an edge of the trap or a vertex of the trap on an edge of the
part (the vertex-edge crossings of spec 6.2.1, Fig. 6.4) -- the arrangement
of part and trap is combinatorially fixed: the vertices of the supported
area ``S(q)`` are part vertices outside the trap, trap vertices inside the
part and edge-edge intersections, each moving linearly in ``q``.  The centre
of mass ``c`` leaves ``CH(S(q))`` only when it becomes collinear with two of
them (Lemma 6.4: the extremal rays are pi apart), which is a quadratic
equation in ``q``.  Safety is constant between consecutive events and roots,
so one test per sub-interval decides it: the answer does not depend on any
sampling density.

This is the ray-angle sweep of spec 6.2.1 with the sweep replaced by explicit
enumeration of candidate critical placements: O(E K^2) for E = O(nm) events
and K = O(n + m) candidate points per interval (the spec's balanced-tree
sweep is O(n^2 m log n)); the convex fast path is :mod:`partfeeder.traps.convex`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from partfeeder.errors import InvalidInput
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance
from partfeeder.traps.model import PlacedPart, Trap, hull_contains_origin

__all__ = ["TrapVerdict", "analyse", "analyse_general", "is_safe", "events", "brute_force_fed"]


@dataclass(frozen=True)
class TrapVerdict:
    """Whether a part in one orientation survives a trap (Definition 6.5).

    Attributes
    ----------
    orientation : float
        Stable orientation (radians).
    fed : bool
    falls_at : float or None
        Rejected parts: the first placement (x of the centre of mass) where
        the part becomes unsafe -- the infimum of the first open interval of
        unsafe placements (the placement itself is critical).  ``None`` when
        fed.
    unsafe : tuple of (float, float)
        All maximal open intervals of unsafe placements, in +x order.
    critical : tuple of float
        Critical placements found (centre of mass on the hull boundary).
    method : str
        ``"general"`` (spec 6.2.1) or ``"convex"`` (spec 6.2.2).
    """

    orientation: float
    fed: bool
    falls_at: float | None
    unsafe: tuple[tuple[float, float], ...] = ()
    critical: tuple[float, ...] = ()
    method: str = "general"

    @property
    def witness(self) -> float | None:
        """A placement inside the first unsafe interval (for drawing)."""
        if not self.unsafe:
            return None
        a, b = self.unsafe[0]
        return a + min(0.5 * (b - a), 0.02 * max(1.0, abs(b - a)))


def _scale(pp: PlacedPart) -> float:
    return max(1.0, float(np.max(np.abs(pp.vertices))))


def events(pp: PlacedPart, trap: Trap) -> NDArray[np.float64]:
    """Sorted placements where a part vertex meets a trap edge or a trap
    vertex meets a part edge (spec 6.2.1, Lemma 6.8)."""
    P = np.asarray(pp.vertices)
    out: list[NDArray[np.float64]] = []
    for T in trap.polygons:
        T = np.asarray(T)
        for A, B, sign in ((P, T, -1.0), (T, P, 1.0)):
            # vertex a of A on edge (b1, b2) of B; placement q shifts the part by +q
            b1, b2 = B, np.roll(B, -1, axis=0)
            dy = b2[:, 1] - b1[:, 1]
            ok = np.abs(dy) > 0
            s = (A[:, None, 1] - b1[None, :, 1]) / np.where(ok, dy, 1.0)[None, :]
            hit = ok[None, :] & (s >= 0) & (s <= 1)
            xe = b1[None, :, 0] + s * (b2 - b1)[None, :, 0]
            # A = part: q = xe - a_x ; A = trap: q = a_x - xe
            q = sign * (A[:, None, 0] - xe)
            out.append(q[hit])
    if not out:
        return np.zeros(0)
    e = np.unique(np.concatenate(out))
    return e


def _candidates(P: NDArray[np.float64], traps: list[NDArray[np.float64]], q: float,
                shp: object, tshp: object) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Candidate vertices of S(q) near placement ``q`` as ``A + q' B`` in the
    part frame (centre of mass at the origin, trap shifted by ``-q'``)."""
    import shapely

    A: list[NDArray[np.float64]] = []
    Bv: list[NDArray[np.float64]] = []
    # part vertices not in the open trap
    inside = shapely.contains_xy(tshp, P[:, 0] + q, P[:, 1])
    keep = P[~inside]
    A.append(keep)
    Bv.append(np.zeros_like(keep))
    for T in traps:
        Tq = T - np.array([q, 0.0])
        tin = shapely.intersects_xy(shp, Tq[:, 0], Tq[:, 1])
        tv = T[tin]
        A.append(tv - 0.0)
        Bv.append(np.tile([-1.0, 0.0], (len(tv), 1)))
        # edge-edge intersections
        p1, p2 = P, np.roll(P, -1, axis=0)
        t1, t2 = Tq, np.roll(Tq, -1, axis=0)
        dp = (p2 - p1)[:, None, :]
        dt = (t2 - t1)[None, :, :]
        den = dp[..., 0] * dt[..., 1] - dp[..., 1] * dt[..., 0]
        w = t1[None, :, :] - p1[:, None, :]
        good = np.abs(den) > 0
        dd = np.where(good, den, 1.0)
        s = (w[..., 0] * dt[..., 1] - w[..., 1] * dt[..., 0]) / dd
        u = (w[..., 0] * dp[..., 1] - w[..., 1] * dp[..., 0]) / dd
        hit = good & (s > 0) & (s < 1) & (u > 0) & (u < 1)
        ii, jj = np.nonzero(hit)
        if len(ii):
            X = p1[ii] + s[ii, jj, None] * (p2 - p1)[ii]
            # X(q') = X + (q' - q) * dp * ds/dq, ds/dq = -dt_y / den
            rate = (-(dt[0, jj, 1]) / den[ii, jj])[:, None] * (p2 - p1)[ii]
            A.append(X - q * rate)
            Bv.append(rate)
    return np.concatenate(A), np.concatenate(Bv)


def _roots_in(A: NDArray[np.float64], B: NDArray[np.float64], lo: float, hi: float,
              scale: float, tol: Tolerance) -> NDArray[np.float64]:
    """Placements in (lo, hi) where the origin is collinear with two moving
    candidate points: ``(A_i + qB_i) x (A_j + qB_j) = 0``."""
    k = len(A)
    if k < 2:
        return np.zeros(0)
    i, j = np.triu_indices(k, 1)

    def cr(u: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]

    c0 = cr(A[i], A[j])
    c1 = cr(A[i], B[j]) + cr(B[i], A[j])
    c2 = cr(B[i], B[j])
    eps = tol.length * scale * scale
    roots: list[NDArray[np.float64]] = []
    lin = np.abs(c2) <= eps
    m = lin & (np.abs(c1) > eps)
    roots.append(-c0[m] / c1[m])
    q = ~lin
    disc = c1[q] ** 2 - 4 * c2[q] * c0[q]
    ok = disc >= 0
    sq = np.sqrt(np.where(ok, disc, 0.0))
    a2, b1 = c2[q][ok], c1[q][ok]
    # numerically stable quadratic roots
    qq = -0.5 * (b1 + np.copysign(sq[ok], b1))
    with np.errstate(divide="ignore", invalid="ignore"):
        r1 = qq / a2
        r2 = np.where(qq != 0, c0[q][ok] / qq, r1)
    roots += [r1, r2]
    r = np.concatenate(roots)
    r = r[np.isfinite(r) & (r > lo) & (r < hi)]
    return np.unique(r)


def _contains_many(A: NDArray[np.float64], B: NDArray[np.float64], qs: NDArray[np.float64],
                   scale: float, tol: Tolerance) -> NDArray[np.bool_]:
    """:func:`hull_contains_origin` of ``A + q B`` for every ``q`` in ``qs``."""
    qs = np.asarray(qs, dtype=np.float64)
    if len(A) == 0:
        return np.zeros(len(qs), dtype=bool)
    X = A[None, :, :] + qs[:, None, None] * B[None, :, :]
    r = np.hypot(X[..., 0], X[..., 1])
    near = np.any(r <= tol.length * scale, axis=1)
    a = np.sort(np.arctan2(X[..., 1], X[..., 0]), axis=1)
    gaps = np.diff(np.concatenate([a, a[:, :1] + 2 * math.pi], axis=1), axis=1)
    return near | (np.max(gaps, axis=1) <= math.pi + tol.angle)


def analyse_general(pp: PlacedPart, trap: Trap, tol: Tolerance = DEFAULT_TOLERANCE) -> TrapVerdict:
    """Decide exactly whether ``pp`` is fed or rejected by ``trap`` (spec 6.2.1,
    Theorem 6.6), for any simple polygonal part and trap.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.traps.model import PlacedPart, Trap
    >>> pp = PlacedPart.of(Part.from_vertices([[0, 0], [4, 0], [4, 2], [0, 2]]), math.pi / 2)
    >>> gap = Trap.from_polygons([[[10, -1], [11, -1], [11, 5], [10, 5]]])
    >>> analyse_general(pp, gap).fed
    True
    >>> wide = Trap.from_polygons([[[10, -1], [13, -1], [13, 5], [10, 5]]])
    >>> v = analyse_general(pp, wide)
    >>> v.fed, round(v.falls_at, 6)
    (False, 10.0)
    """
    import shapely

    P = np.asarray(pp.vertices) - pp.com
    traps = [np.asarray(T) - pp.com for T in trap.polygons]
    shp = shapely.Polygon(P)
    tshp = shapely.union_all([shapely.Polygon(T) for T in traps])
    shapely.prepare(shp)
    shapely.prepare(tshp)
    scale = _scale(pp)
    ev = events(pp, trap)
    if len(ev) == 0:
        return TrapVerdict(pp.orientation, True, None, method="general")
    # merge events closer than the length tolerance
    keep = np.concatenate([[True], np.diff(ev) > tol.length * scale])
    ev = ev[keep]
    unsafe: list[tuple[float, float]] = []
    crit: list[float] = []
    strict = Tolerance(length=tol.length, angle=-tol.angle, margin=tol.margin)
    for lo, hi in zip(ev[:-1], ev[1:], strict=True):
        qm = 0.5 * (lo + hi)
        A, B = _candidates(P, traps, qm, shp, tshp)
        roots = _roots_in(A, B, lo, hi, scale, tol)
        cuts = np.concatenate([[lo], roots, [hi]])
        mids = 0.5 * (cuts[:-1] + cuts[1:])
        ok = _contains_many(A, B, mids, scale, tol)
        for a, b, good in zip(cuts[:-1], cuts[1:], ok, strict=True):
            # an interval no longer than the length tolerance is one placement,
            # between two (numerically split) roots or events: critical, hence
            # safe (Lemma 6.2), never an unsafe interval of its own
            if good or b - a <= tol.length * scale:
                continue
            if unsafe and abs(unsafe[-1][1] - a) <= tol.length * scale:
                unsafe[-1] = (unsafe[-1][0], float(b))
            else:
                unsafe.append((float(a), float(b)))
        if len(roots):
            on = _contains_many(A, B, roots, scale, tol) & ~_contains_many(A, B, roots, scale,
                                                                           strict)
            crit.extend(float(r) for r in roots[on])
    fed = not unsafe
    return TrapVerdict(pp.orientation, fed, None if fed else unsafe[0][0], tuple(unsafe),
                       tuple(crit), "general")


def analyse(pp: PlacedPart, trap: Trap, tol: Tolerance = DEFAULT_TOLERANCE,
            method: str = "auto") -> TrapVerdict:
    """Fed or rejected, and where the part falls (spec 6.2).

    ``method="auto"`` uses the convex fast path (spec 6.2.2) when the part
    and the trap are convex and in general position, else the general
    algorithm (spec 6.2.1); ``"general"`` forces the latter, ``"convex"``
    the former (:class:`~partfeeder.errors.InvalidInput` if it does not apply).
    """
    if method == "convex" and not (pp.part.is_convex and trap.is_convex):
        raise InvalidInput("the convex fast path needs a convex part and a convex trap")
    if method in ("auto", "convex") and pp.part.is_convex and trap.is_convex:
        from partfeeder.traps.convex import analyse_convex

        v = analyse_convex(pp, trap, tol)
        if v is not None:
            return v
        if method == "convex":
            raise InvalidInput("degenerate position: the convex fast path does not apply "
                               "(a vertex of the part at the height of a trap vertex)")
    return analyse_general(pp, trap, tol)


# ---------------------------------------------------------------- reference
def is_safe(pp: PlacedPart, trap: Trap, q: float, tol: Tolerance = DEFAULT_TOLERANCE) -> bool:
    """Safety at one placement by direct construction of ``S(q)`` with shapely
    (Lemma 6.2): the brute-force reference, independent of the event code."""
    import shapely

    part = shapely.Polygon(pp.at(q))
    S = part.difference(trap.shapely())
    if S.is_empty:
        return False
    pts = shapely.get_coordinates(S)
    c = np.array([q, pp.com[1]])
    return hull_contains_origin(pts - c, _scale(pp), tol)


def brute_force_fed(pp: PlacedPart, trap: Trap, n: int = 4000,
                    tol: Tolerance = DEFAULT_TOLERANCE) -> tuple[bool, float | None]:
    """Dense scan of ``n`` placements across the trap (reference only)."""
    x0, x1 = pp.x_range
    lo = min(float(np.min(T[:, 0])) for T in trap.polygons) - x1 - 1e-6
    hi = max(float(np.max(T[:, 0])) for T in trap.polygons) - x0 + 1e-6
    for q in np.linspace(lo, hi, n):
        if not is_safe(pp, trap, float(q), tol):
            return False, float(q)
    return True, None


_ = math  # used in doctests
