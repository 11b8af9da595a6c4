"""Exact quasi-static simulation of frictionless squeezing and push-grasping.

Independent of :mod:`partfeeder.mechanics.squeeze` (it never builds a step
function): it follows the jaws around the part contact by contact, like a
pair of rotating calipers.  At jaw orientation ``theta`` (contact direction of
jaw 1) jaw 1 touches the hull vertex whose normal cone contains ``theta`` and
jaw 2 the one whose cone contains ``theta + pi``; the opening is
``d = D . u(theta)`` for their chord ``D``, whose slope is
``-|D| sin(theta - beta)``.  The part turns in the direction in which the
opening decreases (Goldberg 1993) up to the next orientation at which an edge
lies flush on a jaw; there the next pair of vertices takes over, and the part
stops when the opening would increase on both sides (a local minimum).  A
slope within ``tol.angle`` of zero at such a breakpoint does not stop the part
(second order: the opening still decreases), matching the treatment in
:mod:`partfeeder.mechanics.squeeze`; a move back to a breakpoint already
passed (a piece shorter than ``tol.angle`` with both slopes zero to within
it) stops the part there.

A push-grasp (Goldberg 1993, after Brost) is
:func:`partfeeder.simulation.push.simulate_push` by jaw 1 followed by a
squeeze from the orientation the push leaves.

:func:`simulate_squeeze` is the reference, O(n) per move;
:class:`SqueezeSimulator` makes the same moves with binary searches and
remembers where each breakpoint ends, vectorised over the initial
orientations (checked against the reference in the tests).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.angles import TWO_PI
from partfeeder.geometry.part import Part
from partfeeder.mechanics.push import edge_contact_directions
from partfeeder.simulation.push import (
    VERIFY_RANDOM_STARTS,
    PushSimulation,
    PushSimulator,
    _wrap,
    simulate_plan,
    simulate_push,
)
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "simulate_squeeze", "simulate_push_grasp", "SqueezeSimulator", "PushGraspSimulator",
    "simulate_grasp_plan",
]



def _cone(theta: np.ndarray, phi: float, tol: Tolerance) -> tuple[int, int]:
    """Hull vertices touched by a jaw with contact direction ``phi``: the one
    just left and just right of ``phi`` (equal unless an edge lies flush)."""
    n = len(theta)
    for k in range(n):
        if abs(math.remainder(phi - float(theta[k]), TWO_PI)) <= tol.angle:
            return k, (k + 1) % n  # edge k flush: vertex k on the left, k+1 on the right
    for k in range(n):
        lo, hi = float(theta[k - 1]), float(theta[k])
        if 0 < (phi - lo) % TWO_PI < (hi - lo) % TWO_PI:
            return k, k
    raise RuntimeError("no supporting vertex")  # pragma: no cover


def _move(
    h: np.ndarray, theta: np.ndarray, phi: float, tol: Tolerance,
    cone: Callable[[float], tuple[int, int]],
) -> float | None:
    """One move of the calipers from jaw-1 contact direction ``phi``: the next
    breakpoint the part turns to, or ``None`` where it stays (module docstring)."""
    i_l, i_r = cone(phi)
    j_l, j_r = cone((phi + math.pi) % TWO_PI)
    d_l = h[j_l] - h[i_l]
    d_r = h[j_r] - h[i_r]
    beta_l = math.atan2(d_l[1], d_l[0])
    beta_r = math.atan2(d_r[1], d_r[0])
    down_right = math.remainder(phi - beta_r, TWO_PI) > tol.angle  # slope < 0 on the right
    down_left = math.remainder(beta_l - phi, TWO_PI) > tol.angle  # slope > 0 on the left
    flush_r = abs(math.remainder(phi - beta_r, TWO_PI)) <= tol.angle
    flush_l = abs(math.remainder(beta_l - phi, TWO_PI)) <= tol.angle
    at_break = (i_l != i_r) or (j_l != j_r)
    if at_break and not down_right and not down_left:
        # a zero slope on one side is second order: keep rolling that way
        if flush_r and not flush_l:
            down_right = True
        elif flush_l and not flush_r:
            down_left = True
    if down_right:
        # next breakpoint to the right: end of jaw 1's or jaw 2's cone
        a1 = float(theta[i_r]) % TWO_PI
        a2 = (float(theta[j_r]) - math.pi) % TWO_PI
        da1 = (a1 - phi) % TWO_PI
        da2 = (a2 - phi) % TWO_PI
        return a1 if da1 <= da2 else a2
    if down_left:
        a1 = float(theta[i_l - 1]) % TWO_PI
        a2 = (float(theta[j_l - 1]) - math.pi) % TWO_PI
        da1 = (phi - a1) % TWO_PI
        da2 = (phi - a2) % TWO_PI
        return a1 if da1 <= da2 else a2
    return None


def simulate_squeeze(part: Part, phi: float, tol: Tolerance = DEFAULT_TOLERANCE) -> float:
    """Final jaw-1 contact direction (in ``[0, 2*pi)``) after squeezing
    ``part`` from jaw-1 contact direction ``phi``.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> r = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> round(simulate_squeeze(r, 1.0), 6), round(simulate_squeeze(r, 0.2), 6)
    (1.570796, 0.0)
    """
    h = np.asarray(part.hull)
    theta = edge_contact_directions(part)
    n = len(h)
    phi = phi % TWO_PI

    def cone(a: float) -> tuple[int, int]:
        return _cone(theta, a, tol)

    seen: set[float] = set()
    for _ in range(4 * n + 8):
        nxt = _move(h, theta, phi, tol, cone)
        if nxt is None or nxt in seen:
            # a move back to a breakpoint already passed: the two breakpoints
            # bound a piece shorter than the angular tolerance on which both
            # one-sided slopes are zero to within it; the part stops there
            return float(phi % TWO_PI)
        seen.add(phi)
        phi = nxt
    raise RuntimeError("squeeze simulation did not settle")  # pragma: no cover


class SqueezeSimulator:
    """The exact squeeze model of :func:`simulate_squeeze`, for many initial
    orientations at once: O(log n) per squeeze after the breakpoints it meets.

    A squeeze from inside a cell between breakpoints (where both jaws touch
    one vertex each) makes one move, computed for all starts by binary search
    over the sorted edge normals, to a breakpoint; from there the part's path
    depends only on the breakpoint, so each breakpoint's end is computed once
    (the same moves as :func:`simulate_squeeze`, with a binary-search cone)
    and remembered.  Starts within ``tol.angle`` of a breakpoint take the
    scalar path.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> r = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> [round(float(x), 6) for x in SqueezeSimulator(r)([1.0, 0.2, 3.5])]
    [1.570796, 0.0, 4.712389]
    """

    def __init__(self, part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> None:
        self.h = np.asarray(part.hull, dtype=np.float64)
        self.theta = edge_contact_directions(part)
        self.n = len(self.h)
        self.tol = tol
        self.order = np.argsort(self.theta, kind="stable")
        self.sorted = self.theta[self.order]
        self._srt = self.sorted.tolist()
        self._order = self.order.tolist()
        self.memo: dict[float, float] = {}

    def _cone(self, phi: float) -> tuple[int, int]:
        """:func:`_cone` by binary search (same answer)."""
        n = self.n
        pos = bisect.bisect_left(self._srt, phi)
        hi = self._order[pos % n]
        lo = self._order[(pos - 1) % n]
        flush = [k for k in (lo, hi)
                 if abs(math.remainder(phi - float(self.theta[k]), TWO_PI)) <= self.tol.angle]
        if flush:
            k = min(flush)
            return k, (k + 1) % n
        return hi, hi

    def walk(self, phi: float) -> float:
        """Final direction from ``phi`` (scalar; remembers every breakpoint passed)."""
        phi = phi % TWO_PI
        path: list[float] = []
        out = None
        for _ in range(4 * self.n + 8):
            if phi in self.memo:
                out = self.memo[phi]
                break
            path.append(phi)
            nxt = _move(self.h, self.theta, phi, self.tol, self._cone)
            if nxt is None or nxt in path:  # back to a breakpoint passed: it stops
                out = float(phi % TWO_PI)
                break
            phi = nxt
        if out is None:
            raise RuntimeError("squeeze simulation did not settle")  # pragma: no cover
        for p in path:
            self.memo[p] = out
        return out

    def __call__(self, phi: ArrayLike) -> NDArray[np.float64]:
        """Final jaw-1 contact directions after squeezing from ``phi``."""
        p = np.mod(np.asarray(phi, dtype=np.float64), TWO_PI)
        tol = self.tol.angle
        n, th, h = self.n, self.theta, self.h

        def cone(a: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
            pos = np.searchsorted(self.sorted, a, side="left")
            hi = self.order[pos % n]
            lo = self.order[(pos - 1) % n]
            near = ((np.abs(_wrap(a - th[hi])) <= 2 * tol)
                    | (np.abs(_wrap(a - th[lo])) <= 2 * tol))
            return hi, near

        i, near_i = cone(p)
        q = np.mod(p + math.pi, TWO_PI)
        j, near_j = cone(q)
        D = h[j] - h[i]
        beta = np.arctan2(D[:, 1], D[:, 0])
        x = _wrap(p - beta)
        right = x > tol
        left = -x > tol
        a1r = np.mod(th[i], TWO_PI)
        a2r = np.mod(th[j] - math.pi, TWO_PI)
        nr = np.where(np.mod(a1r - p, TWO_PI) <= np.mod(a2r - p, TWO_PI), a1r, a2r)
        a1l = np.mod(th[(i - 1) % n], TWO_PI)
        a2l = np.mod(th[(j - 1) % n] - math.pi, TWO_PI)
        nl = np.where(np.mod(p - a1l, TWO_PI) <= np.mod(p - a2l, TWO_PI), a1l, a2l)
        out = p.copy()  # neither side goes down: the part stays
        scalar = near_i | near_j | (np.abs(x) <= 2 * tol)
        go = ~scalar & (right | left)
        nxt = np.where(right, nr, nl)[go]
        if len(nxt):
            u, inv = np.unique(nxt, return_inverse=True)
            out[go] = np.array([self.walk(float(b)) for b in u])[inv]
        for k in np.flatnonzero(scalar):
            out[k] = self.walk(float(p[k]))
        return out


class PushGraspSimulator:
    """A push by jaw 1 (:class:`~partfeeder.simulation.push.PushSimulator`)
    followed by a squeeze (:class:`SqueezeSimulator`), vectorised."""

    def __init__(self, part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> None:
        self.push = PushSimulator(part, tol)
        self.squeeze = SqueezeSimulator(part, tol)

    def __call__(self, phi: ArrayLike) -> NDArray[np.float64]:
        return self.squeeze(self.push(phi))


def simulate_push_grasp(part: Part, phi: float, tol: Tolerance = DEFAULT_TOLERANCE) -> float:
    """Final jaw-1 contact direction after a push-grasp from jaw-1 contact
    direction ``phi``: jaw 1 pushes until the part settles, then jaw 2 closes.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> tri = Part.from_vertices([[0, 0], [4, 0], [1, 2]])
    >>> round(simulate_push_grasp(tri, 1.5), 4), round(simulate_push_grasp(tri, 4.0), 4)
    (1.5708, 4.1244)
    """
    return simulate_squeeze(part, simulate_push(part, phi, tol), tol)


def simulate_grasp_plan(
    part: Part,
    kind: str,
    reorientations: list[float],
    period: float,
    expected: float,
    *,
    n_random: int = VERIFY_RANDOM_STARTS,
    seed: int = 0,
    tol: Tolerance = DEFAULT_TOLERANCE,
    unstable: ArrayLike | None = None,
) -> PushSimulation:
    """Run a squeeze (``kind="squeeze"``) or push-grasp plan from every basin
    of its first action and from ``n_random`` random initial orientations.

    ``unstable`` are the basin boundaries of the first action on the 2*pi
    circle; by default the maxima of the diameter function (and, for a
    push-grasp, of the radius function too).  The result counts an initial
    orientation as a success when it ends in ``expected`` modulo ``period``.
    """
    if kind not in ("squeeze", "push-grasp"):
        raise ValueError(f"unknown grasp kind {kind!r}")
    if unstable is None:
        from partfeeder.mechanics.push import push_function
        from partfeeder.mechanics.squeeze import on_full_circle, squeeze_function

        b = [on_full_circle(squeeze_function(part, tol)).unstable]
        if kind == "push-grasp":
            b.append(push_function(part, tol).unstable)
        unstable = np.concatenate(b)
    act = SqueezeSimulator(part, tol) if kind == "squeeze" else PushGraspSimulator(part, tol)
    return simulate_plan(act, reorientations, period, expected, unstable,
                         n_random=n_random, seed=seed)
