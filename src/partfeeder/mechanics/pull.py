"""Mechanics of the inside-out pulling finger (spec 4.1).

A point finger stands inside a flat part with an elevated rim and is pulled
along a straight line.  The model of spec 4.1.1, stated in ``docs/pull.md``:

* the finger is a frictionless point contact; it moves freely through the
  part's interior until it meets the rim;
* the friction between part and table is concentrated at the centre of mass
  ``c`` (so ``c`` is the centre of rotation), hence the contact point slides
  along the rim towards larger distance from ``c`` until it reaches a local
  maximum of that distance, whatever the angle between pull direction and rim;
* the part then turns until ``c`` trails the finger on the line of pull.

The *distance function* is taken along the rim: ``d(t) = |B(t) - c|`` for the
boundary point ``B(t)`` at arc-length fraction ``t`` (for a convex part this
is the spec's ``delta(theta)`` re-parametrised; :func:`distance_function`
gives ``delta`` itself).  On every edge ``d`` is unimodal, so its local maxima
are vertices (*stable vertices*, spec 4.1.1) and its local minima are feet of
perpendiculars from ``c`` or reflex vertices (*unstable contacts*
``u_{i,i+1}``).  Every rim point slides to the stable vertex of its *basin*,
the arc between the two unstable contacts around it.

A local maximum ``v`` is an equilibrium only if the pull direction ``c -> v``
presses the finger against the rim; in a non-star-shaped part it may point
into the interior, and then the finger leaves ``v`` along that ray and slides
on (the distance to ``c`` keeps increasing, so this ends).  Such a vertex is
*transient*; the states of the finger are the equilibrium stable vertices,
in counter-clockwise order along the rim (spec's ``v_1, ..., v_m``).

A *pull direction* ``theta`` from stable vertex ``v`` is measured
counter-clockwise from the current pull direction ``c -> v`` (docs/formats.md,
spec 4.1.2), in ``[0, 2*pi)``.  ``tau_v(theta)`` is the rim point the finger
first meets on the ray from ``v`` (``v`` itself when the ray leaves the part
at once), and the *pull function* ``varpi_v(theta)`` is the stable vertex the
finger ends at.  :func:`pull_function` computes ``varpi_v`` exactly as a step
function of ``theta``: its steps can only change where the ray from ``v``
passes a polygon vertex (the first edge hit changes) or an unstable contact
(the basin changes), so the function is evaluated once between consecutive
such directions.  That is O(n) cells of O(n) work per stable vertex, O(n^3)
for the part (spec Theorem 4.7's bound).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.angles import TWO_PI
from partfeeder.arrays import readonly
from partfeeder.errors import InvalidPart
from partfeeder.geometry.part import Part
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "PullModel",
    "PullFunction",
    "Monotonicity",
    "pull_model",
    "distance_function",
    "rim_distance",
    "tau",
    "pull_function",
    "pull_functions",
    "check_monotonicity",
]


#: edge kinds of the rim distance: increasing, decreasing, minimum inside
_INC, _DEC, _MIN = 0, 1, 2


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0])


@dataclass(frozen=True)
class PullModel:
    """The rim of a part as seen by the pulling finger (spec 4.1.1).

    Make one with :func:`pull_model`.

    Attributes
    ----------
    part : Part
    vertices : (n, 2) array
        The rim (the polygon itself, not its hull), counter-clockwise.
    center : (2,) array
        Centre of mass ``c``.
    edge_kind : (n,) int array
        For edge ``k`` (``vertices[k] -> vertices[k+1]``): 0 if the distance
        to ``c`` increases along it, 1 if it decreases, 2 if it has an
        interior minimum (an unstable contact) at parameter ``edge_foot[k]``.
    edge_foot : (n,) array
        Parameter in ``[0, 1]`` of the point of edge ``k`` nearest to ``c``.
    arc : (n + 1,) array
        Rim coordinate (arc-length fraction in ``[0, 1]``) of every vertex,
        ``arc[n] == 1``.
    local_max : (k,) int array
        Polygon vertices that are local maxima of the rim distance.
    stable : (m,) int array
        Polygon indices of the stable vertices ``v_1..v_m`` (equilibria),
        sorted by rim coordinate.
    settle : (n,) int array
        For every local maximum vertex, the state (index into ``stable``) the
        finger ends at from there (itself, unless transient); -1 elsewhere.
    unstable_t : (u,) array
        Rim coordinates of the unstable contacts, sorted.
    unstable_points : (u, 2) array
        Their positions in the part frame.
    symmetry : int
        Order ``q`` of the rotational symmetry of (rim, ``c``) about ``c``.
    fwd, bwd : (n,) int arrays
        The local-maximum vertex reached sliding forward (counter-clockwise)
        or backward off edge ``k``.
    """

    part: Part
    vertices: NDArray[np.float64]
    center: NDArray[np.float64]
    edge_kind: NDArray[np.int64]
    edge_foot: NDArray[np.float64]
    arc: NDArray[np.float64]
    local_max: NDArray[np.int64]
    stable: NDArray[np.int64]
    settle: NDArray[np.int64]
    unstable_t: NDArray[np.float64]
    unstable_points: NDArray[np.float64]
    symmetry: int
    fwd: NDArray[np.int64]
    bwd: NDArray[np.int64]
    tol: Tolerance = DEFAULT_TOLERANCE

    # ------------------------------------------------------------- basics
    @property
    def n(self) -> int:
        """Number of rim vertices."""
        return int(len(self.vertices))

    @property
    def m(self) -> int:
        """Number of stable vertices (states of the finger)."""
        return int(len(self.stable))

    @property
    def stable_points(self) -> NDArray[np.float64]:
        """``(m, 2)`` coordinates of the stable vertices, part frame."""
        return np.asarray(self.vertices)[np.asarray(self.stable)]

    @property
    def sigma(self) -> NDArray[np.float64]:
        """``sigma_i``: direction of the ray from ``c`` through ``v_i``, in ``[0, 2*pi)``.

        This is the pull direction, in the part frame, while the finger holds
        ``v_i``: it fixes the part's orientation relative to the pull (spec
        4.1.2), and is what the ``--json`` output calls an orientation.
        """
        d = self.stable_points - self.center
        return np.mod(np.arctan2(d[:, 1], d[:, 0]), TWO_PI)

    @property
    def stable_t(self) -> NDArray[np.float64]:
        """Rim coordinates of the stable vertices (sorted)."""
        return np.asarray(self.arc)[np.asarray(self.stable)]

    @property
    def transient(self) -> NDArray[np.int64]:
        """Local maxima that are not equilibria (the finger leaves them)."""
        s = set(int(i) for i in self.stable)
        return np.array([int(i) for i in self.local_max if int(i) not in s], dtype=np.int64)

    @property
    def scale(self) -> float:
        return float(np.max(np.hypot(*(np.asarray(self.vertices) - self.center).T)))

    # --------------------------------------------------------- geometry
    def point_at(self, t: ArrayLike) -> NDArray[np.float64]:
        """Rim point(s) at rim coordinate(s) ``t`` (any lift)."""
        tt = np.mod(np.asarray(t, dtype=np.float64), 1.0)
        arc = np.asarray(self.arc)
        k = np.clip(np.searchsorted(arc, tt, side="right") - 1, 0, self.n - 1)
        u = (tt - arc[k]) / (arc[k + 1] - arc[k])
        v = np.asarray(self.vertices)
        e = np.roll(v, -1, axis=0) - v
        return np.asarray(v[k] + u[..., None] * e[k])

    def edge_t(self, k: ArrayLike, u: ArrayLike) -> NDArray[np.float64]:
        """Rim coordinate of the point at parameter ``u`` of edge ``k``."""
        arc = np.asarray(self.arc)
        kk = np.asarray(k, dtype=np.int64)
        return np.asarray(arc[kk] + np.asarray(u, dtype=np.float64) * (arc[kk + 1] - arc[kk]))

    def into_interior(self, vertex: ArrayLike, directions: ArrayLike) -> NDArray[np.bool_]:
        """Whether the ray from rim vertex ``vertex`` along ``directions``
        (angles, part frame) enters the part's interior."""
        v = np.asarray(self.vertices)
        i = np.asarray(vertex, dtype=np.int64)
        a = v[i] - v[i - 1]
        b = v[(i + 1) % self.n] - v[i]
        phi = np.asarray(directions, dtype=np.float64)
        x = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
        ca = _cross(a, x) / np.hypot(a[..., 0], a[..., 1])
        cb = _cross(b, x) / np.hypot(b[..., 0], b[..., 1])
        eps = self.tol.angle
        convex = _cross(a, b) > 0
        return np.where(convex, (ca > eps) & (cb > eps), (ca > eps) | (cb > eps))

    def cast(
        self, origins: ArrayLike, directions: ArrayLike, from_vertex: ArrayLike | None = None
    ) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
        """First rim hit of rays: ``(edge, parameter, distance)`` arrays.

        ``from_vertex`` (per ray, or -1) excludes the edges at the vertex the
        ray starts from.  Rays that meet nothing get edge -1.
        """
        o = np.asarray(origins, dtype=np.float64).reshape(-1, 2)
        phi = np.asarray(directions, dtype=np.float64).reshape(-1)
        d = np.stack([np.cos(phi), np.sin(phi)], axis=1)
        v = np.asarray(self.vertices)
        e = np.roll(v, -1, axis=0) - v
        rel = v[None, :, :] - o[:, None, :]  # (N, n, 2)
        den = _cross(d[:, None, :], e[None, :, :])
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = _cross(rel, e[None, :, :]) / den
            mu = _cross(rel, d[:, None, :]) / den
        eps_l = self.tol.length * self.scale
        ok = (np.abs(den) > 0) & (lam > eps_l) & (mu >= 0.0) & (mu <= 1.0)
        if from_vertex is not None:
            fv = np.broadcast_to(np.asarray(from_vertex, dtype=np.int64), (len(o),))
            ks = np.arange(self.n)[None, :]
            ok &= ~((fv[:, None] >= 0) & ((ks == fv[:, None]) | (ks == (fv[:, None] - 1) % self.n)))
        lam = np.where(ok, lam, np.inf)
        k = np.argmin(lam, axis=1)
        rows = np.arange(len(o))
        dist = lam[rows, k]
        hit = np.isfinite(dist)
        u = np.clip(np.where(hit, mu[rows, k], 0.0), 0, 1)
        return np.where(hit, k, -1).astype(np.int64), u, dist

    def slide(self, edge: ArrayLike, u: ArrayLike) -> NDArray[np.int64]:
        """The local-maximum vertex a contact at ``(edge, u)`` slides to."""
        k = np.asarray(edge, dtype=np.int64)
        uu = np.asarray(u, dtype=np.float64)
        kind = np.asarray(self.edge_kind)[k]
        fwd = kind == _INC
        fwd |= (kind == _MIN) & (uu > np.asarray(self.edge_foot)[k])
        return np.where(fwd, np.asarray(self.fwd)[k], np.asarray(self.bwd)[k])


def _walks(kind: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Vertex reached sliding forward / backward off each edge."""
    n = len(kind)
    fwd = np.empty(n, dtype=np.int64)
    bwd = np.empty(n, dtype=np.int64)
    for k in range(n):
        j = (k + 1) % n
        for _ in range(n):
            if kind[j] != _INC:
                break
            j = (j + 1) % n
        fwd[k] = j
        j = k
        for _ in range(n):
            if kind[(j - 1) % n] != _DEC:
                break
            j = (j - 1) % n
        bwd[k] = j
    return fwd, bwd


def _symmetry(v: NDArray[np.float64], c: NDArray[np.float64], eps: float) -> int:
    """Order of the rotational symmetry of polygon ``v`` about ``c``."""
    n = len(v)
    rel = v - c
    for q in range(n, 1, -1):
        if n % q:
            continue
        a = TWO_PI / q
        R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        rot = rel @ R.T
        if np.max(np.hypot(*(rot - np.roll(rel, -n // q, axis=0)).T)) <= eps:
            return q
    return 1


def pull_model(part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> PullModel:
    """The finger's view of a part: stable vertices, unstable contacts (spec 4.1.1).

    Degenerate input: an edge whose point nearest to ``c`` lies within
    ``tol.angle`` (as an edge parameter) of an end point has no interior
    minimum; a vertex where the distance is flat to first order on one side
    is not a strict maximum and hence not stable (the contact slides on; the
    analogue of a meta-stable edge of the push function).

    Raises
    ------
    InvalidPart
        If the rim distance has no stable vertex at which the finger is in
        equilibrium (cannot happen for a part containing its centre of mass;
        kept as a guard).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> sq = pull_model(Part.from_vertices([[-1, -1], [1, -1], [1, 1], [-1, 1]]))
    >>> sq.m, sq.symmetry, [round(float(a), 4) for a in sq.sigma]
    (4, 4, [3.927, 5.4978, 0.7854, 2.3562])
    >>> sq.unstable_points.tolist()
    [[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]
    """
    v = np.asarray(part.vertices, dtype=np.float64)
    c = np.asarray(part.center_of_mass, dtype=np.float64)
    n = len(v)
    e = np.roll(v, -1, axis=0) - v
    L2 = np.einsum("ij,ij->i", e, e)
    foot = np.einsum("ij,ij->i", c - v, e) / L2
    eps = tol.angle
    kind = np.where(foot <= eps, _INC, np.where(foot >= 1 - eps, _DEC, _MIN)).astype(np.int64)
    lengths = np.sqrt(L2)
    arc = np.concatenate([[0.0], np.cumsum(lengths)]) / float(np.sum(lengths))
    prev = np.roll(kind, 1)
    is_max = (prev != _DEC) & (kind != _INC)
    local_max = np.flatnonzero(is_max).astype(np.int64)
    # unstable contacts: interior minima of edges and minima at vertices
    ut: list[float] = []
    up: list[NDArray[np.float64]] = []
    for k in range(n):
        if kind[k] == _MIN:
            ut.append(float(arc[k] + foot[k] * (arc[k + 1] - arc[k])))
            up.append(v[k] + foot[k] * e[k])
        if prev[k] == _DEC and kind[k] == _INC:
            ut.append(float(arc[k]))
            up.append(v[k])
    order = np.argsort(ut)
    fwd, bwd = _walks(kind)
    base = PullModel(
        part=part, vertices=readonly(v), center=readonly(c), edge_kind=readonly(kind, np.int64),
        edge_foot=readonly(np.clip(foot, 0.0, 1.0)), arc=readonly(arc),
        local_max=readonly(local_max, np.int64),
        stable=readonly([], np.int64), settle=readonly(np.full(n, -1), np.int64),
        unstable_t=readonly(np.asarray(ut)[order]),
        unstable_points=readonly(np.asarray(up).reshape(-1, 2)[order]), symmetry=1,
        fwd=readonly(fwd, np.int64), bwd=readonly(bwd, np.int64), tol=tol,
    )
    # equilibria: maxima where pulling away from c presses the finger on the rim
    w = v[local_max] - c
    away = np.arctan2(w[:, 1], w[:, 0])
    leaves = base.into_interior(local_max, away)
    stable = local_max[~leaves]
    if len(stable) == 0:
        raise InvalidPart(f"part {part.name!r}: the pulling finger has no stable vertex")
    state_of = {int(s): i for i, s in enumerate(stable)}
    settle = np.full(n, -1, dtype=np.int64)
    for j in local_max:
        cur = int(j)
        for _ in range(len(local_max) + 1):
            if cur in state_of:
                break
            ww = v[cur] - c
            k, u, _d = base.cast(v[cur][None], [math.atan2(ww[1], ww[0])], [cur])  # type: ignore[assignment]
            if k[0] < 0:  # type: ignore[index]  # pragma: no cover - a ray into the interior meets the rim
                raise InvalidPart(f"part {part.name!r}: the finger left the part at vertex {cur}")
            cur = int(base.slide(k, u)[0])
        settle[int(j)] = state_of[cur]
    q = _symmetry(v, c, tol.length * base.scale * 10)
    return PullModel(
        part=part, vertices=base.vertices, center=base.center, edge_kind=base.edge_kind,
        edge_foot=base.edge_foot, arc=base.arc, local_max=base.local_max,
        stable=readonly(stable, np.int64), settle=readonly(settle, np.int64),
        unstable_t=base.unstable_t,
        unstable_points=base.unstable_points, symmetry=q, fwd=base.fwd, bwd=base.bwd, tol=tol,
    )


# ------------------------------------------------------------ distance
def distance_function(part: Part, theta: ArrayLike) -> NDArray[np.float64]:
    """The distance function ``delta(theta)`` of spec 4.1.

    Distance from the centre of mass to where the ray from it in direction
    ``theta`` (part frame) first meets the rim; unique for a convex part.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> sq = Part.from_vertices([[-1, -1], [1, -1], [1, 1], [-1, 1]])
    >>> [round(float(x), 6) for x in distance_function(sq, [0.0, np.pi / 4])]
    [1.0, 1.414214]
    """
    model = pull_model(part)
    th = np.asarray(theta, dtype=np.float64)
    o = np.broadcast_to(model.center, th.reshape(-1).shape + (2,))
    _k, _u, dist = model.cast(o, th.reshape(-1))
    return dist.reshape(th.shape)


def rim_distance(model: PullModel, t: ArrayLike) -> NDArray[np.float64]:
    """Distance from ``c`` to the rim point at rim coordinate ``t``."""
    p = model.point_at(t)
    return np.asarray(np.hypot(*(p - model.center).T))


def tau(model: PullModel, state: int, theta: ArrayLike) -> NDArray[np.float64]:
    """``tau_v(theta)`` (spec 4.1.2) for stable vertex ``v = v_state``.

    Returns the rim coordinates of the points where the finger, pulled from
    ``v`` in direction ``theta`` (relative to the current pull direction),
    first meets the rim; the coordinate of ``v`` itself where the ray leaves
    the part at once.
    """
    i = int(model.stable[state])
    th = np.asarray(theta, dtype=np.float64).reshape(-1)
    phi = model.sigma[state] + th
    inside = model.into_interior(np.full(th.shape, i), phi)
    o = np.broadcast_to(model.vertices[i], th.shape + (2,))
    k, u, _d = model.cast(o, phi, np.full(th.shape, i))
    t = np.where(inside & (k >= 0), model.edge_t(np.maximum(k, 0), u), model.arc[i])
    return np.asarray(t).reshape(np.shape(theta))


# -------------------------------------------------------- pull function
@dataclass(frozen=True)
class PullFunction:
    """The pull function ``varpi_v`` of one stable vertex (spec 4.1.2).

    A step function of the pull direction ``theta`` in ``[0, 2*pi)``
    (relative to the current pull direction): on ``[cuts[j], cuts[j+1])`` the
    finger ends at stable vertex ``image[j]``.  ``cuts[0] == 0`` and
    ``cuts[-1] == 2*pi``; adjacent steps differ.  ``lifted[j]`` counts how
    many stable vertices counter-clockwise the image lies from ``state``
    (``0`` before the image first leaves ``state``, ``m`` after it last
    returns), the lift the generic planner needs
    (:mod:`partfeeder.planning.system`).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> tri = pull_model(Part.from_vertices([[0, 0], [4, 0], [1, 2]]))
    >>> f = pull_function(tri, 0)
    >>> f.image.tolist(), f.lifted.tolist()
    ([0, 1, 2, 0], [0, 1, 2, 3])
    >>> int(f(0.1)), int(f(3.0))
    (0, 1)
    """

    state: int
    cuts: NDArray[np.float64]
    image: NDArray[np.int64]
    lifted: NDArray[np.int64]

    def __call__(self, theta: ArrayLike) -> NDArray[np.int64]:
        """Image state(s) of pull direction(s) ``theta`` (any lift)."""
        th = np.mod(np.asarray(theta, dtype=np.float64), TWO_PI)
        j = np.clip(np.searchsorted(self.cuts, th, side="right") - 1, 0, len(self.image) - 1)
        return np.asarray(self.image[j])

    @property
    def breakpoints(self) -> NDArray[np.float64]:
        """Pull directions in ``(0, 2*pi)`` at which the image changes."""
        return np.asarray(self.cuts[1:-1])

    @property
    def right_keep(self) -> float:
        """``r_v(v)``: the largest ``theta`` such that ``(0, theta)`` maps ``v`` to itself."""
        return float(self.cuts[1]) if len(self.cuts) > 2 else TWO_PI

    @property
    def left_keep(self) -> float:
        """``l_v(v)`` (negative): ``(l_v(v), 0)`` maps ``v`` to itself."""
        return float(self.cuts[-2] - TWO_PI) if len(self.cuts) > 2 else -TWO_PI

    @property
    def is_monotone(self) -> bool:
        """Whether the lifted image is non-decreasing in ``theta``."""
        return bool(np.all(np.diff(self.lifted) >= 0))


def _critical_directions(model: PullModel, state: int) -> NDArray[np.float64]:
    """Relative pull directions from ``v_state`` towards every rim vertex and
    every unstable contact: the only places the pull function can change."""
    i = int(model.stable[state])
    p = model.vertices[i]
    targets = np.concatenate([np.delete(model.vertices, i, axis=0), model.unstable_points])
    d = targets - p
    far = np.hypot(d[:, 0], d[:, 1]) > model.tol.length * model.scale
    ang = np.arctan2(d[far, 1], d[far, 0]) - model.sigma[state]
    return np.mod(ang, TWO_PI)


def pull_function(model: PullModel, state: int) -> PullFunction:
    """The exact pull function of stable vertex ``v_state`` (spec 4.1.2, Fig. 4.5).

    Evaluated once in every cell between consecutive critical directions
    (directions to rim vertices and unstable contacts), where the first edge
    hit and the basin are constant.
    """
    m = model.m
    eps = model.tol.angle
    crit = np.sort(np.concatenate([[0.0, TWO_PI], _critical_directions(model, state)]))
    keep = np.concatenate([[True], np.diff(crit) > eps])
    crit = crit[keep]
    crit[-1] = TWO_PI
    mids = 0.5 * (crit[:-1] + crit[1:])
    i = int(model.stable[state])
    phi = model.sigma[state] + mids
    inside = model.into_interior(np.full(mids.shape, i), phi)
    o = np.broadcast_to(model.vertices[i], mids.shape + (2,))
    k, u, _d = model.cast(o, phi, np.full(mids.shape, i))
    hit = inside & (k >= 0)
    vert = model.slide(np.maximum(k, 0), u)
    img = np.where(hit, np.asarray(model.settle)[vert], state).astype(np.int64)
    # merge equal neighbours
    change = np.concatenate([[True], img[1:] != img[:-1]])
    starts = np.flatnonzero(change)
    cuts = np.concatenate([crit[starts], [TWO_PI]])
    image = img[starts]
    # lift: 0 until the image first leaves ``state``, m after it last returns
    delta = np.mod(image - state, m).astype(np.int64)
    away = np.flatnonzero(image != state)
    if len(away):
        delta[(image == state) & (np.arange(len(image)) > away[0])] = m
    else:
        delta[:] = 0
    return PullFunction(state, readonly(cuts), readonly(image, np.int64), readonly(delta, np.int64))


def pull_functions(model: PullModel) -> tuple[PullFunction, ...]:
    """The pull functions of all stable vertices, ``v_1..v_m`` in order."""
    return tuple(pull_function(model, s) for s in range(model.m))


# --------------------------------------------------------- monotonicity
@dataclass(frozen=True)
class Monotonicity:
    """Result of the numerical check of spec Theorem 4.5 on one part.

    Attributes
    ----------
    monotone : bool
        Every pull function is non-decreasing in ``theta`` (lifted) and, for
        every pull direction, the images of ``v_1, ..., v_m`` are in order
        (the lifted images are non-decreasing around the rim).
    cells : int
        Number of pull-direction cells checked (between all breakpoints of
        all pull functions: every distinct situation).
    witness : str or None
        When not monotone, a pull direction and the stable vertices whose
        images break the order, in words.
    witness_direction : float or None
        That pull direction (radians).
    """

    monotone: bool
    cells: int
    witness: str | None = None
    witness_direction: float | None = None


def check_monotonicity(model: PullModel, functions: tuple[PullFunction, ...]) -> Monotonicity:
    """Check Theorem 4.5 (monotonic set of pull functions) on the part at hand.

    Every cell between consecutive breakpoints of all pull functions is
    tested: the lifted images ``G(s, theta) = s + lifted`` must satisfy
    ``G(s, theta) <= G(s + 1, theta)`` and ``G(m - 1, theta) <= G(0, theta) + m``.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> mdl = pull_model(Part.from_vertices([[0, 0], [4, 0], [1, 2]]))
    >>> check_monotonicity(mdl, pull_functions(mdl)).monotone
    True
    """
    m = model.m
    cuts = np.unique(np.concatenate([f.cuts for f in functions]))
    mids = 0.5 * (cuts[:-1] + cuts[1:])
    G = np.empty((m, len(mids)), dtype=np.int64)
    for s, f in enumerate(functions):
        j = np.clip(np.searchsorted(f.cuts, mids, side="right") - 1, 0, len(f.image) - 1)
        G[s] = s + f.lifted[j]
    for s, f in enumerate(functions):
        if not f.is_monotone:
            j = int(np.flatnonzero(np.diff(f.lifted) < 0)[0])
            a, b = float(f.cuts[j]), float(f.cuts[j + 2])
            return Monotonicity(
                False, len(mids),
                f"the pull function of v{s + 1} is not monotonic: it maps pull directions "
                f"{math.degrees(a):.2f}°..{math.degrees(b):.2f}° to "
                f"v{int(f.image[j]) + 1}, v{int(f.image[j + 1]) + 1}, then back", a)
    nxt = np.vstack([G[1:], G[:1] + m])
    bad = np.argwhere(nxt < G)
    if len(bad) == 0:
        return Monotonicity(True, len(mids))
    s, c = int(bad[0][0]), int(bad[0][1])
    th = float(mids[c])
    img = [int(x) for x in np.mod(G[:, c], m)]
    t = (s + 1) % m
    return Monotonicity(
        False, len(mids),
        f"at pull direction {math.degrees(th):.2f}° the ordered stable vertices "
        + ", ".join(f"v{i + 1}" for i in range(m))
        + " map to " + ", ".join(f"v{x + 1}" for x in img)
        + f", which is not ordered (v{s + 1} -> v{img[s] + 1} passes v{t + 1} -> v{img[t] + 1})",
        th)
