"""The scalar shortcuts of part validation against the general code they
stand in for, on random point sets and polygons: the convex hull without
``np.unique`` (against the sorted unique rows), and the cleaning of duplicate
and collinear vertices with and without its cheap sleeve test."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from partfeeder.geometry import part as part_module
from partfeeder.geometry.hull import monotone_chain
from partfeeder.geometry.part import Part, _clean_indices, convex_hull, exact_centroid
from partfeeder.geometry.random import random_convex_part, random_simple_part
from partfeeder.tolerance import DEFAULT_TOLERANCE


def _reference_hull(points: np.ndarray) -> np.ndarray:
    """The hull with ``np.unique`` and numpy's reductions (the general path)."""
    p = np.unique(np.asarray(points, dtype=np.float64).reshape(-1, 2), axis=0)
    if len(p) < 3:
        return p
    scale = float(np.max(np.ptp(p, axis=0))) or 1.0
    eps = DEFAULT_TOLERANCE.length * scale

    def left(o, a, b):  # type: ignore[no-untyped-def]
        cr = (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
        return cr > eps * math.hypot(b[0] - o[0], b[1] - o[1])

    return np.array(monotone_chain([(x, y) for x, y in p.tolist()], left), dtype=np.float64)


def _point_sets(seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 30))
    v = rng.normal(size=(n, 2)) * 10.0 ** rng.uniform(-4, 6)
    v += rng.normal(size=2) * 10.0 ** rng.uniform(-3, 8)
    grid = np.round(rng.uniform(-3, 3, size=(n, 2)))  # repeats, collinear runs, zeros
    signed = grid.copy()
    signed[signed == 0] = -0.0  # signed zeros (the np.unique path)
    reps = np.concatenate([v, v[: n // 2]])  # exact duplicates
    line = np.c_[np.arange(n, dtype=np.float64), 2.0 * np.arange(n) + 1.0]
    return [v, grid, signed, reps, line, v[:2], v[:1]]


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_convex_hull_matches_the_sorted_unique_rows(seed: int) -> None:
    for pts in _point_sets(seed):
        got, want = convex_hull(pts), _reference_hull(pts)
        assert got.shape == want.shape and got.dtype == want.dtype
        assert np.array_equal(got, want)
        assert np.array_equal(np.signbit(got), np.signbit(want))


def test_convex_hull_of_few_points_keeps_their_shape() -> None:
    assert convex_hull([[1.0, 2.0], [1.0, 2.0]]).tolist() == [[1.0, 2.0]]
    assert convex_hull(np.zeros((0, 2))).shape == (0, 2)
    assert convex_hull([[1.0, 2.0], [3.0, 4.0], [1.0, 2.0]]).shape == (2, 2)


def _polygons(seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    out = [random_convex_part(int(rng.integers(3, 25)), rng).vertices,
           random_simple_part(int(rng.integers(4, 16)), rng).vertices]
    # collinear and nearly collinear runs, duplicates, a repeated closing vertex
    sq = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0], [0.0, 2.0]]
    jitter = rng.normal(size=(len(sq), 2)) * 10.0 ** rng.uniform(-14, -8)
    out.append(np.array(sq) + jitter)
    out.append(np.array(sq + [sq[0], sq[0]]) + np.r_[jitter, jitter[:2]])
    k = int(rng.integers(3, 40))
    a = np.sort(rng.uniform(0, 2 * math.pi, k))
    ring = np.c_[np.cos(a), np.sin(a)]
    out.append(np.repeat(ring, 2, axis=0) + rng.normal(size=(2 * k, 2)) * 1e-10)
    return out


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_cleaning_with_and_without_the_sleeve_shortcut(seed: int) -> None:
    eps = DEFAULT_TOLERANCE.length
    for v in _polygons(seed):
        w = (v - v.mean(axis=0)) / float(np.max(np.ptp(v, axis=0)))
        for e in (eps, 1e-3 * eps, 1e3 * eps):
            fast = _clean_indices(w, e)
            saved = part_module._SLEEVE_MARGIN
            part_module._SLEEVE_MARGIN = math.inf  # the exact test every time
            try:
                slow = _clean_indices(w, e)
            finally:
                part_module._SLEEVE_MARGIN = saved
            assert np.array_equal(fast, slow)


@pytest.mark.parametrize("seed", range(20))
def test_exact_centroid_is_the_rational_centroid(seed: int) -> None:
    from fractions import Fraction

    v = random_simple_part(9, seed).vertices * 10.0 ** (seed - 10) + 1e3 * seed
    pts = [(Fraction(x), Fraction(y)) for x, y in v.tolist()]
    a = cx = cy = Fraction(0)
    for (xa, ya), (xb, yb) in zip(pts, pts[1:] + pts[:1], strict=True):
        cr = xa * yb - xb * ya
        a, cx, cy = a + cr, cx + (xa + xb) * cr, cy + (ya + yb) * cr
    assert exact_centroid(v) == (cx / (3 * a), cy / (3 * a))
    Part.from_vertices(v)  # and it is a valid part
