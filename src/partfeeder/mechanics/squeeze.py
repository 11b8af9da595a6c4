"""Squeeze and push-grasp mechanics of a frictionless parallel-jaw gripper.

Goldberg 1993 ("Orienting polygonal parts without sensors", Algorithmica 10),
on which the spec builds (spec 1.1 and 2.2.2; spec 2.2.3 cites Rao and
Goldberg for diameter functions).

The gripper orientation is the **contact direction of jaw 1** (docs/formats.md:
the inward normal of its supporting line, in the part frame); jaw 2 faces it
with contact direction ``theta + pi``.  The jaws close slowly (quasi-static)
and are frictionless.

Squeeze (both jaws touch at once)
    The distance between the jaws is the diameter (width) function
    ``d(theta) = delta(theta) + delta(theta + pi)``
    (:func:`partfeeder.geometry.radius.diameter_function`), which does not
    depend on the centre of mass and has period pi.  Closing the jaws rotates
    the part in the direction in which ``d`` decreases until ``d`` has a local
    minimum.  The **squeeze function** maps every orientation in an open step
    between two consecutive local maxima of ``d`` to the local minimum inside
    it: a :class:`~partfeeder.mechanics.steps.StepFunction` on a circle of
    circumference pi (an orientation and its opposite are the same squeeze).

Push-grasp (jaw 1 touches first)
    Jaw 1 pushes the part until it settles (the push function ``P`` of spec
    2.2.1, on the 2*pi circle of jaw-1 contact directions), then jaw 2 closes
    and squeezes.  The **push-grasp function** is the composition
    ``H = S o P`` on the 2*pi circle, where ``S`` is the squeeze function
    lifted to the 2*pi circle (``S(theta + pi) = S(theta) + pi``; the jaw that
    pushed stays jaw 1, so ``H`` tells an orientation from its opposite).
    ``H`` is a monotonic step map of degree one, but its value on a step need
    not lie inside that step (the squeeze may carry the part across a maximum
    of the radius function), so it is a :class:`StepMap`, not a
    :class:`StepFunction`.

Geometry of ``d``
    Between two consecutive *breakpoints* (directions at which a hull edge
    lies flush on jaw 1 or jaw 2) the jaws touch a fixed antipodal pair of hull
    vertices ``(v_i, v_j)`` and ``d(theta) = |D| cos(theta - beta)`` with
    ``D = v_j - v_i`` and ``beta`` its direction.  Each piece is strictly
    concave, so local maxima lie inside pieces (at ``beta``, the chord
    perpendicular to the jaws) and local minima only at breakpoints (an edge
    flush on a jaw, where ``d`` has a convex kink: left slope < 0 < right
    slope).

Degenerate input (one tolerance, :data:`partfeeder.tolerance.DEFAULT_TOLERANCE`)
    * ``d`` is never constant on an interval for a polygon (every piece is a
      sinusoid of amplitude ``|D| > 0``).  A rectangle squeezed on its sides is
      a strict (V-shaped) minimum, not a flat one.
    * Breakpoints closer than ``tol.angle`` are one breakpoint: parallel edges
      lie flush on both jaws at once (rectangles, regular polygons with an
      even number of sides).
    * A piece whose maximum ``beta`` lies within ``tol.angle`` of one of its
      ends has a zero one-sided slope at that breakpoint (for example a
      parallelogram whose two parallel edges overlap in a single point when
      projected): the breakpoint is then neither a minimum nor a maximum and
      the part rolls through it, as a meta-stable edge is treated for pushing
      (spec 2.2.3).  Both the maximum and the minimum are dropped, which keeps
      minima and maxima alternating; half-steps shorter than ``tol.angle``
      are merged by :meth:`StepFunction.from_steps`.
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
from partfeeder.mechanics.push import edge_contact_directions, push_function
from partfeeder.mechanics.steps import StepFunction
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "DiameterPieces",
    "diameter_pieces",
    "squeeze_function",
    "on_full_circle",
    "StepMap",
    "push_grasp_function",
]

PI = math.pi


@dataclass(frozen=True)
class DiameterPieces:
    """The diameter function of a part as sinusoidal pieces on the pi circle.

    Attributes
    ----------
    breaks : (K,) array
        Breakpoints in ``[0, pi)``, sorted: jaw orientations at which a hull
        edge lies flush on jaw 1 or jaw 2.  Piece ``k`` is the open interval
        ``(breaks[k], breaks[k+1])`` (the last ends at ``breaks[0] + pi``).
    jaw1, jaw2 : (K,) int arrays
        Hull vertex touched by jaw 1 and by jaw 2 on each piece.
    chord : (K, 2) array
        ``D = hull[jaw2] - hull[jaw1]``; on the piece ``d(theta) = D . u(theta)``
        with ``u(theta) = (cos theta, sin theta)``.
    beta : (K,) array
        Direction of ``D``, lifted to within pi/2 of the piece: the piece's
        sinusoid peaks there.
    """

    breaks: NDArray[np.float64]
    jaw1: NDArray[np.int64]
    jaw2: NDArray[np.int64]
    chord: NDArray[np.float64]
    beta: NDArray[np.float64]

    @property
    def ends(self) -> NDArray[np.float64]:
        """Right end of every piece (``breaks`` shifted by one, last + pi)."""
        e = np.roll(np.asarray(self.breaks), -1)
        e[-1] += PI
        return e

    def __call__(self, theta: ArrayLike) -> NDArray[np.float64]:
        """``d(theta)`` evaluated piecewise (agrees with
        :func:`~partfeeder.geometry.radius.diameter_function`)."""
        t = np.asarray(theta, dtype=np.float64)
        b = np.asarray(self.breaks)
        w = np.floor((t - b[0]) / PI)
        r = t - w * PI
        k = np.searchsorted(b, r, side="right") - 1
        D = np.asarray(self.chord)[k]
        # half a turn later the jaws have swapped: D . u(theta + pi) = -D . u(theta)
        sign = 1.0 - 2.0 * np.mod(w, 2)
        return np.asarray(sign * (D[..., 0] * np.cos(t) + D[..., 1] * np.sin(t)))


def _support(edge_dirs: NDArray[np.float64], phi: NDArray[np.float64]) -> NDArray[np.int64]:
    """Hull vertex touched by a jaw with contact direction ``phi`` (not an
    edge direction): vertex ``k`` has the normal cone between the contact
    directions of edges ``k-1`` and ``k``, which increase around a ccw hull."""
    n = len(edge_dirs)
    r = int(np.argmin(edge_dirs))
    srt = np.roll(edge_dirs, -r)
    k = np.searchsorted(srt, np.mod(phi, TWO_PI), side="right")
    return np.asarray(np.mod(r + k, n), dtype=np.int64)


def diameter_pieces(part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> DiameterPieces:
    """Split the diameter function into its sinusoidal pieces (O(n log n)).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> r = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> dp = diameter_pieces(r)
    >>> [round(float(b), 6) for b in dp.breaks]  # both jaws flush at once: 2 breakpoints
    [0.0, 1.570796]
    >>> [round(float(x), 6) for x in dp([0.0, np.pi / 2])]
    [3.0, 1.0]
    """
    h = np.asarray(part.hull)
    edge_dirs = edge_contact_directions(part)
    theta = np.sort(np.mod(edge_dirs, PI))
    # merge breakpoints closer than tol.angle (parallel edges), cyclically on the pi circle
    gap = np.diff(theta, prepend=theta[-1] - PI)
    b = theta[gap > tol.angle]
    if len(b) == 0:  # pragma: no cover - a polygon has non-parallel edges
        b = theta[:1]
    e = np.roll(b, -1)
    e[-1] += PI
    if len(b) == 1:
        e = b + PI
    mid = 0.5 * (b + e)
    j1 = _support(edge_dirs, mid)
    j2 = _support(edge_dirs, mid + PI)
    D = h[j2] - h[j1]
    beta = np.arctan2(D[:, 1], D[:, 0])
    x = beta - mid
    beta = mid + (x - TWO_PI * np.round(x / TWO_PI))
    return DiameterPieces(readonly(b), readonly(j1, np.int64), readonly(j2, np.int64),
                          readonly(D), readonly(beta))


def _extrema(dp: DiameterPieces, tol: Tolerance) -> list[tuple[float, int, float]]:
    """Local extrema of ``d`` on the pi circle: ``(angle, +1 min / -1 max, d)``."""
    b = np.asarray(dp.breaks)
    e = dp.ends
    beta = np.asarray(dp.beta)
    D = np.asarray(dp.chord)
    # maxima strictly inside a piece
    is_max = (b + tol.angle < beta) & (beta < e - tol.angle)
    # minima at breakpoint k (between piece k-1 and piece k): a convex kink with slope < 0
    # on the left (beta_left < b) and > 0 on the right (beta_right > b); the left piece of
    # breakpoint 0 is the last piece, which ends at b[0] + pi
    b_left = b.copy()
    b_left[0] += PI
    # the part stops at a breakpoint exactly where the simulator
    # (partfeeder.simulation.squeeze) stops: the opening goes down on neither
    # side, and a one-sided slope within tol.angle of zero (the part rolls that
    # way) is on neither side; two breakpoints whose slopes are
    # zero towards each other (a piece shorter than about 2 tol.angle, flat to
    # within it) hold the part between them
    beta_l = np.roll(beta, 1)
    zl = np.abs(b_left - beta_l) <= tol.angle
    zr = np.abs(beta - b) <= tol.angle
    still = ~(b - beta > tol.angle) & ~(beta_l - b_left > tol.angle)
    to_right = still & zr & ~zl
    to_left = still & zl & ~zr
    # (zero slopes on both sides: maxima within tol.angle on both sides, a
    # meta-stable minimum, as a half-step that short is merged)
    is_min = (still & ~zl & ~zr) | (to_right & np.roll(to_left, -1))
    d_min = D[:, 0] * np.cos(b) + D[:, 1] * np.sin(b)
    d_max = np.hypot(D[:, 0], D[:, 1])
    # a breakpoint flat to within tol.angle on both sides lies between two
    # maxima closer than that (a corner chamfered by a hair): one maximum
    flat = still & zl & zr
    ang = np.concatenate([np.mod(beta[is_max], PI), np.mod(b[flat], PI),
                          np.mod(b[is_min], PI)])
    n_max = int(is_max.sum()) + int(flat.sum())
    kind = np.concatenate([-np.ones(n_max, dtype=int), np.ones(int(is_min.sum()), dtype=int)])
    val = np.concatenate([d_max[is_max], d_min[flat], d_min[is_min]])
    order = np.lexsort((kind, ang))
    ev = [(float(ang[i]), int(kind[i]), float(val[i])) for i in order]
    # keep minima and maxima alternating (robustness against round-off only:
    # consistent classification above never yields two of a kind in a row)
    out: list[tuple[float, int, float]] = []
    for x in ev:
        if out and out[-1][1] == x[1]:
            better = x[2] < out[-1][2] if x[1] == 1 else x[2] > out[-1][2]
            if better:
                out[-1] = x
            continue
        out.append(x)
    if len(out) > 1 and out[0][1] == out[-1][1]:
        a, z = out[0], out[-1]
        better = z[2] < a[2] if a[1] == 1 else z[2] > a[2]
        out = out[1:] if better else out[:-1]
    return out


def squeeze_function(part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> StepFunction:
    """The squeeze function of a part (Goldberg 1993), on the pi circle.

    Stable squeeze orientations (jaw-1 contact directions in ``[0, pi)``) are
    the local minima of the diameter function; step boundaries are its local
    maxima; the part rotates to decrease its diameter.  See the module
    docstring for the degenerate cases.

    Raises
    ------
    InvalidPart
        If the part's diameter function has no strict local minimum at this
        tolerance (only possible with an absurdly large ``tol.angle``).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> r = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> s = squeeze_function(r)
    >>> [round(float(x), 6) for x in s.stable], [round(float(x), 6) for x in s.unstable]
    ([0.0, 1.570796], [0.321751, 2.819842])
    >>> round(s.circumference, 6), s.symmetry_order()
    (3.141593, 1)
    >>> sq = Part.from_vertices([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> round(squeeze_function(sq).period(), 6)
    1.570796
    """
    ev = _extrema(diameter_pieces(part, tol), tol)
    kinds = [x[1] for x in ev]
    if 1 not in kinds or -1 not in kinds:
        raise InvalidPart(f"part {part.name!r}: its diameter function has no strict local "
                          f"minimum at angular tolerance {tol.angle:g}")
    first_max = kinds.index(-1)
    ev = ev[first_max:] + [(a + PI, k, d) for a, k, d in ev[:first_max]]
    stable: list[float] = []
    lower: list[float] = []
    last_max = 0.0
    for a, kind, _ in ev:
        if kind == -1:
            last_max = a
        else:
            stable.append(a)
            lower.append(last_max)
    return StepFunction.from_steps(stable, lower, circumference=PI, tol=tol)


def on_full_circle(f: StepFunction) -> StepFunction:
    """A squeeze function (circumference pi) as a step function on the 2*pi
    circle of jaw-1 contact directions: every step twice, pi apart.

    Examples
    --------
    >>> f = StepFunction.from_steps([0.5], [-1.0], circumference=np.pi)
    >>> g = on_full_circle(f)
    >>> g.n_stable, round(g.circumference, 6), [round(float(x), 6) for x in g.stable]
    (2, 6.283185, [0.5, 3.641593])
    """
    C = f.circumference
    s = np.concatenate([np.asarray(f.stable), np.asarray(f.stable) + C])
    lo = np.concatenate([np.asarray(f.lower), np.asarray(f.lower) + C])
    up = np.concatenate([np.asarray(f.upper), np.asarray(f.upper) + C])
    return StepFunction(readonly(s), readonly(lo), readonly(up), 2 * C)


@dataclass(frozen=True)
class StepMap:
    """A monotonic step map of degree one on a circle (a transfer function
    whose values need not lie in their own steps).

    Step ``j`` is the open interval ``(lower[j], upper[j])``; every direction
    in it maps to ``value[j]``.  ``lower`` is increasing with
    ``upper[j] == lower[j+1]`` and ``upper[-1] == lower[0] + circumference``;
    ``value`` is a *lift*: non-decreasing, within one circumference of its
    step, and continued periodically by ``value[j + N] = value[j] + C``.
    Consecutive steps have different values.

    Examples
    --------
    >>> m = StepMap.from_step_function(StepFunction.from_steps([1.0, 4.0], [-1.0, 2.5]))
    >>> [round(float(x), 6) for x in m([3.0, 6.0])]
    [4.0, 1.0]
    >>> m.states.tolist()
    [1.0, 4.0]
    """

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    value: NDArray[np.float64]
    circumference: float = TWO_PI

    @classmethod
    def from_step_function(cls, f: StepFunction) -> StepMap:
        """The step map of a step function (each step maps to its stable value)."""
        return cls(f.lower, f.upper, f.stable, f.circumference)

    @property
    def n_steps(self) -> int:
        return int(len(self.lower))

    @property
    def states(self) -> NDArray[np.float64]:
        """The values the map takes, in ``[0, circumference)``, sorted."""
        v = np.mod(np.asarray(self.value), self.circumference)
        return np.unique(v)

    @property
    def unstable(self) -> NDArray[np.float64]:
        """Step boundaries in ``[0, circumference)``, sorted."""
        return np.sort(np.mod(self.lower, self.circumference))

    def lifted_value(self, J: ArrayLike) -> NDArray[np.float64]:
        """``value`` continued periodically to lifted step indices."""
        j = np.asarray(J, dtype=np.int64)
        N = self.n_steps
        return np.asarray(self.value)[np.mod(j, N)] + self.circumference * np.floor_divide(j, N)

    def index(self, phi: ArrayLike) -> NDArray[np.int64]:
        """Lifted step index of direction(s) ``phi`` (a boundary belongs to the
        step on its right)."""
        C = self.circumference
        a = np.asarray(phi, dtype=np.float64)
        w = np.floor((a - self.lower[0]) / C)
        r = a - w * C
        j = np.searchsorted(np.asarray(self.lower), r, side="right") - 1
        return (j + self.n_steps * w).astype(np.int64)

    def __call__(self, phi: ArrayLike) -> NDArray[np.float64]:
        """Image of ``phi`` in ``[0, circumference)``."""
        return np.asarray(np.mod(self.lifted_value(self.index(phi)), self.circumference))

    def symmetry_order(self, tol: Tolerance = DEFAULT_TOLERANCE) -> int:
        """The largest ``q`` such that the map commutes with rotation by
        ``circumference / q``."""
        N = self.n_steps
        C = self.circumference
        for q in range(N, 1, -1):
            if N % q:
                continue
            m = N // q
            ok = True
            for arr in (self.lower, self.value):
                a = np.asarray(arr)
                shifted = np.roll(a, -m)
                shifted[N - m:] += C
                if not np.all(np.abs(shifted - a - C / q) <= tol.symmetry):
                    ok = False
                    break
            if ok:
                return q
        return 1

    def quotient(self, tol: Tolerance = DEFAULT_TOLERANCE) -> tuple[StepMap, int]:
        """The map on one period (circumference ``C / q``) and ``q``."""
        q = self.symmetry_order(tol)
        if q == 1:
            return self, 1
        m = self.n_steps // q
        return StepMap(readonly(self.lower[:m]), readonly(self.upper[:m]), readonly(self.value[:m]),
                       self.circumference / q), q


def push_grasp_function(part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> StepMap:
    """The push-grasp function ``H = S o P`` on the 2*pi circle (module docstring).

    Jaw 1, with contact direction ``phi``, pushes the part until it settles in
    ``P(phi)`` (spec 2.2.1); then jaw 2 closes and the squeeze takes the part
    to the squeeze-stable orientation ``S(P(phi))`` (Goldberg 1993), lifted to
    the 2*pi circle so that jaw 1 stays the pushing jaw.  The steps of ``H``
    are unions of consecutive push steps with the same image.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> tri = Part.from_vertices([[0, 0], [4, 0], [1, 2]])
    >>> H = push_grasp_function(tri)
    >>> [round(float(x), 4) for x in H.states]
    [1.5708, 4.1244, 5.8195]
    >>> H.symmetry_order()
    1
    """
    P = push_function(part, tol)
    S2 = on_full_circle(squeeze_function(part, tol))
    J = S2.index(np.asarray(P.stable))  # lifted squeeze step of each push-stable orientation
    vals = np.asarray(S2.stable)[np.mod(J, S2.n_stable)] + S2.circumference * np.floor_divide(
        J, S2.n_stable)
    lower = np.asarray(P.lower)
    N2 = S2.n_stable
    # runs of consecutive push steps with the same squeeze image (same lifted index)
    starts = [0] + [j for j in range(1, len(J)) if J[j] != J[j - 1]]
    lo = lower[starts].astype(np.float64)
    if len(starts) > 1 and J[-1] == J[0] + N2:
        # the last run continues into the first one (next turn): one step
        lo[0] = lower[starts[-1]] - TWO_PI
        starts, lo = starts[:-1], lo[:-1]
    up = np.append(lo[1:], lo[0] + TWO_PI)
    return StepMap(readonly(lo), readonly(up), readonly(vals[starts]), TWO_PI)
