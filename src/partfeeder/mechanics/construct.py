"""From a push function to a part (spec 2.2.3, Theorem 2.8).

:func:`part_from_step_function` builds a convex polygon whose push function is
a given step function with non-zero half-steps: every step boundary becomes a
vertex (a local maximum of the radius function), every stable orientation an
edge onto which the centre of mass projects strictly inside (a local minimum),
and each half-step a convex chain of vertices along which the radius function
increases strictly from the edge to the vertex, so that it has no other
extrema.

The construction follows the spec's proof with two changes that keep the
polygon small (the proof uses one global pair of radii, which for a step
function with one short half-step needs ``O((phi / gamma)^2)`` vertices on
every other half-step):

* each extremum gets its own radius (log-radii chosen so that every half-step
  of length ``phi`` changes the radius by a factor within its feasible range
  ``(1, 1/cos phi)``);
* each chain is a discrete logarithmic spiral about the centre of mass: ``m``
  vertices at equal angular steps ``eps`` whose radius grows by
  ``g = cos(beta) / cos(beta + eps)`` per step.  Then the perpendicular from
  the centre of mass onto every chain segment falls outside the segment on
  the side of the smaller radius (the spec's condition ``r / r' < cos eps``),
  and the segment normals turn monotonically (convexity).  ``m`` is the
  smallest number of steps that allows it.

Angles: a vertex is placed on the *ray* ``psi`` when the direction from the
vertex to the centre of mass is ``psi``; this is the contact direction at
which its radius function ``rho * cos(phi - psi)`` peaks (docs/formats.md:
contact direction = inward normal of the jaw).

:func:`worst_case_part` builds Chen and Ierardi style parts (spec 2.2.2) whose
shortest push plans need a number of pushes linear in the number of stable
orientations.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from partfeeder.angles import TWO_PI
from partfeeder.errors import InvalidInput
from partfeeder.geometry.part import Part
from partfeeder.mechanics.steps import StepFunction
from partfeeder.tolerance import DEFAULT_TOLERANCE, ROUNDING, Tolerance

__all__ = ["part_from_step_function", "worst_case_step_function", "worst_case_part"]


#: half-steps longer than this are treated as this long when choosing radii
#: (any cap below pi/2 keeps every chain well inside its feasible range)
_PHI_CAP = 1.0


def _capacity(phi: NDArray[np.float64]) -> NDArray[np.float64]:
    """Largest log-ratio of radii a half-step of length ``phi`` admits,
    ``-ln cos phi`` (spec 2.2.3: a vertex at radius ``R`` forces every
    supporting line within ``phi`` of its ray to lie at least ``R cos phi``
    from the centre of mass), with ``phi`` capped at ``_PHI_CAP``."""
    return -np.log(np.cos(np.minimum(phi, _PHI_CAP)))


class _TooFine(Exception):
    """A chain would need more than the allowed number of vertices."""

    def __init__(self, m: int) -> None:
        super().__init__(m)
        self.m = m


def _chain(
    phi: float, growth: float, max_steps: int = 1 << 40
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One rising half-step, relative to its stable orientation.

    The stable edge lies on the line at distance ``d = 1`` with normal ray
    ``0``; the maximum vertex is on ray ``phi`` at radius ``exp(growth)``.
    Returns the rays (``t_0 < ... < t_m = phi``) and radii of the edge's end
    point ``t_0`` and of the chain up to and including the maximum.
    """
    # the edge's end point: on the edge line, taking half of the log-growth
    t0 = math.acos(math.exp(-growth / 2.0))
    rho0 = 1.0 / math.cos(t0)
    rest = growth - math.log(rho0)  # = growth / 2
    span = phi - t0

    def log_g(m: int, beta: float) -> float:
        eps = span / m
        return m * (math.log(math.cos(beta)) - math.log(math.cos(beta + eps)))

    def flat_enough(m: int) -> bool:
        # with beta -> 0 the chain grows by at least m * -ln cos(eps); keep that
        # below half the growth so that beta (the margin) stays substantial
        eps = span / m
        return eps < math.pi / 2 and m * -math.log(math.cos(eps)) <= rest / 2.0

    lo_m, hi_m = 1, 2
    while not flat_enough(hi_m):
        hi_m *= 2
        if hi_m > max_steps:
            raise _TooFine(hi_m)
    while lo_m < hi_m:  # smallest m that is flat enough (monotone in m)
        mid_m = (lo_m + hi_m) // 2
        if flat_enough(mid_m):
            hi_m = mid_m
        else:
            lo_m = mid_m + 1
    m = hi_m
    while True:  # a steep enough beta < t0 exists for all m (module docstring)
        eps = span / m
        hi = min(t0, math.pi / 2 - eps) * (1.0 - 1e-3)
        if log_g(m, hi) > rest:
            break
        m += 1  # pragma: no cover
    lo = 0.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if log_g(m, mid) < rest:
            lo = mid
        else:
            hi = mid
    beta = 0.5 * (lo + hi)
    g = math.cos(beta) / math.cos(beta + eps)
    t = t0 + eps * np.arange(m + 1, dtype=np.float64)
    rho = rho0 * g ** np.arange(m + 1, dtype=np.float64)
    t[-1] = phi
    rho[-1] = math.exp(growth)
    return t, rho


def _share(cap: NDArray[np.float64], phi: NDArray[np.float64], total: float) -> NDArray[np.float64]:
    """``min(cap, mu * phi)`` with ``mu`` such that the sum is ``total``
    (``total <= cap.sum()``): the number of chain vertices, about
    ``phi^2 / growth`` per half-step, is then smallest (water filling)."""
    lo, hi = 0.0, float(np.max(cap / phi))
    for _ in range(200):
        mu = 0.5 * (lo + hi)
        if float(np.minimum(cap, mu * phi).sum()) < total:
            lo = mu
        else:
            hi = mu
    out = np.minimum(cap, hi * phi)
    return out * (total / float(out.sum()))


def part_from_step_function(
    f: StepFunction,
    *,
    radius: float = 1.0,
    name: str = "constructed",
    max_vertices: int = 20000,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> Part:
    """A convex polygon whose push function is ``f`` (spec Theorem 2.8).

    Parameters
    ----------
    f : StepFunction
        A push function on the full circle (``circumference == 2*pi``) whose
        left and right environments (half-steps) are all longer than
        ``tol.angle``.
    radius : float
        Distance from the centre of mass to the farthest vertex.
    name : str
    max_vertices : int
        Refuse step functions whose polygon would need more vertices (a step
        function whose left environments are all much shorter than its right
        ones, or the reverse, needs many: see the module docstring).
    tol : Tolerance

    Returns
    -------
    Part
        Convex, with its centre of mass given explicitly at the origin (the
        construction places vertices relative to it; it is not the polygon's
        area centroid).  ``push_function(part)`` has the stable orientations
        and step boundaries of ``f`` to rounding error.

    Raises
    ------
    InvalidInput
        A zero-length half-step (no convex part has such a push function,
        spec 2.2.3), a circumference other than ``2*pi``, a bad ``radius``,
        or more than ``max_vertices`` vertices needed.

    Examples
    --------
    >>> from partfeeder.mechanics.push import push_function
    >>> f = StepFunction.from_steps([0.5, 2.0, 4.0], [0.2, 1.0, 3.0])
    >>> p = part_from_step_function(f)
    >>> g = push_function(p)
    >>> np.allclose(g.stable, f.stable), np.allclose(g.lower, f.lower)
    (True, True)
    >>> p.center_of_mass.tolist(), p.is_convex
    ([0.0, 0.0], True)
    """
    if not math.isclose(f.circumference, TWO_PI, rel_tol=ROUNDING):
        raise InvalidInput(
            f"a part realises push functions on the full circle (2*pi), not {f.circumference!r}"
        )
    if not (math.isfinite(radius) and radius > 0):
        raise InvalidInput(f"radius must be a positive number, got {radius!r}")
    s = np.asarray(f.stable, dtype=np.float64)
    left = np.asarray(f.left_environments, dtype=np.float64)
    right = np.asarray(f.right_environments, dtype=np.float64)
    if np.any(left <= tol.angle) or np.any(right <= tol.angle):
        j = int(np.argmin(np.minimum(left, right)))
        raise InvalidInput(
            f"step function has a zero-length half-step at stable orientation {s[j]:.6g}: "
            "no polygon has this push function (spec Theorem 2.8)"
        )
    # log-radius changes: the side (left or right half-steps) with the smaller
    # total capacity takes half of every capacity; the other side must change
    # the radius by the same total (the polygon closes) and shares it in
    # proportion to the half-step lengths, which minimises the vertex count
    fall, rise = 0.5 * _capacity(left), 0.5 * _capacity(right)
    if fall.sum() > rise.sum():
        fall = _share(fall, left, float(rise.sum()))
    else:
        rise = _share(rise, right, float(fall.sum()))
    # log radius of every maximum (the one before stable j) and of every edge
    x_max = np.concatenate([[0.0], np.cumsum(rise - fall)])[:-1]
    x_min = x_max - fall
    top = float(x_max.max())
    rays: list[NDArray[np.float64]] = []
    rads: list[NDArray[np.float64]] = []
    def too_many(count: int) -> InvalidInput:
        return InvalidInput(
            f"the polygon for this step function needs at least {count} vertices "
            f"(more than max_vertices={max_vertices}): its left and right environments "
            "are very unbalanced"
        )

    for j in range(len(s)):
        d = math.exp(x_min[j] - top)
        try:
            tl, rl = _chain(float(left[j]), float(fall[j]), max_vertices)
            tr, rr = _chain(float(right[j]), float(rise[j]), max_vertices)
        except _TooFine as exc:
            raise too_many(exc.m) from None
        # left chain from the maximum down to the edge's left end point, then
        # the right chain up to (excluding) the next maximum
        rays.append(np.concatenate([s[j] - tl[::-1], s[j] + tr[:-1]]))
        rads.append(d * np.concatenate([rl[::-1], rr[:-1]]))
    ray = np.concatenate(rays)
    rad = np.concatenate(rads)
    if len(ray) > max_vertices:
        raise too_many(len(ray))
    scale = radius / float(rad.max())
    v = -scale * rad[:, None] * np.c_[np.cos(ray), np.sin(ray)]
    part = Part.from_vertices(v, name=name, center_of_mass=[0.0, 0.0], tol=tol)
    # the chains can be so flat that cleaning merges vertices (half-steps of a
    # few 1e-5 rad): check the result rather than return a wrong part
    from partfeeder.mechanics.push import push_function

    g = push_function(part, tol)
    ok = g.n_stable == f.n_stable and all(
        float(np.max(np.abs(np.mod(a - b + math.pi, TWO_PI) - math.pi))) <= tol.margin
        for a, b in ((g.stable, f.stable), (g.lower, f.lower))
    )
    if not ok:
        shortest = float(min(left.min(), right.min()))
        raise InvalidInput(
            "this step function cannot be realised in floating point: some half-steps are "
            f"too short relative to the others (shortest {shortest:.3g} rad)"
        )
    return part


def worst_case_step_function(n: int, spread: float = 0.2) -> StepFunction:
    """A step function with ``n`` nearly equal steps and one unique longest
    step (spec 2.2.2, Chen and Ierardi's lower bound).

    Step ``j`` has width proportional to ``1 + spread * j / n`` and its stable
    orientation in the middle.  Each push can shorten the interval of
    possible orientations by only about one step, so a shortest push plan
    needs a number of pushes that grows linearly with ``n``.

    Examples
    --------
    >>> f = worst_case_step_function(5)
    >>> f.n_stable, f.symmetry_order()
    (5, 1)
    """
    if int(n) != n or n < 2:
        raise InvalidInput(f"a worst-case step function needs n >= 2 steps, got {n!r}")
    if not 0.0 < spread < 1.0:
        raise InvalidInput(f"spread must be in (0, 1), got {spread!r}")
    w = 1.0 + spread * np.arange(n) / n
    w *= TWO_PI / w.sum()
    lower = np.concatenate([[0.0], np.cumsum(w)[:-1]])
    return StepFunction.from_steps(lower + w / 2, lower)


def worst_case_part(n: int, spread: float = 0.2, *, radius: float = 1.0) -> Part:
    """A convex part realising :func:`worst_case_step_function` (Theorem 2.8).

    Examples
    --------
    >>> from partfeeder.feeders.jaw import plan_push
    >>> plan_push(worst_case_part(6)).plan.length >= 6
    True
    """
    return part_from_step_function(worst_case_step_function(n, spread), radius=radius,
                                   name=f"worst-case-{n}")
