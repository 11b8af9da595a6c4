"""Push plans judged in exact rational arithmetic on the input polygon.

An independent check of the whole pipeline (reading, cleaning, hull, push
function, planner): the part is the polygon of the *input file*, every float
coordinate taken as the exact rational it denotes (:class:`fractions.Fraction`),
with no tolerance anywhere.  A push with contact direction ``u`` (a rational
vector) touches the hull vertex extreme against ``u``; the part turns away
from that vertex's maximum of the radius function until an edge lies flush,
and rolls on until the centre of mass projects strictly inside an edge
(Mason's rule, spec 2.1.2 and 2.2.1).  A reorientation ``alpha`` of a plan is
applied as the rational rotation ``(cos alpha, sin alpha)`` of the rounded
floats, which is ``alpha`` to within ``1e-16`` rad.

Examples
--------
>>> from partfeeder.simulation.exact import ExactPart
>>> sq = ExactPart.of([[0, 0], [1, 0], [1, 1], [0, 1]])
>>> sq.stable_edges()
[0, 1, 2, 3]
>>> sq.judge_plan([], period=1.5707963267948966, final=0.0).ok
True
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

from partfeeder.tolerance import DEFAULT_TOLERANCE, ORIENTATION

__all__ = ["ExactPart", "ExactJudgement"]

Q = Fraction
Vec = tuple[Fraction, Fraction]


def _sub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1])


def _cross(a: Vec, b: Vec) -> Fraction:
    return a[0] * b[1] - a[1] * b[0]


def _dot(a: Vec, b: Vec) -> Fraction:
    return a[0] * b[0] + a[1] * b[1]


def exact_hull(points: Sequence[Vec]) -> list[Vec]:
    """Strictly convex hull, counter-clockwise (Andrew's monotone chain, exact)."""
    p = sorted(set(points))
    if len(p) < 3:
        return p
    lower: list[Vec] = []
    for q in p:
        while len(lower) >= 2 and _cross(_sub(lower[-1], lower[-2]), _sub(q, lower[-2])) <= 0:
            lower.pop()
        lower.append(q)
    upper: list[Vec] = []
    for q in reversed(p):
        while len(upper) >= 2 and _cross(_sub(upper[-1], upper[-2]), _sub(q, upper[-2])) <= 0:
            upper.pop()
        upper.append(q)
    return lower[:-1] + upper[:-1]


def exact_centroid(poly: Sequence[Vec]) -> Vec:
    """Area centroid of a simple polygon (exact shoelace)."""
    a = cx = cy = Q(0)
    n = len(poly)
    for i in range(n):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % n]
        cr = x0 * y1 - x1 * y0
        a += cr
        cx += (x0 + x1) * cr
        cy += (y0 + y1) * cr
    return (cx / (3 * a), cy / (3 * a))


@dataclass(frozen=True)
class ExactJudgement:
    """The outcome of a plan from every stable edge of the exact part."""

    ok: bool
    finals: tuple[int | None, ...]
    angles: tuple[float, ...]


@dataclass(frozen=True)
class ExactPart:
    """The exact hull and centre of mass of an input polygon."""

    hull: tuple[Vec, ...]
    com: Vec

    @classmethod
    def of(cls, vertices: Sequence[Sequence[float]],
           center_of_mass: Sequence[float] | None = None) -> ExactPart:
        """From the input file's vertices (and centre of mass, else the exact
        area centroid of the input polygon)."""
        pts = [(Q(float(x)), Q(float(y))) for x, y in vertices]
        com = (exact_centroid(pts) if center_of_mass is None
               else (Q(float(center_of_mass[0])), Q(float(center_of_mass[1]))))
        return cls(tuple(exact_hull(pts)), com)

    # ------------------------------------------------------------ mechanics
    def normal(self, e: int) -> Vec:
        """Inward normal (contact direction, not unit) of hull edge ``e``."""
        a, b = self.hull[e], self.hull[(e + 1) % len(self.hull)]
        return (a[1] - b[1], b[0] - a[0])

    def edge_angle(self, e: int) -> float:
        """Contact direction of edge ``e`` in ``[0, 2*pi)``."""
        nx, ny = self.normal(e)
        return math.atan2(float(ny), float(nx)) % (2 * math.pi)

    def _foot(self, e: int) -> Fraction:
        a, b = self.hull[e], self.hull[(e + 1) % len(self.hull)]
        d = _sub(b, a)
        return _dot(_sub(self.com, a), d) / _dot(d, d)

    def stable_edges(self, min_basin: float = 0.0) -> list[int]:
        """Edges onto which the centre of mass projects strictly inside, and
        whose basin (the angle the edge subtends at the centre of mass: the
        contact directions from which a push ends on it) is wider than
        ``min_basin`` radians."""
        n = len(self.hull)
        out = []
        for e in range(n):
            if not 0 < self._foot(e) < 1:
                continue
            if min_basin > 0:
                a, b = self.hull[e], self.hull[(e + 1) % n]
                ax, ay = float(a[0] - self.com[0]), float(a[1] - self.com[1])
                bx, by = float(b[0] - self.com[0]), float(b[1] - self.com[1])
                if abs(math.atan2(ax * by - ay * bx, ax * bx + ay * by)) <= min_basin:
                    continue
            out.append(e)
        return out

    def push(self, u: Vec) -> int | None:
        """The resting edge after a push with contact direction ``u``
        (``None`` on an exact equilibrium boundary, which never decides)."""
        h = self.hull
        n = len(h)
        dots = [_dot(p, u) for p in h]
        lo = min(dots)
        ks = [k for k in range(n) if dots[k] == lo]
        if len(ks) == 2:  # an edge flush
            k0, k1 = ks
            e = k0 if (k0 + 1) % n == k1 else k1
        else:
            k = ks[0]
            cr = _cross(_sub(self.com, h[k]), u)
            if cr == 0:
                return None
            e = k if cr > 0 else (k - 1) % n
        for _ in range(n + 1):
            t = self._foot(e)
            if 0 < t < 1:
                return e
            # t == 0 or 1: the centre of mass exactly above a vertex, a
            # meta-stable equilibrium (spec 2.2.3): the part rolls on
            e = (e - 1) % n if t <= 0 else (e + 1) % n
        return None  # pragma: no cover

    def judge_plan(self, reorientations: Sequence[float], period: float, final: float,
                   perturb: float = 0.0, atol: float = ORIENTATION,
                   min_basin: float = 2 * DEFAULT_TOLERANCE.margin) -> ExactJudgement:
        """Run a push plan from every stable edge (every state possible after
        the first push) with each reorientation shifted by ``perturb``; ``ok``
        when every run ends in contact direction ``final`` modulo ``period``.

        Edges whose basin is narrower than ``min_basin`` (default twice the
        planning margin, the resolution of every feeder; such a basin lies
        entirely within a margin of its unstable equilibria) are not starting
        states; runs still end on them if an action lands there."""
        finals: list[int | None] = []
        for e0 in self.stable_edges(min_basin):
            e: int | None = e0
            for a in reorientations:
                assert e is not None
                c, s = math.cos(a + perturb), math.sin(a + perturb)
                nx, ny = self.normal(e)
                cq, sq = Q(c), Q(s)
                e = self.push((cq * nx - sq * ny, sq * nx + cq * ny))
                if e is None:
                    break
            finals.append(e)
        angles = tuple(self.edge_angle(e) for e in finals if e is not None)
        ok = all(e is not None for e in finals) and all(
            abs(math.remainder(a - final, period)) <= atol for a in angles)
        return ExactJudgement(ok, tuple(finals), angles)
