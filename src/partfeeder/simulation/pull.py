"""Exact simulation of the inside-out pulling finger (spec 4.1, model in ``docs/pull.md``).

Independent of :mod:`partfeeder.mechanics.pull` and of the planner's tables:
it follows one finger from a continuous configuration, step by step, with its
own ray casting and its own walk along the rim.

* The finger moves in a straight line through the interior until it meets the
  rim (a ray cast against every edge).
* The contact then slides along the rim in the direction in which the
  distance to the centre of mass ``c`` grows (friction concentrated at ``c``,
  frictionless finger) and stops at a vertex where it cannot grow further.
* There the part turns until ``c`` trails the finger.  If the finger, now
  pulling away from ``c``, is not pressed against the rim (the ray from ``c``
  through the vertex enters the part), it moves on along that ray.

A pull plan (docs/formats.md, Pulling finger) is a first pull from an unknown
configuration followed by pulls in the given directions, each measured
counter-clockwise from the current pull direction ``c -> vertex``.

Start set: where a first pull ends depends only on the rim point its ray
hits (the contact slides from there, then settles), and between two
consecutive critical points of the distance to ``c`` on the rim every hit
point slides to the same vertex; so three samples per such arc exercise every
distinct first pull, and a fixed number of random interior starts
(:data:`~partfeeder.simulation.push.VERIFY_RANDOM_STARTS`) guards the arcs.
Pulls from an equilibrium vertex depend only on the vertex and the direction,
so each distinct one is simulated once per plan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.angles import TWO_PI
from partfeeder.geometry.part import Part
from partfeeder.simulation.push import VERIFY_RANDOM_STARTS
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["FingerSimulator", "PullSimulation", "simulate_pull_plan", "initial_configurations"]

#: basin samples: a finger this far (times the part's radius) inside the rim
#: pulls straight onto it, at these fractions of every arc between critical points
APPROACH = 1e-4
ARC_SAMPLES = (1e-3, 0.5, 1 - 1e-3)


class FingerSimulator:
    """Step-by-step simulation of the finger in one part.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> sim = FingerSimulator(Part.from_vertices([[0, 0], [4, 0], [1, 2]]))
    >>> sim.first_pull((1.5, 0.5), -math.pi / 2)   # straight down onto the base
    0
    >>> sim.pull(0, math.pi)                        # from (0, 0) towards c
    1
    """

    def __init__(self, part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> None:
        self.v = np.asarray(part.vertices, dtype=np.float64)
        self.c = np.asarray(part.center_of_mass, dtype=np.float64)
        self.n = len(self.v)
        self.e = np.roll(self.v, -1, axis=0) - self.v
        self.tol = tol
        self.scale = float(np.max(np.hypot(*(self.v - self.c).T)))

    # ----------------------------------------------------------- geometry
    def _enters(self, i: int, phi: float) -> bool:
        """Whether direction ``phi`` from vertex ``i`` points into the part."""
        a = self.e[i - 1]
        b = self.e[i]
        x = (math.cos(phi), math.sin(phi))
        ca = (a[0] * x[1] - a[1] * x[0]) / math.hypot(a[0], a[1])
        cb = (b[0] * x[1] - b[1] * x[0]) / math.hypot(b[0], b[1])
        eps = self.tol.angle
        if a[0] * b[1] - a[1] * b[0] > 0:
            return ca > eps and cb > eps
        return ca > eps or cb > eps

    def _ray(self, p: NDArray[np.float64], phi: float, skip: int) -> tuple[int, float]:
        """First edge and parameter hit by the ray from ``p`` (skipping the
        edges at vertex ``skip``, or none if -1); every edge in one array pass
        (the first of equally near edges, as a scan in edge order)."""
        dx, dy = math.cos(phi), math.sin(phi)
        eps = self.tol.length * self.scale
        ex, ey = self.e[:, 0], self.e[:, 1]
        den = dx * ey - dy * ex
        rx, ry = self.v[:, 0] - p[0], self.v[:, 1] - p[1]
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = (rx * ey - ry * ex) / den
            mu = (rx * dy - ry * dx) / den
        ok = (den != 0.0) & (lam > eps) & (mu >= 0.0) & (mu <= 1.0)
        if skip >= 0:
            ok[skip] = False
            ok[(skip - 1) % self.n] = False
        if not np.any(ok):
            raise RuntimeError("the finger left the part")  # pragma: no cover
        k = int(np.argmin(np.where(ok, lam, np.inf)))
        return k, float(mu[k])

    def _slide(self, k: int, u: float) -> int:
        """Vertex the contact at parameter ``u`` of edge ``k`` slides to."""
        eps = self.tol.angle
        p = self.v[k] + u * self.e[k]
        grow_fwd = float(np.dot(p - self.c, self.e[k])) > 0.0
        if grow_fwd:
            j = (k + 1) % self.n
            for _ in range(self.n):
                ej = self.e[j]
                # keeps growing on the next edge unless its nearest point is inside it
                if float(np.dot(self.v[j] - self.c, ej)) < -eps * float(np.dot(ej, ej)):
                    return j
                j = (j + 1) % self.n
        else:
            j = k
            for _ in range(self.n):
                ep = self.e[j - 1]
                if float(np.dot(self.v[j] - self.c, ep)) > eps * float(np.dot(ep, ep)):
                    return j
                j = (j - 1) % self.n
        raise RuntimeError("the contact did not stop")  # pragma: no cover

    def _settle(self, j: int) -> int:
        """Follow the finger from local maximum ``j`` until it is pressed on the rim."""
        for _ in range(self.n + 1):
            w = self.v[j] - self.c
            phi = math.atan2(w[1], w[0])
            if not self._enters(j, phi):
                return j
            k, u = self._ray(self.v[j], phi, j)
            j = self._slide(k, u)
        raise RuntimeError("the finger did not settle")  # pragma: no cover

    # ------------------------------------------------------------ actions
    def first_pull(self, point: ArrayLike, phi: float) -> int:
        """Rim vertex the finger ends at when pulled from ``point`` (inside the
        part) in direction ``phi`` (part frame)."""
        k, u = self._ray(np.asarray(point, dtype=np.float64), float(phi), -1)
        return self._settle(self._slide(k, u))

    def pull(self, vertex: int, theta: float) -> int:
        """Rim vertex the finger ends at when pulled from equilibrium vertex
        ``vertex`` in direction ``theta`` relative to the current pull
        direction ``c -> vertex``."""
        w = self.v[vertex] - self.c
        phi = math.atan2(w[1], w[0]) + theta
        if not self._enters(vertex, phi):
            return vertex
        k, u = self._ray(self.v[vertex], phi, vertex)
        return self._settle(self._slide(k, u))

    def rotation(self, vertex: int, theta: float, new: int) -> float:
        """Angle (ccw, in ``(-pi, pi]``) the part turns during that pull: from
        pull direction ``sigma_old`` to ``sigma_new`` on the line of pull."""
        wo = self.v[vertex] - self.c
        wn = self.v[new] - self.c
        r = math.atan2(wo[1], wo[0]) + theta - math.atan2(wn[1], wn[0])
        out = math.remainder(r, TWO_PI)
        return math.pi if out == -math.pi else out


def _inside(poly: NDArray[np.float64], pts: NDArray[np.float64]) -> NDArray[np.bool_]:
    import shapely

    return np.asarray(shapely.contains_xy(shapely.Polygon(poly), pts[:, 0], pts[:, 1]))


def initial_configurations(
    part: Part, n_random: int = VERIFY_RANDOM_STARTS, seed: int = 0,
    tol: Tolerance = DEFAULT_TOLERANCE
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Initial finger configurations ``(points, directions)`` for verification.

    For every *basin* of the rim (arc between two consecutive local minima of
    the distance to ``c``, found here by sampling sign changes of its
    derivative on every edge) the middle and both ends, approached by a finger
    just inside the rim pulling straight onto it; plus ``n_random`` uniformly
    random interior points with uniformly random directions.
    """
    v = np.asarray(part.vertices, dtype=np.float64)
    c = np.asarray(part.center_of_mass, dtype=np.float64)
    n = len(v)
    e = np.roll(v, -1, axis=0) - v
    scale = float(np.max(np.hypot(*(v - c).T)))
    # minima of |p - c| along the rim: edge feet and vertices where it turns
    marks: list[tuple[int, float]] = []
    for k in range(n):
        u = float(np.dot(c - v[k], e[k]) / np.dot(e[k], e[k]))
        if 0.0 < u < 1.0:
            marks.append((k, u))
        marks.append((k, 0.0))
    pts: list[NDArray[np.float64]] = []
    dirs: list[float] = []
    off = APPROACH * scale
    for idx, (k, u) in enumerate(marks):
        k2, u2 = marks[(idx + 1) % len(marks)]
        # three rim points per arc between consecutive marks
        for f in ARC_SAMPLES:
            if k2 == k:
                kk, uu = k, u + f * (u2 - u)
            else:
                kk, uu = k, u + f * (1.0 - u)
            p = v[kk] + uu * e[kk]
            nrm = np.array([-e[kk][1], e[kk][0]]) / math.hypot(*e[kk])  # inward (ccw)
            pts.append(p + off * nrm)
            dirs.append(math.atan2(-nrm[1], -nrm[0]))
    P = np.array(pts)
    D = np.array(dirs)
    ok = _inside(v, P)
    P, D = P[ok], D[ok]
    rng = np.random.default_rng(seed)
    lo, hi = v.min(axis=0), v.max(axis=0)
    rand: list[NDArray[np.float64]] = []
    need = n_random
    while need > 0:
        cand = rng.uniform(lo, hi, size=(max(4 * need, 16), 2))
        cand = cand[_inside(v, cand)]
        rand.append(cand[:need])
        need -= len(cand[:need])
    R = np.concatenate(rand) if rand else np.zeros((0, 2))
    del tol
    return np.concatenate([P, R]), np.concatenate([D, rng.uniform(0, TWO_PI, len(R))])


@dataclass(frozen=True)
class PullSimulation:
    """Where every initial configuration ends after the plan.

    ``final`` holds rim vertex indices (``part.vertices``); a run succeeds
    when it ends at ``expected`` or at a vertex equivalent to it under the
    part's rotational symmetry (``equivalent``).
    """

    points: NDArray[np.float64]
    directions: NDArray[np.float64]
    final: NDArray[np.int64]
    expected: int
    equivalent: tuple[int, ...]

    @property
    def ok(self) -> NDArray[np.bool_]:
        return np.isin(self.final, np.asarray(self.equivalent))

    @property
    def verified(self) -> bool:
        return bool(np.all(self.ok))

    @property
    def success_rate(self) -> float:
        return float(np.mean(self.ok)) if len(self.ok) else 0.0


def _equivalent(v: NDArray[np.float64], c: NDArray[np.float64], j: int, period: float,
                eps: float) -> tuple[int, ...]:
    out = []
    q = max(1, round(TWO_PI / period))
    for r in range(q):
        a = r * period
        R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        p = c + R @ (v[j] - c)
        d = np.hypot(*(v - p).T)
        k = int(np.argmin(d))
        if d[k] <= eps:
            out.append(k)
    return tuple(sorted(set(out)))


def simulate_pull_plan(
    part: Part,
    reorientations: list[float],
    expected_vertex: int,
    *,
    period: float = TWO_PI,
    n_random: int = VERIFY_RANDOM_STARTS,
    seed: int = 0,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> PullSimulation:
    """Run a pull plan from every basin and from random initial configurations.

    Parameters
    ----------
    part : Part
    reorientations : list of float
        The ``k - 1`` pull directions after the first pull (radians, relative
        to the current pull direction).
    expected_vertex : int
        Index into ``part.vertices`` of the vertex every run should end at.
    period : float
        ``2*pi / q`` for a part with ``q``-fold rotational symmetry: ending at
        a vertex that the symmetry maps onto ``expected_vertex`` also counts.
    """
    sim = FingerSimulator(part, tol)
    P, D = initial_configurations(part, n_random, seed, tol)
    fin = np.empty(len(P), dtype=np.int64)
    # a pull from an equilibrium vertex depends on the vertex and the
    # direction only: each distinct one is simulated once
    memo: dict[tuple[int, float], int] = {}
    for i in range(len(P)):
        j = sim.first_pull(P[i], float(D[i]))
        for th in reorientations:
            key = (j, float(th))
            if key not in memo:
                memo[key] = sim.pull(j, float(th))
            j = memo[key]
        fin[i] = j
    eq = _equivalent(sim.v, sim.c, expected_vertex, period, 10 * tol.length * sim.scale)
    return PullSimulation(P, D, fin, expected_vertex, eq)
