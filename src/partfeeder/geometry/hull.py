"""The one planar convex-hull routine (Andrew's monotone chain), shared by the
hull of a planar part (:func:`partfeeder.geometry.part.convex_hull`) and the
hulls of projected polyhedra (:func:`partfeeder.geometry.polyhedron.hull2d_indices`;
spec §2.1 and §5.1 of R.-P. Berretty, *Geometric design of part feeders*, PhD
thesis, Utrecht University, 2000).  Callers differ only in the test that
keeps a middle point (their tolerances), which they pass in.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TypeVar

__all__ = ["monotone_chain"]

T = TypeVar("T")


def monotone_chain(items: Sequence[T], turns_left: Callable[[T, T, T], bool]) -> list[T]:
    """The convex hull of ``items`` (sorted lexicographically by their point),
    counter-clockwise from the first: ``turns_left(o, a, b)`` says whether
    ``a`` is kept between ``o`` and ``b`` (it lies strictly left of ``o -> b``).

    Examples
    --------
    >>> pts = [(0.0, 0.0), (0.5, 0.2), (1.0, 0.0), (1.0, 1.0), (2.0, 0.0)]
    >>> def left(o, a, b):
    ...     return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]) > 0
    >>> monotone_chain(sorted(pts), left)
    [(0.0, 0.0), (2.0, 0.0), (1.0, 1.0)]
    """
    lower: list[T] = []
    for q in items:
        while len(lower) >= 2 and not turns_left(lower[-2], lower[-1], q):
            lower.pop()
        lower.append(q)
    upper: list[T] = []
    for q in reversed(items):
        while len(upper) >= 2 and not turns_left(upper[-2], upper[-1], q):
            upper.pop()
        upper.append(q)
    return lower[:-1] + upper[:-1]
