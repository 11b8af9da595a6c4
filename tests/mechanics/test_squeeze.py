"""Squeeze and push-grasp mechanics against brute force (dense sampling of the
diameter function) and canonical parts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from tests.parts import (
    hexagon,
    random_convex,
    random_star,
    rectangle,
    regular_polygon,
    square,
    square_off_center,
    triangle,
)

from partfeeder.errors import InvalidPart
from partfeeder.geometry import Part
from partfeeder.geometry.radius import diameter_function
from partfeeder.mechanics.push import push_function
from partfeeder.mechanics.squeeze import (
    StepMap,
    diameter_pieces,
    on_full_circle,
    push_grasp_function,
    squeeze_function,
)
from partfeeder.mechanics.steps import StepFunction
from partfeeder.tolerance import Tolerance

PI = math.pi
GRID = np.linspace(0.0, 2 * PI, 100_001)[:-1]


def _sampled_extrema(part: Part) -> tuple[np.ndarray, np.ndarray]:
    d = diameter_function(part, GRID)
    mins = GRID[(d < np.roll(d, 1)) & (d < np.roll(d, -1))]
    maxs = GRID[(d > np.roll(d, 1)) & (d > np.roll(d, -1))]
    return mins, maxs


def _close_mod(a: np.ndarray, b: np.ndarray, C: float, atol: float) -> bool:
    a, b = np.sort(np.mod(a, C)), np.sort(np.mod(b, C))
    if a.shape != b.shape:
        return False
    d = np.abs((a - b + C / 2) % C - C / 2)
    return bool(np.all(d <= atol))


def _random_part(rng: np.random.Generator, k: int) -> Part:
    n = int(rng.integers(3, 12))
    return random_convex(rng, n) if k % 2 else random_star(rng, n)


@pytest.mark.slow
def test_squeeze_function_matches_sampled_diameter_extrema() -> None:
    """Minima and maxima of the squeeze function equal those of a densely
    sampled diameter function (brute force) on 150 random parts."""
    rng = np.random.default_rng(11)
    step = 2 * PI / len(GRID)
    checked = 0
    for k in range(150):
        part = _random_part(rng, k)
        S2 = on_full_circle(squeeze_function(part))
        mins, maxs = _sampled_extrema(part)
        assert _close_mod(S2.stable, mins, 2 * PI, 2 * step), part.vertices.tolist()
        assert _close_mod(S2.unstable, maxs, 2 * PI, 2 * step), part.vertices.tolist()
        checked += 1
    assert checked == 150


def test_diameter_pieces_evaluate_the_diameter_function() -> None:
    rng = np.random.default_rng(3)
    for k in range(40):
        part = _random_part(rng, k)
        th = rng.uniform(-10, 10, 200)
        np.testing.assert_allclose(diameter_pieces(part)(th), diameter_function(part, th),
                                   rtol=1e-12, atol=1e-12)


@given(seed=st.integers(0, 2**32 - 1), angle=st.floats(-10, 10), dx=st.floats(-5, 5))
def test_squeeze_function_rotates_with_the_part(seed: int, angle: float, dx: float) -> None:
    """Rotating the part by ``angle`` shifts every squeeze orientation by
    ``angle`` (mod pi); translating it changes nothing; the centre of mass
    plays no role."""
    rng = np.random.default_rng(seed)
    part = _random_part(rng, seed)
    f = squeeze_function(part)
    g = squeeze_function(part.transformed(angle, (dx, -dx)))
    assert _close_mod(np.asarray(f.stable) + angle, g.stable, PI, 1e-7)
    assert _close_mod(f.unstable + angle, g.unstable, PI, 1e-7)
    assert f.circumference == PI


def test_squeeze_function_is_a_valid_step_function() -> None:
    rng = np.random.default_rng(8)
    for k in range(60):
        f = squeeze_function(_random_part(rng, k))
        assert np.all(f.left_environments > 0) and np.all(f.right_environments > 0)
        assert np.all((f.stable >= 0) & (f.stable < PI))
        assert abs(float(np.sum(f.upper - f.lower)) - PI) < 1e-12


@pytest.mark.parametrize(
    ("make", "period", "n_stable"),
    [(square, PI / 2, 2), (rectangle, PI, 2), (hexagon, PI / 3, 3),
     (lambda: regular_polygon(5), PI / 5, 5), (square_off_center, PI / 2, 2)],
)
def test_squeeze_period_of_symmetric_parts(make, period: float, n_stable: int) -> None:  # type: ignore[no-untyped-def]
    f = squeeze_function(make())
    assert f.n_stable == n_stable
    assert f.period() == pytest.approx(period, abs=1e-12)


@pytest.mark.parametrize(
    ("make", "period"),
    [(square, PI / 2), (rectangle, PI), (hexagon, PI / 3), (square_off_center, 2 * PI),
     (triangle, 2 * PI)],
)
def test_push_grasp_period(make, period: float) -> None:  # type: ignore[no-untyped-def]
    """The pushing jaw sees the centre of mass: an off-centre square is
    oriented up to 2*pi by push-grasping, only up to pi/2 by squeezing."""
    H = push_grasp_function(make())
    assert H.circumference / H.symmetry_order() == pytest.approx(period, abs=1e-12)


def test_rectangle_squeezed_on_its_sides_is_a_strict_minimum() -> None:
    """Parallel edges flush on both jaws: a V-shaped (not flat) minimum with
    slopes +-3 (the overhang), one breakpoint for both jaws."""
    r = rectangle(3.0, 1.0)
    f = squeeze_function(r)
    assert [round(float(s), 12) for s in f.stable] == [0.0, round(PI / 2, 12)]
    dp = diameter_pieces(r)
    assert len(dp.breaks) == 2
    eps = 1e-6
    for s, slope in ((PI / 2, 3.0), (0.0, 1.0)):
        right = (diameter_function(r, s + eps) - diameter_function(r, s)) / eps
        left = (diameter_function(r, s) - diameter_function(r, s - eps)) / eps
        assert right == pytest.approx(slope, rel=1e-4) and left == pytest.approx(-slope, rel=1e-4)


def test_zero_one_sided_slope_is_not_an_equilibrium() -> None:
    """A parallelogram whose parallel edges overlap in one point (projected):
    at jaw direction pi/2 the opening has a zero slope on the right, so the
    part rolls through; a positive overlap makes it a true minimum."""
    touching = Part.from_vertices([[0, 0], [3, 0], [6, 1], [3, 1]])
    f = squeeze_function(touching)
    assert not np.any(np.abs(np.asarray(f.stable) - PI / 2) < 1e-6)
    assert f.n_stable >= 1 and np.all(f.right_environments > 0)
    overlap = Part.from_vertices([[0, 0], [3, 0], [5.9, 1], [2.9, 1]])
    assert np.any(np.abs(np.asarray(squeeze_function(overlap).stable) - PI / 2) < 1e-12)
    # an overlap below the angular tolerance counts as touching
    tiny = Part.from_vertices([[0, 0], [3, 0], [6 - 1e-11, 1], [3 - 1e-11, 1]])
    assert not np.any(np.abs(np.asarray(squeeze_function(tiny).stable) - PI / 2) < 1e-6)


def test_right_triangle_leg_is_not_stable() -> None:
    """Jaw 1 on a leg of a right triangle, jaw 2 on the opposite vertex which
    projects onto the leg's end: zero slope on one side (degenerate case)."""
    t = Part.from_vertices([[0, 0], [1, 0], [0, 1]])
    f = squeeze_function(t)
    assert not np.any(np.abs(np.mod(np.asarray(f.stable), PI) - PI / 2) < 1e-6)
    mins, _ = _sampled_extrema(t)
    assert _close_mod(on_full_circle(f).stable, mins, 2 * PI, 1e-3)


def test_absurd_tolerance_is_reported() -> None:
    with pytest.raises(InvalidPart, match="no strict local minimum"):
        squeeze_function(rectangle(), Tolerance(angle=2.0))


def test_push_grasp_is_squeeze_after_push() -> None:
    """H(phi) = S(P(phi)) pointwise on the 2*pi circle, and H is monotone of
    degree one (lifted values non-decreasing, one turn per turn)."""
    rng = np.random.default_rng(5)
    outside = 0
    for k in range(80):
        part = _random_part(rng, k)
        P = push_function(part)
        S2 = on_full_circle(squeeze_function(part))
        H = push_grasp_function(part)
        phi = rng.uniform(0, 2 * PI, 100)
        np.testing.assert_allclose(H(phi), S2(P(phi)), atol=1e-12)
        v = np.asarray(H.value)
        assert np.all(np.diff(v) > 0)
        assert v[-1] < v[0] + 2 * PI
        assert abs(float(H.upper[-1] - H.lower[0]) - 2 * PI) < 1e-12
        outside += int(np.any((v <= H.lower) | (v >= H.upper)))
    # values outside their own step are common: H is a StepMap, not a StepFunction
    assert outside > 0


def test_step_map_of_a_step_function() -> None:
    f = StepFunction.from_steps([1.0, 4.0], [-1.0, 2.5])
    m = StepMap.from_step_function(f)
    phi = np.linspace(-7, 7, 301)
    np.testing.assert_array_equal(m(phi), f(phi))
    g = StepFunction.from_steps([0.5, 2.0, 3.6416, 5.1416], [0.0, 1.5, 3.1416, 4.6416])
    mq, q = StepMap.from_step_function(g).quotient(Tolerance(angle=1e-3, symmetry=1e-2))
    assert q == 2 and mq.n_steps == 2
