"""Planar polygonal parts (spec 2.2.1).

A :class:`Part` is an immutable, validated simple polygon with a centre of
mass.  Validation happens once, in :meth:`Part.from_vertices`; everything
downstream trusts the type.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.errors import InvalidPart
from partfeeder.geometry.hull import monotone_chain
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["Part", "convex_hull", "clean_polygon", "exact_centroid"]


def _residual(exact: Fraction, x: float) -> float:
    """``float(exact - Fraction(x))``, correctly rounded, without the gcd of
    :class:`~fractions.Fraction` arithmetic (integer true division rounds
    correctly)."""
    a, b = x.as_integer_ratio()
    return (exact.numerator * b - a * exact.denominator) / (exact.denominator * b)


def _readonly(a: NDArray[np.float64]) -> NDArray[np.float64]:
    a = np.ascontiguousarray(a, dtype=np.float64)
    a.setflags(write=False)
    return a


def _signed_area(v: NDArray[np.float64]) -> float:
    """Shoelace area, in coordinates centred on the first vertex (the area of
    a small part far from the origin is otherwise lost to cancellation)."""
    v = np.asarray(v, dtype=np.float64)
    if len(v) == 0:
        return 0.0
    w = v - v[0]
    x, y = w[:, 0], w[:, 1]
    # np.roll(a, -1), without its generality (the same contiguous array)
    x1, y1 = np.concatenate((x[1:], x[:1])), np.concatenate((y[1:], y[:1]))
    return 0.5 * float(np.dot(x, y1) - np.dot(x1, y))


def exact_centroid(vertices: NDArray[np.float64]) -> tuple[Fraction, Fraction]:
    """The area centroid of the polygon ``vertices`` (either orientation),
    exactly: every float is the rational it denotes, and the shoelace sums
    are computed in integers (all coordinates scaled by one power of two), so
    the result is the exact centroid of the input, whatever its position.

    Examples
    --------
    >>> exact_centroid(np.array([[1e8, 1e8], [1e8 + 3, 1e8], [1e8, 1e8 + 3]]))
    (Fraction(100000001, 1), Fraction(100000001, 1))
    """
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 2)
    # every float is p / 2**k: scale all of them by the largest 2**k
    ratios = [x.as_integer_ratio() for x in v.ravel().tolist()]
    K = max(q.bit_length() - 1 for _, q in ratios)
    flat = [p << (K - (q.bit_length() - 1)) for p, q in ratios]
    x0, y0 = flat[0], flat[1]
    X = [x - x0 for x in flat[0::2]]
    Y = [y - y0 for y in flat[1::2]]
    a = cx = cy = 0
    for xa, ya, xb, yb in zip(X, Y, X[1:] + X[:1], Y[1:] + Y[:1], strict=True):
        cr = xa * yb - xb * ya
        a += cr
        cx += (xa + xb) * cr
        cy += (ya + yb) * cr
    if a == 0:
        raise InvalidPart("a polygon of zero area has no centroid")
    # (x0 + cx / 3a) / 2**K as one fraction (one normalisation, the same value)
    den = (3 * a) << K
    return Fraction(3 * a * x0 + cx, den), Fraction(3 * a * y0 + cy, den)


def _segment_distances(w: NDArray[np.float64], keep: NDArray[np.int64]) -> NDArray[np.float64]:
    """Distance of every vertex of the closed polygon ``w`` from the edge of
    the sub-polygon ``w[keep]`` that replaces it (``keep`` increasing; vertex
    ``i`` between ``keep[j]`` and ``keep[j+1]``, cyclically, is replaced by
    that edge)."""
    n = len(w)
    idx = np.arange(n)
    j = np.searchsorted(keep, idx, side="right") - 1  # -1: before keep[0]
    a = w[keep[j % len(keep)]]
    b = w[keep[(j + 1) % len(keep)]]
    ab = b - a
    L2 = np.einsum("ij,ij->i", ab, ab)
    t = np.where(L2 > 0, np.einsum("ij,ij->i", w - a, ab) / np.where(L2 > 0, L2, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    q = a + t[:, None] * ab
    return np.hypot(*(w - q).T)


#: how far outside the sleeve of ``eps`` (a factor of ``eps``) a vertex must lie
#: for :func:`_clean_indices` to skip its exact (numpy) test; the two tests
#: differ by a few rounding errors, far less than this
_SLEEVE_MARGIN = 1.5


def _clean_indices(w: NDArray[np.float64], eps: float) -> NDArray[np.int64]:
    """Indices of the vertices of the closed polygon ``w`` that cleaning keeps.

    One pass, one vertex at a time (a removal changes its neighbours, so two
    neighbouring vertices are never judged against each other's old
    segments):

    1. a vertex closer than ``eps`` to the last kept vertex is a duplicate
       (this includes a repeated closing vertex);
    2. a vertex is collinear and dropped when every input vertex between its
       kept neighbours lies within ``eps`` of the segment joining them.

    Rule 2 is decided greedily, and afterwards checked exactly on every input
    vertex; a segment that fails the check gets its farthest input vertex back
    (Douglas-Peucker refinement), so the cleaned polygon never lies farther
    than ``eps`` from any input vertex.  The cleaned vertices are input
    vertices.
    """
    n = len(w)
    # 1. duplicates against the last kept vertex (never the last seen one, so
    # a chain of close points cannot drift)
    pts = w.tolist()
    dist = math.dist
    keep: list[int] = [0]
    last = pts[0]
    for i in range(1, n):
        if dist(last, pts[i]) > eps:
            keep.append(i)
            last = pts[i]
    while len(keep) > 1 and dist(pts[keep[0]], pts[keep[-1]]) <= eps:
        keep.pop()
    if len(keep) < 3:
        return np.asarray(keep, dtype=np.int64)
    # 2. collinear vertices: a stack; the top is dropped when the input
    # vertices from the one below it to the new vertex all lie within eps of
    # the segment joining those two
    def removable(i0: int, i1: int) -> bool:
        # the vertex after i0 lies clearly (with a margin of many rounding
        # errors) outside the sleeve: the exact test below says no too, and
        # the numpy calls it costs are skipped
        j = i0 + 1 if i0 + 1 < n else 0
        if j != i1:
            ux, uy = xs[i1] - xs[i0], ys[i1] - ys[i0]
            vx, vy = xs[j] - xs[i0], ys[j] - ys[i0]
            if abs(ux * vy - uy * vx) > _SLEEVE_MARGIN * eps * math.hypot(ux, uy):
                return False
        a, b = w[i0], w[i1]
        ab = b - a
        L2 = float(ab @ ab)
        if L2 == 0.0:
            return False
        if i1 > i0:
            seg = w[i0 + 1 : i1]
        else:
            seg = np.concatenate([w[i0 + 1 :], w[:i1]])
        if len(seg) > 64:  # cheap test first: the middle vertex
            mid = seg[len(seg) // 2] - a
            if abs(float(ab[0] * mid[1] - ab[1] * mid[0])) > eps * math.sqrt(L2):
                return False
        rel = seg - a
        t = (rel @ ab) / L2
        cr = np.abs(ab[0] * rel[:, 1] - ab[1] * rel[:, 0]) / math.sqrt(L2)
        return bool(np.all((t >= 0.0) & (t <= 1.0) & (cr <= eps)))

    # forward scan with a sleeve (Zhao and Saalfeld): from the anchor, the
    # directions within eps of every vertex passed so far form a wedge; the
    # next vertex extends the segment while its direction stays inside it
    # and it does not turn back, so the decision costs O(1) per vertex
    xs, ys = w[:, 0].tolist(), w[:, 1].tolist()
    stack: list[int] = [keep[0]]
    tip = keep[1]
    ax, ay = xs[stack[-1]], ys[stack[-1]]
    rx, ry = xs[tip] - ax, ys[tip] - ay
    lo_w, hi_w, rmax = -math.inf, math.inf, 0.0
    atan2, hypot, asin = math.atan2, math.hypot, math.asin
    for i in keep[2:]:
        # the current tip would become an intermediate vertex: narrow the wedge
        # (a hair inside eps, so that the exact check below rarely disagrees)
        dx, dy = xs[tip] - ax, ys[tip] - ay
        t_ang, t_r = atan2(rx * dy - ry * dx, rx * dx + ry * dy), hypot(dx, dy)
        half = asin(min(1.0, 0.999 * eps / t_r)) if t_r > 0 else math.pi
        nlo, nhi = max(lo_w, t_ang - half), min(hi_w, t_ang + half)
        dx, dy = xs[i] - ax, ys[i] - ay
        ang, r = atan2(rx * dy - ry * dx, rx * dx + ry * dy), hypot(dx, dy)
        if nlo <= ang <= nhi and r >= max(rmax, t_r) and abs(ang) < math.pi / 2:
            lo_w, hi_w, rmax = nlo, nhi, max(rmax, t_r)
            tip = i
            continue
        stack.append(tip)
        ax, ay = xs[tip], ys[tip]
        tip = i
        rx, ry = xs[tip] - ax, ys[tip] - ay
        lo_w, hi_w, rmax = -math.inf, math.inf, 0.0
    stack.append(tip)
    # close the cycle: the first and last kept vertices may be collinear too
    changed = True
    while changed and len(stack) >= 3:
        changed = False
        if removable(stack[-2], stack[0]):
            stack.pop()
            changed = True
        elif removable(stack[-1], stack[1]):
            stack.pop(0)
            changed = True
    out = np.asarray(sorted(stack), dtype=np.int64)
    if len(out) == n:
        # every vertex kept: each is its own segment's end (distance 0), the
        # exact check below would find nothing to refine
        return out
    # exact check on every input vertex; refine where the greedy pass erred
    for _ in range(n):
        if len(out) < 3:
            break
        dist = _segment_distances(w, out)  # type: ignore[assignment]
        bad = dist > eps  # type: ignore[operator]
        if not np.any(bad):
            break
        # the farthest input vertex of every segment that fails
        seg = np.searchsorted(out, np.arange(n), side="right") - 1
        order = np.lexsort((-dist, seg))  # type: ignore[operator]
        first = order[np.r_[True, seg[order][1:] != seg[order][:-1]]]
        add = first[bad[first]]  # type: ignore[index]
        out = np.union1d(out, add).astype(np.int64)
    return out


def clean_polygon(vertices: NDArray[np.float64], eps: float) -> NDArray[np.float64]:
    """Remove duplicate and collinear vertices of a closed polygon.

    Centred arithmetic (coordinates relative to the first vertex), one vertex
    at a time; every input vertex lies within ``eps`` of the cleaned polygon,
    whose vertices are input vertices (see :func:`_clean_indices`).

    Parameters
    ----------
    vertices : (n, 2) array
        Vertices in order; the closing vertex need not be repeated.
    eps : float
        Absolute length tolerance: points closer than ``eps`` are merged, and a
        vertex within ``eps`` of the segment joining its neighbours is dropped.

    Returns
    -------
    (m, 2) array
        The cleaned vertices, in the same order.

    Examples
    --------
    A unit square with one corner split into two points 1.2e-9 apart stays a
    square (removing both split points at once would leave a triangle):

    >>> sq = [[0, 0], [1, 0], [1 + 4e-10, 1 - 4e-10], [1 - 4e-10, 1 + 4e-10], [0, 1]]
    >>> len(clean_polygon(np.array(sq), 1e-9))
    4
    """
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 2)
    if len(v) == 0:
        return v.copy()
    return v[_clean_indices(v - v[0], eps)].copy()


def convex_hull(points: ArrayLike, tol: Tolerance = DEFAULT_TOLERANCE) -> NDArray[np.float64]:
    """Convex hull of planar points, counter-clockwise, strictly convex.

    Collinear points on the hull boundary are dropped (Andrew's monotone chain
    with a relative tolerance).

    Examples
    --------
    >>> convex_hull([[0, 0], [1, 0], [2, 0], [1, 1], [0.5, 0.2]]).tolist()
    [[0.0, 0.0], [2.0, 0.0], [1.0, 1.0]]
    """
    a = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    Pt = tuple[float, float]
    pts: list[Pt]
    flat = a.ravel().tolist()
    if 0.0 in flat or not all(map(math.isfinite, flat)):
        # a signed zero: 0.0 and -0.0 are one point, and which of the two
        # np.unique keeps is its choice (and NaN is not equal to itself)
        p = np.unique(a, axis=0)
        if len(p) < 3:
            return p
        # Python floats: the same IEEE arithmetic as numpy scalars, 10x faster
        pts = [(x, y) for x, y in p.tolist()]
    else:
        # without signed zeros, equal points are equal floats: the sorted
        # set is np.unique's (sorted, without repeats), without its cost
        pts = sorted(set(zip(flat[0::2], flat[1::2], strict=True)))
        if len(pts) < 3:
            return np.array(pts, dtype=np.float64).reshape(-1, 2)
    xs = [q[0] for q in pts]
    ys = [q[1] for q in pts]
    scale = max(max(xs) - min(xs), max(ys) - min(ys)) or 1.0
    eps = tol.length * scale

    # geometry.hull.monotone_chain with its test inlined (the same
    # arithmetic, without a call per test): a middle point a is kept when it
    # lies more than eps (a length) left of the line o->b; an area-based
    # threshold would drop vertices of fine polygons (n ~ 10^4)
    hypot = math.hypot
    chains: list[list[Pt]] = []
    for seq in (pts, pts[::-1]):
        chain: list[Pt] = []
        for b in seq:
            bx, by = b
            while len(chain) >= 2:
                ox, oy = chain[-2]
                ax, ay = chain[-1]
                if (ax - ox) * (by - oy) - (ay - oy) * (bx - ox) > eps * hypot(bx - ox, by - oy):
                    break
                chain.pop()
            chain.append(b)
        chains.append(chain)
    return np.array(chains[0][:-1] + chains[1][:-1], dtype=np.float64)


@dataclass(frozen=True)
class Part:
    """A validated planar polygonal part.

    Use :meth:`from_vertices` (or the readers in :mod:`partfeeder.io`) to make
    one; the constructor itself does no validation.

    Attributes
    ----------
    name : str
    vertices : (n, 2) read-only array
        The cleaned polygon, counter-clockwise, in the part frame (spec 2.2.1).
    center_of_mass : (2,) read-only array
        The area centroid of the *input* polygon (exactly, then rounded:
        :attr:`exact_center_of_mass`) unless the part file gave one; cleaning
        never moves it.
    units : str
        Length units of the coordinates (``"mm"`` by default).

    Examples
    --------
    >>> p = Part.from_vertices([[0, 0], [2, 0], [2, 1], [0, 1]], name="plate")
    >>> p.center_of_mass.tolist()
    [1.0, 0.5]
    >>> p.hull.shape
    (4, 2)
    """

    name: str
    vertices: NDArray[np.float64]
    center_of_mass: NDArray[np.float64]
    units: str = "mm"
    com_given: bool = False
    hull: NDArray[np.float64] = field(default=None, repr=False, compare=False)  # type: ignore[assignment,arg-type]
    #: the exact default centre of mass (the input polygon's centroid)
    exact_com: tuple[Fraction, Fraction] | None = field(default=None, repr=False,
                                                        compare=False)
    #: the input polygon (before cleaning), where close calls of Mason's rule
    #: are decided (:attr:`exact_source`); ``None`` for a derived part
    source_vertices: NDArray[np.float64] | None = field(default=None, repr=False,
                                                        compare=False)

    def __post_init__(self) -> None:
        if self.hull is None:
            object.__setattr__(self, "hull", _readonly(convex_hull(self.vertices)))

    # ------------------------------------------------------------------ build
    @classmethod
    def from_vertices(
        cls,
        vertices: ArrayLike,
        *,
        name: str = "part",
        units: str = "mm",
        center_of_mass: ArrayLike | None = None,
        tol: Tolerance = DEFAULT_TOLERANCE,
    ) -> Part:
        """Validate a polygon and make a :class:`Part`.

        Raises
        ------
        InvalidPart
            Fewer than 3 vertices, non-finite coordinates, zero area,
            self-intersection, or a given centre of mass outside the part.

        Examples
        --------
        >>> Part.from_vertices([[0, 0], [1, 1], [1, 0], [0, 1]])
        Traceback (most recent call last):
        ...
        partfeeder.errors.InvalidPart: part 'part' is self-intersecting near (0.5, 0.5)
        """
        try:
            v = np.asarray(vertices, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InvalidPart(f"part {name!r}: vertices are not a list of [x, y] numbers") from exc
        if v.ndim != 2 or v.shape[1] != 2:
            raise InvalidPart(f"part {name!r}: vertices must be a list of [x, y] pairs")
        # the tests below on Python floats (the same values as numpy's
        # reductions: min, max and their differences are exact choices)
        xs: list[float] = v[:, 0].tolist()
        ys: list[float] = v[:, 1].tolist()
        isfinite = math.isfinite
        if not (all(map(isfinite, xs)) and all(map(isfinite, ys))):
            raise InvalidPart(f"part {name!r} has a NaN or infinite coordinate")
        if len(v) < 3:
            raise InvalidPart(f"part {name!r} has {len(v)} vertices; a polygon needs at least 3")
        from partfeeder.limits import LIMITS

        LIMITS.check_count("part", name, "vertices", len(v), LIMITS.polygon_vertices)
        x_lo, x_hi, y_lo, y_hi = min(xs), max(xs), min(ys), max(ys)
        big = max(-x_lo, x_hi, -y_lo, y_hi)
        if big > LIMITS.coordinate:
            raise InvalidPart(
                f"part {name!r}: coordinate {big:.3g} is too large (limit {LIMITS.coordinate:.0e})"
            )
        scale = max(x_hi - x_lo, y_hi - y_lo)
        if scale == 0.0:
            raise InvalidPart(f"part {name!r} has zero area (all vertices coincide)")
        if scale < LIMITS.min_size:
            raise InvalidPart(
                f"part {name!r} is {scale:.3g} units across; parts smaller than "
                f"{LIMITS.min_size:.0e} units cannot be computed with (underflow): rescale it"
            )
        # centred, normalised coordinates: every test below is relative to the
        # part's own size, never to its position
        ref = np.array([0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi)])
        w = (v - ref) / scale
        keep = _clean_indices(w, tol.length)
        if len(keep) < 3:
            raise InvalidPart(f"part {name!r} has zero area (all vertices are collinear)")
        wc = w[keep]
        import shapely

        poly = shapely.Polygon(wc)
        if not poly.is_valid:
            reason = shapely.is_valid_reason(poly)
            where = ""
            if "[" in reason:
                coords = reason[reason.index("[") + 1 : reason.index("]")].split()
                try:
                    px = float(coords[0]) * scale + ref[0]
                    py = float(coords[1]) * scale + ref[1]
                    where = f" near ({px:.6g}, {py:.6g})"
                except (ValueError, IndexError):
                    where = ""
            if len(keep) < len(w) and shapely.Polygon(w).is_valid:
                raise InvalidPart(
                    f"part {name!r} has features thinner than the length tolerance "
                    f"({tol.length:g} x its size){where}: removing its duplicate and collinear "
                    "vertices would make it self-intersecting"
                )
            raise InvalidPart(f"part {name!r} is self-intersecting{where}")
        area = _signed_area(wc)
        if abs(area) <= tol.length:
            raise InvalidPart(f"part {name!r} has zero area")
        if area < 0:
            keep = keep[::-1].copy()
            wc = w[keep]
            poly = shapely.Polygon(wc)
        v_in = v
        v = v[keep]
        exact: tuple[Fraction, Fraction] | None = None
        if center_of_mass is None:
            # the centroid of the INPUT polygon, exactly; the cleaned part
            # keeps it (removing nearly collinear vertices must not move it),
            # and center_of_mass is its correctly rounded float
            exact = exact_centroid(v_in)
            c = np.array([float(exact[0]), float(exact[1])], dtype=np.float64)
            given = False
        else:
            try:
                c = np.asarray(center_of_mass, dtype=np.float64).reshape(2)
            except (TypeError, ValueError) as exc:
                raise InvalidPart(f"part {name!r}: center_of_mass must be [x, y]") from exc
            if not np.all(np.isfinite(c)):
                raise InvalidPart(f"part {name!r} has a NaN or infinite center_of_mass")
            pt = shapely.Point((c - ref) / scale)
            if not poly.contains(pt) or poly.exterior.distance(pt) <= tol.length:
                raise InvalidPart(
                    f"part {name!r}: center_of_mass ({c[0]:.6g}, {c[1]:.6g}) is not inside the "
                    f"part (farther than {tol.length:g} x its size from the boundary)"
                )
            given = True
        return cls(
            name=name,
            vertices=_readonly(v),
            center_of_mass=_readonly(c),
            units=units,
            com_given=given,
            exact_com=exact,
            source_vertices=_readonly(v_in),
        )

    # ------------------------------------------------------------- properties
    @functools.cached_property
    def exact_center_of_mass(self) -> tuple[Fraction, Fraction]:
        """The centre of mass as exact rationals: the given one's floats, or
        the exact area centroid of the *input* polygon (before cleaning; the
        float :attr:`center_of_mass` is its correctly rounded value; a part
        made by :meth:`transformed` uses its own polygon's centroid).  Decisions that rounding
        could flip (is the centre of mass exactly above a vertex?) use this,
        :func:`partfeeder.mechanics.push.edge_feet`."""
        if self.com_given:
            return Fraction(float(self.center_of_mass[0])), Fraction(float(self.center_of_mass[1]))
        if self.exact_com is not None:
            return self.exact_com
        pts = [(Fraction(float(x)), Fraction(float(y))) for x, y in np.asarray(self.vertices)]
        x0, y0 = pts[0]
        a = cx = cy = Fraction(0)
        for i in range(len(pts)):
            (xa, ya), (xb, yb) = pts[i], pts[(i + 1) % len(pts)]
            xa, ya, xb, yb = xa - x0, ya - y0, xb - x0, yb - y0
            cr = xa * yb - xb * ya
            a += cr
            cx += (xa + xb) * cr
            cy += (ya + yb) * cr
        return x0 + cx / (3 * a), y0 + cy / (3 * a)

    @functools.cached_property
    def hull_to_com(self) -> NDArray[np.float64]:
        """``center_of_mass - hull`` per hull vertex, accurate to about one
        ulp of the *difference*: the float centre of mass is rounded to the
        grid of the coordinates (``1e-8`` of the size for a part ``1e8`` sizes
        from the origin), so its residual from :attr:`exact_center_of_mass`
        is added after the subtraction.  The directions from hull vertices to
        the centre of mass (the maxima of the radius function, spec 2.2.1:
        every basin boundary) are computed from this, wherever the part is."""
        c = np.asarray(self.center_of_mass)
        rel = c - np.asarray(self.hull)
        if self.exact_com is not None:
            ex = self.exact_com
            rx, ry = _residual(ex[0], float(c[0])), _residual(ex[1], float(c[1]))
            if rx or ry:
                rel = rel + np.array([rx, ry])
        return _readonly(rel)

    @functools.cached_property
    def exact_source(self) -> tuple[list[tuple[int, int]], tuple[int, int], int] | None:
        """The input polygon's strict convex hull (counter-clockwise) and the
        exact centre of mass in one integer frame: ``(hull, com, m)``, every
        coordinate ``x`` as the integer ``x * m`` (a float of the input or of
        the hull is exact there); ``None`` for a part not read by
        :meth:`from_vertices`.  No tolerance: this is the part in the file,
        where :func:`partfeeder.mechanics.push.edge_feet` decides what
        cleaning could have decided otherwise."""
        if self.source_vertices is None:
            return None
        cx, cy = self.exact_center_of_mass
        ratios = [float(x).as_integer_ratio()
                  for x in np.asarray(self.source_vertices).ravel().tolist()]
        K = max(q.bit_length() - 1 for _, q in ratios)
        # 2**K times a multiple of both denominators of the centre of mass
        Q = math.lcm(cx.denominator, cy.denominator)
        m = (Q // math.gcd(Q, 1 << K)) << K
        flat = [p * (m // q) for p, q in ratios]
        pts = sorted(set(zip(flat[0::2], flat[1::2], strict=True)))

        def left(o: tuple[int, int], a: tuple[int, int], b: tuple[int, int]) -> bool:
            return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]) > 0

        hull = monotone_chain(pts, left) if len(pts) >= 3 else pts
        com = (int(cx * m), int(cy * m))
        return hull, com, m

    @property
    def n(self) -> int:
        """Number of (cleaned) polygon vertices."""
        return int(len(self.vertices))

    @property
    def area(self) -> float:
        """Polygon area."""
        return _signed_area(np.asarray(self.vertices))

    @property
    def is_convex(self) -> bool:
        """Whether the polygon equals its convex hull."""
        return len(self.hull) == len(self.vertices) and abs(
            _signed_area(np.asarray(self.hull)) - self.area
        ) <= DEFAULT_TOLERANCE.length * len(self.vertices) * self.area

    @property
    def scale(self) -> float:
        """The largest distance from the centre of mass to a vertex."""
        return float(np.max(np.hypot(*(np.asarray(self.hull) - self.center_of_mass).T)))

    def transformed(self, angle: float = 0.0, offset: ArrayLike = (0.0, 0.0)) -> Part:
        """The same part rotated by ``angle`` (ccw, about the origin) and then
        translated by ``offset``; the centre of mass moves with it."""
        c, s = math.cos(angle), math.sin(angle)
        R = np.array([[c, -s], [s, c]])
        off = np.asarray(offset, dtype=np.float64)
        v = np.asarray(self.vertices) @ R.T + off
        com = R @ np.asarray(self.center_of_mass) + off
        return Part(
            name=self.name,
            vertices=_readonly(v),
            center_of_mass=_readonly(com),
            units=self.units,
            com_given=self.com_given,
        )

    def to_dict(self) -> dict[str, object]:
        """The ``part`` object of the ``--json`` output (docs/formats.md)."""
        return {
            "name": self.name,
            "units": self.units,
            # tolist: the same Python floats as float() of each element
            "center_of_mass": np.asarray(self.center_of_mass, dtype=np.float64).tolist(),
            "hull": np.asarray(self.hull, dtype=np.float64).reshape(-1, 2).tolist(),
            "vertices": np.asarray(self.vertices, dtype=np.float64).reshape(-1, 2).tolist(),
        }
