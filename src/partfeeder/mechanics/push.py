"""Push mechanics of planar parts (spec 2.1-2.2).

Quasi-static, frictionless pushing by a straight jaw: the part rotates in the
direction in which its radius function decreases and settles on a stable edge,
the local minimum of the radius function (spec 2.2.1).  The result is the
*push function*, a :class:`~partfeeder.mechanics.steps.StepFunction`.
"""

from __future__ import annotations

import math

import numpy as np

from partfeeder.geometry.part import Part
from partfeeder.mechanics.steps import StepFunction
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["push_function", "edge_contact_directions"]


def edge_contact_directions(part: Part) -> np.ndarray:
    """Contact direction (inward normal angle, in ``[0, 2*pi)``) of each hull
    edge ``(hull[k], hull[k+1])``."""
    h = np.asarray(part.hull)
    d = np.concatenate([h[1:], h[:1]]) - h  # (np.roll costs more than the arithmetic)
    return np.mod(np.arctan2(d[:, 0], -d[:, 1]), 2 * math.pi)


def push_function(
    part: Part, tol: Tolerance = DEFAULT_TOLERANCE, *, offset: float = 0.0
) -> StepFunction:
    """The push function of a part (spec 2.2.1), in O(n) time after the hull.

    Stable orientations are the contact directions of hull edges onto which the
    perpendicular projection of the centre of mass falls strictly inside; step
    boundaries are the directions from a hull vertex to the centre of mass
    where that direction lies strictly between the normals of the vertex's
    edges (local maxima of the radius function).

    Degenerate input: an edge whose projection falls within ``tol.angle``
    (relative) of an end point is *meta-stable*; it is treated as unstable and
    merged with the adjacent maximum (see :mod:`partfeeder.tolerance`).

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
    h = np.asarray(part.hull)
    c = np.asarray(part.center_of_mass)
    n = len(h)
    d = np.concatenate([h[1:], h[:1]]) - h
    L2 = np.einsum("ij,ij->i", d, d)
    theta = edge_contact_directions(part)
    # rotate the effective push direction: the contact point that balances is
    # where the line through c along (theta + offset) crosses the edge.
    u = np.stack([np.cos(theta + offset), np.sin(theta + offset)], axis=1)
    # parameter t along edge k where the line c + s*u meets the edge line
    # solve h_k + t d_k = c - s u  ->  t = cross(c - h_k, u) / cross(d_k, u)
    rel = c - h
    cr = d[:, 0] * u[:, 1] - d[:, 1] * u[:, 0]
    t = (rel[:, 0] * u[:, 1] - rel[:, 1] * u[:, 0]) / cr
    eps = tol.angle
    stable_edge = (t > eps) & (t < 1 - eps)
    # vertex k (between edge k-1 and edge k) is an unstable equilibrium iff
    # edge k-1 does not roll over it and edge k does not roll back over it
    t_prev = np.concatenate([t[-1:], t[:-1]])
    is_max = (t_prev < 1 - eps) & (t > eps)
    # the maximum at vertex k: direction (rotated back by offset) from vertex to c
    beta = np.mod(np.arctan2(rel[:, 1], rel[:, 0]) - offset, 2 * math.pi)
    events: list[tuple[float, int]] = []  # (angle, +1 stable / -1 max)
    theta_prev = np.concatenate([theta[-1:], theta[:-1]])
    for k in range(n):
        if stable_edge[k]:
            events.append((float(theta[k]), 1))
        if is_max[k]:
            # beta lies in the vertex's normal cone (theta_prev, theta); lift it there
            a0 = float(theta_prev[k])
            span = (float(theta[k]) - a0) % (2 * math.pi)
            b = a0 + min(max((float(beta[k]) - a0) % (2 * math.pi), 0.0), span)
            events.append((b % (2 * math.pi), -1))
    del L2
    events.sort()
    kinds = [e[1] for e in events]
    # rotate so that the list starts with a maximum
    first_max = kinds.index(-1)
    events = events[first_max:] + [(a + 2 * math.pi, k) for a, k in events[:first_max]]
    stable, lower = [], []
    last_max = None
    for a, kind in events:
        if kind == -1:
            last_max = a
        else:
            assert last_max is not None
            stable.append(a)
            lower.append(last_max)
    return StepFunction.from_steps(stable, lower, tol=tol)
