"""Push mechanics of planar parts (spec 2.1-2.2).

Quasi-static, frictionless pushing by a straight jaw: the part rotates in the
direction in which its radius function decreases and settles on a stable edge,
the local minimum of the radius function (spec 2.2.1).  The result is the
*push function*, a :class:`~partfeeder.mechanics.steps.StepFunction`.
"""

from __future__ import annotations

import math

import numpy as np

from partfeeder.arrays import readonly
from partfeeder.errors import InvalidInput
from partfeeder.geometry.part import Part
from partfeeder.mechanics.steps import StepFunction
from partfeeder.tolerance import DEFAULT_TOLERANCE, ROUNDING, Tolerance

__all__ = [
    "push_function", "edge_contact_directions", "vertex_max_directions", "half_steps",
    "edge_feet", "edge_classes", "SCALAR_MAX_VERTICES",
]

#: hulls of at most this many vertices are classified and turned into a step
#: function on Python floats (:func:`edge_classes`, :func:`push_function`):
#: numpy's cost per call exceeds the arithmetic there; the results are the
#: same (the tests compare both paths)
SCALAR_MAX_VERTICES = 64

_EPS = float(np.finfo(np.float64).eps)


def edge_contact_directions(part: Part) -> np.ndarray:
    """Contact direction (inward normal angle, in ``[0, 2*pi)``) of each hull
    edge ``(hull[k], hull[k+1])`` (read-only; the last few parts' are
    remembered: the push functions and the simulators ask for the same)."""
    key = (id(part), "theta")
    hit = _CLASSES.get(key)
    if hit is not None and hit[0] is part:
        return hit[1]
    h = np.asarray(part.hull)
    d = np.concatenate([h[1:], h[:1]]) - h  # (np.roll costs more than the arithmetic)
    out = np.mod(np.arctan2(d[:, 0], -d[:, 1]), 2 * math.pi)
    out.setflags(write=False)
    _remember(key, part, out)
    return out


def vertex_max_directions(part: Part, offset: float = 0.0) -> np.ndarray:
    """Direction from each hull vertex to the centre of mass, rotated back by
    ``offset``, in ``[0, 2*pi)``: where the radius function of the vertex
    peaks (spec 2.2.1), in contact directions of the jaw."""
    rel = part.hull_to_com  # accurate wherever the part is (not c - h in floats)
    return np.mod(np.arctan2(rel[:, 1], rel[:, 0]) - offset, 2 * math.pi)


def half_steps(part: Part, offset: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The signed half-steps ``(left, right)`` of every hull edge (radians).

    ``left[e]`` is the angle from the maximum at the edge's first vertex to
    the edge's contact direction, ``right[e]`` from the contact direction to
    the maximum at its second vertex (spec 2.2.1): the edge is stable in the
    exact model iff both are positive, i.e. the centre of mass projects
    strictly inside it along the (rotated) push direction.
    """
    theta = edge_contact_directions(part)
    beta = vertex_max_directions(part, offset)
    left = np.mod(theta - beta + math.pi, 2 * math.pi) - math.pi
    right = np.mod(np.roll(beta, -1) - theta + math.pi, 2 * math.pi) - math.pi
    return left, right


def _exact_side(c: tuple, a: np.ndarray, b: np.ndarray, u: np.ndarray | None,
                end: int) -> int:
    """Exact sign of the centre of mass's parameter ``t`` (``end = 0``) or of
    ``t - 1`` (``end = 1``) along edge ``a -> b``, in rational arithmetic on
    the floats (``c`` the exact centre of mass, ``u`` the push direction,
    ``None`` for the perpendicular)."""
    from fractions import Fraction

    cx, cy = c
    ax, ay = Fraction(float(a[0])), Fraction(float(a[1]))
    bx, by = Fraction(float(b[0])), Fraction(float(b[1]))
    px, py = (cx - ax, cy - ay) if end == 0 else (cx - bx, cy - by)
    dx, dy = bx - ax, by - ay
    if u is None:
        val = px * dx + py * dy
    else:
        ux, uy = Fraction(float(u[0])), Fraction(float(u[1]))
        den = dx * uy - dy * ux
        val = (px * uy - py * ux) * (1 if den > 0 else -1)
    return (val > 0) - (val < 0)


def edge_feet(part: Part, offset: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Where the centre of mass projects onto every hull edge, and its side.

    ``t[e]`` is the parameter along edge ``e`` (``0`` at its first vertex,
    ``1`` at its second) of the point where the line through the centre of
    mass along the push direction (the contact direction rotated by
    ``offset``) meets the edge line; ``side[e]`` is ``-1`` when ``t <= 0``,
    ``+1`` when ``t >= 1`` and ``0`` when ``0 < t < 1``, decided *exactly*
    (rational arithmetic on the floats and the exact centre of mass,
    :attr:`~partfeeder.geometry.part.Part.exact_center_of_mass`) wherever the
    float ``t`` is within its rounding error bound of ``0`` or ``1``.  Without offset the
    projection is the exact perpendicular foot.
    """
    h = np.asarray(part.hull)
    c = np.asarray(part.center_of_mass)
    nxt = np.roll(h, -1, axis=0)
    d = nxt - h
    rel = c - h
    L = np.hypot(d[:, 0], d[:, 1])
    u: np.ndarray | None = None
    if offset == 0.0:
        t = np.einsum("ij,ij->i", rel, d) / (L * L)
    else:
        theta = edge_contact_directions(part)
        u = np.stack([np.cos(theta + offset), np.sin(theta + offset)], axis=1)
        cr = d[:, 0] * u[:, 1] - d[:, 1] * u[:, 0]
        t = (rel[:, 0] * u[:, 1] - rel[:, 1] * u[:, 0]) / cr
        L = np.abs(cr)
    # rounding error bound of t: the differences c - h and h' - h carry about
    # one ulp of the coordinates' magnitude each (generous factor 1e3)
    mag = np.max(np.abs(h), axis=1) + np.max(np.abs(nxt), axis=1) + float(np.max(np.abs(c)))
    band = 1e3 * np.finfo(np.float64).eps * (mag / L) * (1.0 + np.abs(t)) + ROUNDING
    side = np.where(t <= 0, -1, np.where(t >= 1, 1, 0)).astype(np.int64)
    close = np.flatnonzero((np.abs(t) <= band) | (np.abs(t - 1) <= band))
    ce = part.exact_center_of_mass if len(close) else None
    for k in close:
        uk = None if u is None else u[k]
        if _exact_side(ce, h[k], nxt[k], uk, 0) <= 0:  # type: ignore[arg-type]
            side[k] = -1
        elif _exact_side(ce, h[k], nxt[k], uk, 1) >= 0:  # type: ignore[arg-type]
            side[k] = 1
        else:
            side[k] = 0
    return t, side


def edge_classes(part: Part, tol: Tolerance = DEFAULT_TOLERANCE, *,
                 offset: float = 0.0) -> np.ndarray:
    """Where a part resting on each hull edge goes: ``0`` it stays (stable),
    ``-1`` it rolls back over the edge's first vertex onto the previous edge,
    ``+1`` it rolls forward onto the next edge.

    The one stability predicate of partfeeder, shared by the planner's push
    function (:func:`push_function`) and the exact simulator
    (:func:`partfeeder.simulation.push.simulate_push`), so that the two can
    never disagree.  It is Mason's rule (spec 2.1.2) decided exactly
    (:func:`edge_feet`): an edge is stable iff the centre of mass projects
    *strictly* inside it; a projection exactly onto an end point is a
    meta-stable equilibrium (spec 2.2.3) and rolls on.  There is no tolerance
    band in which floating point and the exact model could disagree.  Where
    cleaning could have decided it (the foot within
    :meth:`~partfeeder.tolerance.Tolerance.cleaning_band` of an end point),
    the rule is decided on the input polygon, exactly
    (:mod:`partfeeder.mechanics.source`).  An edge
    that is stable by a hair has a tiny basin, which no plan relies on (every
    action keeps ``tol.margin`` from the basin boundaries).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> edge_classes(Part.from_vertices([[0, 0], [4, 0], [5, 1]])).tolist()
    [0, -1, 0]
    """
    key = (id(part), (float(offset), id(tol)))
    hit = _CLASSES.get(key)
    if hit is not None and hit[0] is part:
        return hit[1]
    side = None
    if len(part.hull) <= SCALAR_MAX_VERTICES:
        side = _scalar_sides(part, offset, tol)
    if side is None:
        t, side = edge_feet(part, offset)
        if offset == 0.0 and part.source_vertices is not None:
            # close calls that cleaning could have decided: on the input polygon
            from partfeeder.mechanics.source import close_calls, decide_on_source

            close = close_calls(part, t, tol)
            if len(close):
                side = decide_on_source(part, side, close, edge_contact_directions(part))
    side.setflags(write=False)
    _remember(key, part, side)
    return side


#: the last few parts' edge contact directions and edge classes per offset
#: (read-only): the design's push functions and the verification's simulators
#: ask for the same ones; the part is kept in the entry, so its ``id`` stays valid
_CLASSES: dict[tuple[int, object], tuple[Part, np.ndarray]] = {}
_CLASSES_SIZE = 24


def _remember(key: tuple[int, object], part: Part, value: np.ndarray) -> None:
    if len(_CLASSES) >= _CLASSES_SIZE:
        _CLASSES.pop(next(iter(_CLASSES)))
    _CLASSES[key] = (part, value)


def _scalar_sides(part: Part, offset: float,
                  tol: Tolerance = DEFAULT_TOLERANCE) -> np.ndarray | None:
    """``edge_feet(part, offset)[1]`` on Python floats (small hulls), with the
    close calls of cleaning decided on the input polygon as
    :func:`edge_classes` decides them on the array path
    (:func:`partfeeder.mechanics.source.close_calls`, the same band).

    Only the side enters the result, and it is decided outside a rounding-error
    band around ``t = 0`` and ``t = 1`` (where an error far below the band
    cannot change it) and exactly inside it, so the few ulps by which these
    operations may differ from the array ones cannot change a side.  ``None``
    when a division by zero needs the array path's IEEE semantics."""
    h = part.hull.tolist()
    cx, cy = part.center_of_mass.tolist()
    n = len(h)
    absc = max(abs(cx), abs(cy))
    theta = edge_contact_directions(part).tolist() if offset != 0.0 else None
    side: list[int] = []
    close: list[int] = []
    cleaned: list[int] = []
    clean = offset == 0.0 and part.source_vertices is not None
    if clean:
        rel = part.hull_to_com.tolist()
        reach = [math.hypot(x, y) for x, y in rel]
        xs, ys = [p[0] for p in h], [p[1] for p in h]
        e = tol.length * max(max(xs) - min(xs), max(ys) - min(ys))
    # per vertex, max(|x|, |y|) (each edge takes those of its two ends)
    big = [max(abs(x), abs(y)) for x, y in h]
    band0 = 1e3 * _EPS
    hypot = math.hypot
    try:
        for k in range(n):
            k1 = k + 1 if k + 1 < n else 0
            ax, ay = h[k]
            bx, by = h[k1]
            dx, dy = bx - ax, by - ay
            rx, ry = cx - ax, cy - ay
            if theta is None:
                L = hypot(dx, dy)
                t = (rx * dx + ry * dy) / (L * L)
            else:
                ux, uy = math.cos(theta[k] + offset), math.sin(theta[k] + offset)
                cr = dx * uy - dy * ux
                t = (rx * uy - ry * ux) / cr
                L = abs(cr)
            mag = big[k] + big[k1] + absc
            band = band0 * (mag / L) * (1.0 + abs(t)) + ROUNDING
            side.append(-1 if t <= 0 else 1 if t >= 1 else 0)
            if abs(t) <= band or abs(t - 1) <= band:
                close.append(k)
            if clean:  # Tolerance.cleaning_band at both end points, on floats
                f = 4.0 * e / max(L, e)
                if (abs(t) * L <= 4.0 * e + f * reach[k]
                        or abs(t - 1) * L <= 4.0 * e + f * reach[k1]):
                    cleaned.append(k)
    except ZeroDivisionError:
        return None
    if close:
        ce = part.exact_center_of_mass
        u = None
        if theta is not None:  # the exact test takes the push direction's floats: numpy's
            th = edge_contact_directions(part)
            u = np.stack([np.cos(th + offset), np.sin(th + offset)], axis=1)
        for k in close:
            a, b = h[k], h[(k + 1) % n]
            uk = None if u is None else u[k]
            if _exact_side(ce, a, b, uk, 0) <= 0:  # type: ignore[arg-type]
                side[k] = -1
            elif _exact_side(ce, a, b, uk, 1) >= 0:  # type: ignore[arg-type]
                side[k] = 1
            else:
                side[k] = 0
    out = np.array(side, dtype=np.int64)
    if cleaned:
        from partfeeder.mechanics.source import decide_on_source

        out = decide_on_source(part, out, np.array(cleaned, dtype=np.int64),
                               edge_contact_directions(part))
    return out


def _step_function(stable: list[float], lower: list[float]) -> StepFunction:
    """``StepFunction.from_steps(stable, lower, merge=False)`` on Python
    floats (the same operations: ``%`` is numpy's ``mod`` on floats, a stable
    sort is ``argsort(kind="stable")``), for the few steps of a small part."""
    C = float(2 * math.pi)
    if not stable or len(stable) != len(lower):
        raise InvalidInput("a step function needs as many lower boundaries as stable values")
    s = [x % C for x in stable]
    lo = [x - (x - y) % C for x, y in zip(s, lower, strict=True)]
    order = sorted(range(len(s)), key=s.__getitem__)
    s = [s[i] for i in order]
    lo = [lo[i] for i in order]
    up = lo[1:] + [lo[0] + C]
    if not all(a < x < b for a, x, b in zip(lo, s, up, strict=True)):
        raise InvalidInput("step boundaries do not interleave with the stable orientations")
    return StepFunction(readonly(s), readonly(lo), readonly(up), C)


def push_function(
    part: Part, tol: Tolerance = DEFAULT_TOLERANCE, *, offset: float = 0.0
) -> StepFunction:
    """The push function of a part (spec 2.2.1), in O(n) time after the hull.

    Stable orientations are the contact directions of hull edges onto which the
    perpendicular projection of the centre of mass falls strictly inside; step
    boundaries are the directions from a hull vertex to the centre of mass
    where that direction lies strictly between the normals of the vertex's
    edges (local maxima of the radius function).

    Degenerate input: an edge onto whose end point the centre of mass
    projects exactly is *meta-stable* (spec 2.2.3) and not stable; the test is
    exact (:func:`edge_classes`, shared with the simulator).

    Parameters
    ----------
    part : Part
    tol : Tolerance
    offset : float
        Added to the push direction before classification: ``offset = +theta``
        models a jaw whose effective push direction is rotated by ``theta``
        (used for fences with friction, spec 3.6).  The returned function is in
        contact directions of the *jaw*.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> sq = Part.from_vertices([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> f = push_function(sq)
    >>> [round(float(x), 6) for x in f.stable]
    [0.0, 1.570796, 3.141593, 4.712389]
    >>> round(f.period(), 6)
    1.570796
    """
    # Python floats and ints (``tolist``: the same values), one pass
    theta: list[float] = edge_contact_directions(part).tolist()
    beta: list[float] = vertex_max_directions(part, offset).tolist()
    cls: list[int] = edge_classes(part, tol, offset=offset).tolist()
    n = len(theta)
    two_pi = 2 * math.pi
    events: list[tuple[float, int]] = []  # (angle, +1 stable / -1 max)
    for k in range(n):
        if cls[k] == 0:
            events.append((theta[k], 1))
        # vertex k (between edge k-1 and edge k) is an unstable equilibrium iff
        # edge k-1 does not roll over it and edge k does not roll back over it
        if cls[k - 1] <= 0 and cls[k] >= 0:
            # beta lies in the vertex's normal cone (theta_prev, theta); lift it there
            # (strictly: a hair, far below every planning margin, keeps the
            # maximum apart from the stable directions of the two edges)
            a0 = theta[k - 1]
            span = (theta[k] - a0) % two_pi
            hair = min(span / 3.0, 1e-14)
            b = a0 + min(max((beta[k] - a0) % two_pi, hair), span - hair)
            events.append((b % two_pi, -1))
    events.sort()
    kinds = [e[1] for e in events]
    # rotate so that the list starts with a maximum
    first_max = kinds.index(-1)
    events = events[first_max:] + [(a + two_pi, k) for a, k in events[:first_max]]
    stable, lower = [], []
    last_max = None
    for a, kind in events:
        if kind == -1:
            last_max = a
        else:
            assert last_max is not None
            stable.append(a)
            lower.append(last_max)
    # the meta-stable edges are already gone (edge_classes): merging again on
    # the rounded differences could disagree with the simulator
    if len(stable) <= SCALAR_MAX_VERTICES:
        return _step_function(stable, lower)
    return StepFunction.from_steps(stable, lower, tol=tol, merge=False)
