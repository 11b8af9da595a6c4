"""Seeded random planar parts for tests and benchmarks.

Every function takes ``seed=None`` (an ``int``, a :class:`numpy.random.Generator`
or ``None`` for fresh entropy, the networkx convention) and returns a validated
:class:`~partfeeder.geometry.part.Part`.

* :func:`random_convex_part`: a convex polygon with *exactly* ``n`` vertices,
  points on a randomly rotated ellipse at jittered angles (strictly convex by
  construction, so no vertex is lost to cleaning; fine up to ``n = 10000`` and
  beyond).  Its push function has few stable orientations (an ellipse has two
  minima of its radius function), so it measures the push-function cost.
* :func:`near_regular_part`: a jittered regular polygon, convex with exactly
  ``n`` vertices and almost every edge stable: many stable orientations and
  long push plans (the planner's worst case, spec 2.2.2, Chen and Ierardi).
* :func:`random_simple_part`: a random simple, usually non-convex, polygon
  (star-shaped about the origin, so simple by construction).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from partfeeder.angles import TWO_PI
from partfeeder.errors import InvalidInput
from partfeeder.geometry.part import Part

__all__ = ["rng_of", "random_convex_part", "near_regular_part", "random_simple_part"]



def rng_of(seed: int | np.random.Generator | None) -> np.random.Generator:
    """A generator from a seed (``None``: fresh entropy; a generator is used as is)."""
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(seed)


def _check_n(n: int, least: int = 3) -> int:
    if int(n) != n or n < least:
        raise InvalidInput(
            f"a random polygon needs an integer number of vertices >= {least}, got {n!r}"
        )
    return int(n)


def _jittered_angles(rng: np.random.Generator, n: int, jitter: float) -> NDArray[np.float64]:
    """``n`` sorted angles, one per sector of width ``2*pi/n``, each at least
    ``(1 - jitter) * 2*pi/n`` from the next: no two vertices come close."""
    if not 0.0 <= jitter < 1.0:
        raise InvalidInput(f"jitter must be in [0, 1), got {jitter!r}")
    k = np.arange(n, dtype=np.float64)
    u = rng.uniform(-0.5, 0.5, n) * jitter
    return TWO_PI * (k + 0.5 + u) / n + rng.uniform(0.0, TWO_PI)


def _rotate(v: NDArray[np.float64], angle: float) -> NDArray[np.float64]:
    c, s = math.cos(angle), math.sin(angle)
    return v @ np.array([[c, s], [-s, c]])


def random_convex_part(
    n: int,
    seed: int | np.random.Generator | None = None,
    *,
    aspect: float | None = None,
    jitter: float = 0.8,
    radius: float = 1.0,
) -> Part:
    """A random convex polygon with exactly ``n`` vertices.

    Parameters
    ----------
    n : int
        Number of vertices (at least 3).
    seed : int, Generator or None
    aspect : float, optional
        Ratio of the ellipse's axes (>= 1); default random in ``[1.05, 2.5]``.
    jitter : float
        In ``[0, 1)``: how far each vertex's angle may stray from the regular
        position, as a fraction of ``2*pi/n``.
    radius : float
        Length of the ellipse's minor half-axis.

    Examples
    --------
    >>> p = random_convex_part(10000, seed=1)
    >>> p.n, len(p.hull)
    (10000, 10000)
    >>> random_convex_part(6, seed=3).n == random_convex_part(6, seed=3).n == 6
    True
    """
    n = _check_n(n)
    rng = rng_of(seed)
    a = float(rng.uniform(1.05, 2.5)) if aspect is None else float(aspect)
    if not (a >= 1.0 and math.isfinite(a)):
        raise InvalidInput(f"aspect must be a finite number >= 1, got {aspect!r}")
    t = _jittered_angles(rng, n, jitter)
    v = np.c_[a * radius * np.cos(t), radius * np.sin(t)]
    v = _rotate(v, float(rng.uniform(0.0, TWO_PI)))
    return Part.from_vertices(v, name=f"random-convex-{n}")


def near_regular_part(
    n: int,
    seed: int | np.random.Generator | None = None,
    *,
    jitter: float = 0.1,
    radius: float = 1.0,
) -> Part:
    """A jittered regular ``n``-gon: convex, exactly ``n`` vertices.

    The vertices lie on a circle at jittered angles, so the polygon is
    strictly convex; the area centroid is close to the circle's centre and
    nearly every edge is a stable orientation of the push function.

    Examples
    --------
    >>> from partfeeder.mechanics.push import push_function
    >>> p = near_regular_part(50, seed=0)
    >>> p.n, push_function(p).n_stable > 40
    (50, True)
    """
    n = _check_n(n)
    rng = rng_of(seed)
    t = _jittered_angles(rng, n, jitter)
    return Part.from_vertices(np.c_[radius * np.cos(t), radius * np.sin(t)],
                              name=f"near-regular-{n}")


def random_simple_part(
    n: int,
    seed: int | np.random.Generator | None = None,
    *,
    min_radius: float = 0.3,
    jitter: float = 0.8,
) -> Part:
    """A random simple polygon with ``n`` vertices, usually non-convex.

    The vertices lie at jittered angles around the origin with random radii in
    ``[min_radius, 1]``: the polygon is star-shaped about the origin and hence
    simple.  (Collinear triples, which have probability zero, would be
    cleaned, so ``part.n <= n``.)

    Examples
    --------
    >>> p = random_simple_part(12, seed=5)
    >>> p.n, p.is_convex
    (12, False)
    """
    n = _check_n(n)
    if not 0.0 < min_radius <= 1.0:
        raise InvalidInput(f"min_radius must be in (0, 1], got {min_radius!r}")
    rng = rng_of(seed)
    t = _jittered_angles(rng, n, jitter)
    r = rng.uniform(min_radius, 1.0, n)
    return Part.from_vertices(np.c_[r * np.cos(t), r * np.sin(t)], name=f"random-simple-{n}")
