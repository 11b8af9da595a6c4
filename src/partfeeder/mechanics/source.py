"""Close calls of Mason's rule, decided on the input polygon (spec 2.1.2, 2.2.3).

A part is planned on its *cleaned* polygon (duplicate and nearly collinear
vertices removed, every input vertex within ``tol.length`` x size of the
result: :meth:`partfeeder.geometry.part.Part.from_vertices`).  Whether the
part rests on an edge is Mason's rule, decided exactly
(:func:`partfeeder.mechanics.push.edge_feet`).  Where the centre of mass
projects within :meth:`~partfeeder.tolerance.Tolerance.cleaning_band` of an
end point of a hull edge, cleaning could have decided that rule differently
from the polygon in the file: a corner split into two points ``1e-12`` of
the size apart is one vertex after cleaning, which turns the next edge by
``1e-12`` rad; with the centre of mass within ``6e-13`` of the normal
through that edge's end the cleaned edge is stable and the input's rolls
over.  Such an edge is decided here by pushing the *input* polygon exactly
(integer arithmetic on the floats of the file, no tolerance; R.-P.
Berretty, *Geometric design of part feeders*, PhD thesis, Utrecht
University, 2000, §2.1.2) with the edge's contact direction, and mapping the
input edge it rests on back to the nearest hull edge.  The push function and
every push simulator take their edge classes from
:func:`~partfeeder.mechanics.push.edge_classes`, so they share this decision.

Examples
--------
>>> from partfeeder.geometry import Part
>>> from partfeeder.mechanics.push import edge_classes
>>> d = 8.83e-13  # a parallelogram's corner split by 2.5e-12 of its size
>>> p = Part.from_vertices([[0, 0], [1, 0], [2 + d, 2 - d], [2 - d, 2 + d], [1, 2]])
>>> len(p.hull), edge_classes(p).tolist()  # the top edge rolls, as in the file
(4, [1, 0, 1, 0])
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction

import numpy as np

from partfeeder.geometry.part import Part
from partfeeder.tolerance import Tolerance

__all__ = ["close_calls", "decide_on_source"]


def close_calls(part: Part, t: np.ndarray, tol: Tolerance) -> np.ndarray:
    """Indices of the hull edges whose foot parameter ``t`` (``0`` at the
    edge's first vertex, ``1`` at its second) lies within the cleaning band
    (:meth:`~partfeeder.tolerance.Tolerance.cleaning_band`) of an end point."""
    h = np.asarray(part.hull)
    d = np.roll(h, -1, axis=0) - h
    length = np.hypot(d[:, 0], d[:, 1])
    rel = part.hull_to_com
    reach = np.hypot(rel[:, 0], rel[:, 1])
    scale = float(np.max(np.ptp(h, axis=0)))
    band0 = tol.cleaning_band(scale, reach, length)
    band1 = tol.cleaning_band(scale, np.roll(reach, -1), length)
    return np.flatnonzero((np.abs(t) * length <= band0) | (np.abs(t - 1) * length <= band1))


def first_contact_edge(H: Sequence[tuple[int, int]], C: tuple[int, int],
                       u: tuple[int, int]) -> int | None:
    """The hull edge a push with contact direction ``u`` (integers) turns the
    part towards first: the flush edge, or the edge beside the touching
    vertex on the centre of mass's side (spec 2.1.2), in exact integer
    arithmetic; ``None`` when the centre of mass lies exactly above the
    touching vertex (an equilibrium boundary, which never decides)."""
    n = len(H)
    ux, uy = u
    dots = [x * ux + y * uy for x, y in H]
    lo = min(dots)
    ks = [k for k in range(n) if dots[k] == lo]
    if len(ks) == 2:  # an edge flush
        k0, k1 = ks
        return k0 if (k0 + 1) % n == k1 else k1
    k = ks[0]
    cr = (C[0] - H[k][0]) * uy - (C[1] - H[k][1]) * ux
    if cr == 0:
        return None
    return k if cr > 0 else (k - 1) % n


def _rest(H: list[tuple[int, int]], C: tuple[int, int], u: tuple[int, int]) -> int | None:
    """The input hull edge a push with contact direction ``u`` ends on
    (exact; ``None`` on an exact equilibrium boundary)."""
    n = len(H)
    e = first_contact_edge(H, C, u)
    if e is None:
        return None
    for _ in range(n + 1):
        (ax, ay), (bx, by) = H[e], H[(e + 1) % n]
        dx, dy = bx - ax, by - ay
        num = (C[0] - ax) * dx + (C[1] - ay) * dy
        if num <= 0:  # onto or before the first vertex: rolls back
            e = (e - 1) % n
        elif num >= dx * dx + dy * dy:  # onto or past the second: rolls on
            e = (e + 1) % n
        else:
            return e
    return None  # pragma: no cover


def decide_on_source(part: Part, side: np.ndarray, close: np.ndarray,
                     theta: np.ndarray) -> np.ndarray:
    """``side`` (the exact classes of :func:`~partfeeder.mechanics.push.edge_feet`
    on the cleaned hull) with the edges ``close`` decided on the input
    polygon: ``0`` when a push with the edge's contact direction ``theta``
    ends on the input edge nearest to it, else ``+1`` or ``-1`` towards the
    edge it ends on.  A decision that would make two neighbouring edges roll
    onto each other, or leave no resting edge, is not taken (the cleaned
    decision stands)."""
    src = part.exact_source
    if src is None or len(close) == 0:
        return side
    H, C, m = src
    if len(H) < 3:
        return side
    h = np.asarray(part.hull)
    n = len(h)
    hi = [(int(Fraction(float(x)) * m), int(Fraction(float(y)) * m)) for x, y in h]
    out = side.copy()
    nh = len(H)
    for k in close.tolist():
        (ax, ay), (bx, by) = hi[k], hi[(k + 1) % n]
        e = _rest(H, C, (ay - by, bx - ax))
        if e is None:
            continue
        (ax, ay), (bx, by) = H[e], H[(e + 1) % nh]
        g = max(abs(bx - ax), abs(ay - by))  # (huge integers: divide exactly first)
        ang = math.atan2((bx - ax) / g, (ay - by) / g) % (2 * math.pi)
        diff = np.abs(np.remainder(ang - theta + math.pi, 2 * math.pi) - math.pi)
        j = int(np.argmin(diff))
        if j == k:
            out[k] = 0
        else:
            out[k] = 1 if math.remainder(ang - float(theta[k]), 2 * math.pi) > 0 else -1
    # never two edges rolling onto each other, never no resting edge at all
    nxt = np.roll(out, -1)
    bad = np.flatnonzero((out > 0) & (nxt < 0))
    for k in bad.tolist():
        out[k], out[(k + 1) % n] = side[k], side[(k + 1) % n]
    if not np.any(out == 0):
        return side
    return out
