"""Planar polygonal parts (spec 2.2.1).

A :class:`Part` is an immutable, validated simple polygon with a centre of
mass.  Validation happens once, in :meth:`Part.from_vertices`; everything
downstream trusts the type.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.errors import InvalidPart
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["Part", "convex_hull", "clean_polygon"]


def _readonly(a: NDArray[np.float64]) -> NDArray[np.float64]:
    a = np.ascontiguousarray(a, dtype=np.float64)
    a.setflags(write=False)
    return a


def _signed_area(v: NDArray[np.float64]) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def clean_polygon(vertices: NDArray[np.float64], eps: float) -> NDArray[np.float64]:
    """Remove duplicate and collinear vertices of a closed polygon.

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
    """
    v = [tuple(p) for p in vertices]
    changed = True
    while changed and len(v) >= 3:
        changed = False
        out: list[tuple[float, float]] = []
        for p in v:
            if out and math.dist(out[-1], p) <= eps:
                changed = True
                continue
            out.append(p)
        if len(out) > 1 and math.dist(out[0], out[-1]) <= eps:
            out.pop()
            changed = True
        v = out
        n = len(v)
        if n < 3:
            break
        keep = []
        for i in range(n):
            a, b, c = np.array(v[i - 1]), np.array(v[i]), np.array(v[(i + 1) % n])
            ac = c - a
            L = float(np.hypot(*ac))
            cross = float(ac[0] * (b - a)[1] - ac[1] * (b - a)[0])
            # distance of b from line ac, and b lies between a and c
            t = float(np.dot(b - a, ac)) / (L * L) if L > 0 else 0.0
            if L > 0 and abs(cross) / L <= eps and 0.0 <= t <= 1.0:
                changed = True
                continue
            keep.append(v[i])
        v = keep
    return np.array(v, dtype=np.float64).reshape(-1, 2)


def convex_hull(points: ArrayLike, tol: Tolerance = DEFAULT_TOLERANCE) -> NDArray[np.float64]:
    """Convex hull of planar points, counter-clockwise, strictly convex.

    Collinear points on the hull boundary are dropped (Andrew's monotone chain
    with a relative tolerance).

    Examples
    --------
    >>> convex_hull([[0, 0], [1, 0], [2, 0], [1, 1], [0.5, 0.2]]).tolist()
    [[0.0, 0.0], [2.0, 0.0], [1.0, 1.0]]
    """
    p = np.unique(np.asarray(points, dtype=np.float64).reshape(-1, 2), axis=0)
    if len(p) < 3:
        return p
    scale = float(np.max(np.ptp(p, axis=0))) or 1.0
    eps = tol.length * scale

    Pt = tuple[float, float]

    def turns_left(o: Pt, a: Pt, b: Pt) -> bool:
        # a is kept when it lies more than eps (a length) left of the line o->b;
        # an area-based threshold would drop vertices of fine polygons (n ~ 10^4)
        cr = (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
        return cr > eps * math.hypot(b[0] - o[0], b[1] - o[1])

    # Python floats: the same IEEE arithmetic as numpy scalars, 10x faster
    pts: list[Pt] = [(float(x), float(y)) for x, y in p.tolist()]
    lower: list[Pt] = []
    for q in pts:
        while len(lower) >= 2 and not turns_left(lower[-2], lower[-1], q):
            lower.pop()
        lower.append(q)
    upper: list[Pt] = []
    for q in pts[::-1]:
        while len(upper) >= 2 and not turns_left(upper[-2], upper[-1], q):
            upper.pop()
        upper.append(q)
    return np.array(lower[:-1] + upper[:-1], dtype=np.float64)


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
        The area centroid of the polygon unless the part file gave one.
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
    hull: NDArray[np.float64] = field(default=None, repr=False, compare=False)  # type: ignore[assignment]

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
        if not np.all(np.isfinite(v)):
            raise InvalidPart(f"part {name!r} has a NaN or infinite coordinate")
        big = float(np.max(np.abs(v))) if v.size else 0.0
        if not math.isfinite(6.0 * len(v) * big * big * big):  # the planners' products
            raise InvalidPart(f"part {name!r}: coordinate {big:.3g} is too large (overflow)")
        if len(v) < 3:
            raise InvalidPart(f"part {name!r} has {len(v)} vertices; a polygon needs at least 3")
        if len(v) > 3 and np.allclose(v[0], v[-1]):
            v = v[:-1]
        scale = float(np.max(np.ptp(v, axis=0)))
        if scale == 0.0:
            raise InvalidPart(f"part {name!r} has zero area (all vertices coincide)")
        v = clean_polygon(v, tol.length * scale)
        if len(v) < 3:
            raise InvalidPart(f"part {name!r} has zero area (all vertices are collinear)")
        import shapely

        poly = shapely.Polygon(v)
        if not poly.is_valid:
            reason = shapely.is_valid_reason(poly)
            where = ""
            if "[" in reason:
                coords = reason[reason.index("[") + 1 : reason.index("]")].split()
                try:
                    where = f" near ({float(coords[0]):.6g}, {float(coords[1]):.6g})"
                except (ValueError, IndexError):
                    where = ""
            raise InvalidPart(f"part {name!r} is self-intersecting{where}")
        area = _signed_area(v)
        if abs(area) <= tol.length * scale * scale:
            raise InvalidPart(f"part {name!r} has zero area")
        if area < 0:
            v = v[::-1].copy()
            area = -area
        if center_of_mass is None:
            c = np.array(poly.centroid.coords[0], dtype=np.float64)
            given = False
        else:
            try:
                c = np.asarray(center_of_mass, dtype=np.float64).reshape(2)
            except (TypeError, ValueError) as exc:
                raise InvalidPart(f"part {name!r}: center_of_mass must be [x, y]") from exc
            if not np.all(np.isfinite(c)):
                raise InvalidPart(f"part {name!r} has a NaN or infinite center_of_mass")
            pt = shapely.Point(c)
            if not poly.contains(pt) or poly.exterior.distance(pt) <= tol.length * scale:
                raise InvalidPart(
                    f"part {name!r}: center_of_mass ({c[0]:.6g}, {c[1]:.6g}) is not inside the part"
                )
            given = True
        return cls(
            name=name,
            vertices=_readonly(v),
            center_of_mass=_readonly(c),
            units=units,
            com_given=given,
        )

    # ------------------------------------------------------------- properties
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
        """The ``part`` object of the ``--json`` output (CONVENTIONS)."""
        return {
            "name": self.name,
            "units": self.units,
            "center_of_mass": [float(x) for x in self.center_of_mass],
            "hull": [[float(x), float(y)] for x, y in self.hull],
            "vertices": [[float(x), float(y)] for x, y in self.vertices],
        }
