"""Geometric model of a vibratory-bowl track with traps (spec 6.1).

Track frame (docs/formats.md, "Vibratory-bowl track"): the railing is the x axis,
the track surface is the strip ``0 <= y <= track_width`` and parts move in +x
over stationary traps.  A part in stable orientation ``sigma`` rests against
the railing with the hull edge of that orientation on ``y = 0`` (its contact
direction maps to +y).  A *placement* of the part is the x coordinate of its
centre of mass.

The part at placement ``q`` is supported by ``S(q) = P(q) - int(T)`` (spec
6.1); it is *safe* when its centre of mass lies in the convex hull of
``S(q)`` (Lemma 6.2), *fed* when safe at every placement and *rejected*
otherwise (Definition 6.5).  A critical placement (centre of mass on the
hull's boundary) is safe.

The model assumes the track is at least as wide as the part is tall in every
stable orientation (nothing overhangs the inner edge of the track); the
constructors check this.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.angles import TWO_PI
from partfeeder.arrays import readonly
from partfeeder.errors import InvalidInput
from partfeeder.geometry.part import Part, clean_polygon
from partfeeder.mechanics.placements import PlacedPart, stable_placements
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "PlacedPart",
    "Trap",
    "stable_placements",
    "default_track_width",
    "hull_contains_origin",
    "TRACK_WIDTH_FACTOR",
    "MODEL",
]

#: the idealised model every trap design is verified in
MODEL = ("bowl-feeder track (spec 6.1): part against the railing in a stable orientation, "
         "safe iff its centre of mass is in the convex hull of its supported area (Lemma 6.2), "
         "fed iff safe at every placement (Definition 6.5)")

#: cut-outs touching the railing or the inner edge are extended across it by this
#: fraction of the track width (see :meth:`Trap.from_polygons`)
RIM_PAD = 0.05

#: default track width = this factor times the tallest stable orientation of the part
TRACK_WIDTH_FACTOR = 1.25



def default_track_width(part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> float:
    """Default track width: ``TRACK_WIDTH_FACTOR`` (1.25) times the tallest
    stable orientation of the part, so no orientation overhangs the track."""
    pl, _ = stable_placements(part, tol)
    return TRACK_WIDTH_FACTOR * max(p.height for p in pl)


def hull_contains_origin(points: NDArray[np.float64], scale: float,
                         tol: Tolerance = DEFAULT_TOLERANCE) -> bool:
    """Whether the origin lies in the convex hull of ``points`` (boundary counts).

    Lemma 6.3 / 6.4: the origin is outside iff the directions of the points,
    seen from the origin, leave an angular gap larger than pi.  A point within
    ``tol.length * scale`` of the origin, or a gap exceeding pi by at most
    ``tol.angle``, counts as inside (critical placements are safe).

    Examples
    --------
    >>> hull_contains_origin(np.array([[1.0, 0], [-1, 0]]), 1.0)
    True
    >>> hull_contains_origin(np.array([[1.0, 1], [-1, 1]]), 1.0)
    False
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(p) == 0:
        return False
    r = np.hypot(p[:, 0], p[:, 1])
    if np.any(r <= tol.length * scale):
        return True
    a = np.sort(np.arctan2(p[:, 1], p[:, 0]))
    gaps = np.diff(np.concatenate([a, [a[0] + TWO_PI]]))
    return bool(np.max(gaps) <= math.pi + tol.angle)


@dataclass(frozen=True)
class Trap:
    """A trap: polygon(s) removed from the track surface (spec 6.1).

    Attributes
    ----------
    polygons : tuple of (m, 2) read-only arrays
        Disjoint simple polygons (counter-clockwise) in track coordinates,
        at one fixed position; the part passes over every translate along x.
    kind : str
        ``balcony``, ``reverse-balcony``, ``balcony-pair``, ``gap``, ``canyon``,
        ``slot`` or ``polygon``.
    parameters : dict
        The JSON ``parameters`` (docs/formats.md).
    track_width : float

    Examples
    --------
    >>> t = Trap.from_polygons([[[0, 0], [1, 0], [1, 1], [0, 1]]], track_width=2.0)
    >>> t.m, t.is_convex
    (4, True)
    """

    polygons: tuple[NDArray[np.float64], ...]
    kind: str = "polygon"
    parameters: dict[str, Any] = field(default_factory=dict)
    track_width: float = math.inf

    @classmethod
    def from_polygons(cls, polygons: Any, *, kind: str = "polygon",
                      parameters: dict[str, Any] | None = None,
                      track_width: float = math.inf,
                      tol: Tolerance = DEFAULT_TOLERANCE) -> Trap:
        """Validate trap polygons (simple, non-degenerate, pairwise disjoint
        interiors; touching polygons are merged).

        Raises
        ------
        InvalidInput
            Non-finite or malformed coordinates, fewer than 3 vertices, zero
            area, self-intersection, or a union with holes.
        """
        import shapely

        if isinstance(polygons, str | bytes):
            raise InvalidInput("a trap needs at least one polygon (lists of [x, y] pairs)")
        try:
            polys = [np.asarray(p, dtype=np.float64) for p in polygons]
        except (TypeError, ValueError) as exc:
            raise InvalidInput("trap polygons must be lists of [x, y] pairs") from exc
        if isinstance(polygons, str | bytes) or not polys:
            raise InvalidInput("a trap needs at least one polygon (lists of [x, y] pairs)")
        geoms = []
        for p in polys:
            if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3:
                raise InvalidInput("each trap polygon needs at least 3 [x, y] vertices")
            if not np.all(np.isfinite(p)):
                raise InvalidInput("a trap polygon has a NaN or infinite coordinate")
            x, y = p[:, 0], p[:, 1]
            area = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)))
            if area <= tol.length * float(np.max(np.ptp(p, axis=0))) ** 2:
                raise InvalidInput("a trap polygon has zero area")
            g = shapely.Polygon(p)
            if not g.is_valid:
                raise InvalidInput("a trap polygon is self-intersecting")
            geoms.append(g)
        if math.isfinite(track_width):
            # a cut-out reaching the railing (or the inner track edge) removes the
            # track up to and including that edge: extend it across the edge so that
            # part points on y = 0 (or y = W) over the cut-out are not supported.
            pad = RIM_PAD * track_width
            eps = tol.length * max(1.0, track_width)
            fixed = []
            for p in polys:
                p = p.copy()
                p[np.abs(p[:, 1]) <= eps, 1] = -pad
                p[np.abs(p[:, 1] - track_width) <= eps, 1] = track_width + pad
                fixed.append(shapely.Polygon(p))
            geoms = fixed
        u = shapely.union_all(geoms)
        parts = list(getattr(u, "geoms", [u]))
        out = []
        for g in parts:
            if len(g.interiors):
                raise InvalidInput("the trap polygons enclose a hole (an island of track)")
            v = np.asarray(g.exterior.coords)[:-1]
            scale = float(np.max(np.ptp(v, axis=0)))
            v = clean_polygon(v, tol.length * scale)
            x, y = v[:, 0], v[:, 1]
            if float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)) < 0:
                v = v[::-1].copy()
            out.append(readonly(v))
        return cls(tuple(out), kind, dict(parameters or {}), float(track_width))

    @property
    def m(self) -> int:
        """Total number of trap vertices."""
        return int(sum(len(p) for p in self.polygons))

    @property
    def is_convex(self) -> bool:
        """Whether the trap is a single convex polygon."""
        if len(self.polygons) != 1:
            return False
        v = self.polygons[0]
        d = np.roll(v, -1, axis=0) - v
        cr = d[:, 0] * np.roll(d[:, 1], -1) - d[:, 1] * np.roll(d[:, 0], -1)
        return bool(np.all(cr >= 0))

    def shapely(self) -> Any:
        """The trap as a shapely (Multi)Polygon."""
        import shapely

        return shapely.union_all([shapely.Polygon(p) for p in self.polygons])

    def translated(self, dx: float = 0.0, dy: float = 0.0) -> Trap:
        """The same trap shifted by ``(dx, dy)``."""
        off = np.array([dx, dy])
        return Trap(tuple(readonly(np.asarray(p) + off) for p in self.polygons), self.kind,
                    dict(self.parameters), self.track_width)

    def to_dict(self) -> dict[str, Any]:
        """Vertices of the cut-out, per polygon, in track coordinates."""
        return {"polygons": [[[float(x), float(y)] for x, y in p] for p in self.polygons]}


def check_track_width(placements: list[PlacedPart], track_width: float) -> None:
    """Raise :class:`InvalidInput` unless every orientation fits on the track."""
    if not (math.isfinite(track_width) and track_width > 0):
        raise InvalidInput(f"track width must be a positive number, got {track_width!r}")
    for p in placements:
        if p.height > track_width * (1 + DEFAULT_TOLERANCE.length):
            raise InvalidInput(
                f"track width {track_width:.6g} is narrower than the part in orientation "
                f"{math.degrees(p.orientation):.2f}° (height {p.height:.6g}); the model needs "
                "every stable orientation to fit on the track")
