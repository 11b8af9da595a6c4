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

import functools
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
        # every float is p / 2**k: integers over the largest 2**k (the same
        # exact hull as in Fractions, an order of magnitude faster)
        ratios = [(float(x).as_integer_ratio(), float(y).as_integer_ratio())
                  for x, y in vertices]
        K = max(q for r in ratios for _, q in r)
        ints = [(px * (K // qx), py * (K // qy)) for (px, qx), (py, qy) in ratios]
        hull = [(Q(x, K), Q(y, K)) for x, y in exact_hull(ints)]  # type: ignore[arg-type]
        if center_of_mass is None:
            cx, cy = exact_centroid(ints)  # type: ignore[arg-type]
            com = (cx / K, cy / K)
        else:
            com = (Q(float(center_of_mass[0])), Q(float(center_of_mass[1])))
        return cls(tuple(hull), com)

    # ------------------------------------------------------------ mechanics
    # The rationals share one denominator: in integers scaled by it every
    # test below is the same exact comparison, an order of magnitude faster
    # than in Fractions.
    @functools.cached_property
    def _ints(self) -> tuple[list[tuple[int, int]], tuple[int, int], list[int]]:
        """Hull and centre of mass scaled by their common denominator, and
        per edge where the centre of mass projects: ``-1`` onto or before
        its first vertex, ``+1`` onto or past its second, ``0`` strictly
        inside (Mason's rule)."""
        qs = [q for p in self.hull for q in p] + list(self.com)
        D = 1
        for q in qs:
            D = D * q.denominator // math.gcd(D, q.denominator)
        H = [(int(x * D), int(y * D)) for x, y in self.hull]
        C = (int(self.com[0] * D), int(self.com[1] * D))
        n = len(H)
        side = []
        for e in range(n):
            (ax, ay), (bx, by) = H[e], H[(e + 1) % n]
            dx, dy = bx - ax, by - ay
            num = (C[0] - ax) * dx + (C[1] - ay) * dy
            side.append(-1 if num <= 0 else (1 if num >= dx * dx + dy * dy else 0))
        return H, C, side

    def normal(self, e: int) -> Vec:
        """Inward normal (contact direction, not unit) of hull edge ``e``."""
        a, b = self.hull[e], self.hull[(e + 1) % len(self.hull)]
        return (a[1] - b[1], b[0] - a[0])

    def _normal_int(self, e: int) -> tuple[int, int]:
        H = self._ints[0]
        (ax, ay), (bx, by) = H[e], H[(e + 1) % len(H)]
        return (ay - by, bx - ax)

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
        side = self._ints[2]
        out = []
        for e in range(n):
            if side[e] != 0:
                continue
            if min_basin > 0:
                a, b = self.hull[e], self.hull[(e + 1) % n]
                ax, ay = float(a[0] - self.com[0]), float(a[1] - self.com[1])
                bx, by = float(b[0] - self.com[0]), float(b[1] - self.com[1])
                if abs(math.atan2(ax * by - ay * bx, ax * bx + ay * by)) <= min_basin:
                    continue
            out.append(e)
        return out

    def push(self, u: Vec | tuple[int, int]) -> int | None:
        """The resting edge after a push with contact direction ``u`` (exact
        rationals or integers; ``None`` on an exact equilibrium boundary,
        which never decides)."""
        H, C, side = self._ints
        n = len(H)
        if isinstance(u[0], Fraction) or isinstance(u[1], Fraction):
            den = math.lcm(Fraction(u[0]).denominator, Fraction(u[1]).denominator)
            u = (int(u[0] * den), int(u[1] * den))
        from partfeeder.mechanics.source import first_contact_edge

        e = first_contact_edge(H, C, (int(u[0]), int(u[1])))
        if e is None:
            return None
        for _ in range(n + 1):
            if side[e] == 0:
                return e
            # the centre of mass exactly above a vertex is a meta-stable
            # equilibrium (spec 2.2.3): the part rolls on
            e = (e - 1) % n if side[e] < 0 else (e + 1) % n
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
                # the rotation by the rounded cos and sin, as integers over
                # one power of two
                (pc, qc), (ps, qs) = (math.cos(a + perturb).as_integer_ratio(),
                                      math.sin(a + perturb).as_integer_ratio())
                K = max(qc, qs)
                ci, si = pc * (K // qc), ps * (K // qs)
                nx, ny = self._normal_int(e)
                e = self.push((ci * nx - si * ny, si * nx + ci * ny))
                if e is None:
                    break
            finals.append(e)
        angles = tuple(self.edge_angle(e) for e in finals if e is not None)
        ok = all(e is not None for e in finals) and all(
            abs(math.remainder(a - final, period)) <= atol for a in angles)
        return ExactJudgement(ok, tuple(finals), angles)
