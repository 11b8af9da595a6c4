"""Push functions (spec 2.2.1) against brute force, and meta-stable edges."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from tests.parts import bracket, random_convex, random_star, rectangle, square, triangle

from partfeeder.feeders.jaw import plan_push
from partfeeder.geometry import Part, radius_function
from partfeeder.geometry.random import random_simple_part
from partfeeder.mechanics.push import push_function
from partfeeder.simulation.push import simulate_push, simulate_push_plan
from partfeeder.tolerance import DEFAULT_TOLERANCE

TWO_PI = 2 * math.pi


def _cdist(a: float, b: float) -> float:
    return abs(math.remainder(a - b, TWO_PI))


def _extrema_by_sampling(part: Part, n: int = 200_000) -> tuple[np.ndarray, np.ndarray]:
    """Local minima and maxima of the sampled radius function (brute force)."""
    phi = np.linspace(0, TWO_PI, n, endpoint=False)
    r = radius_function(part, phi)
    prev, nxt = np.roll(r, 1), np.roll(r, -1)
    return phi[(r < prev) & (r <= nxt)], phi[(r > prev) & (r >= nxt)]


@pytest.mark.parametrize("make", [square, rectangle, triangle, bracket])
def test_equilibria_are_the_extrema_of_the_radius_function(make) -> None:  # type: ignore[no-untyped-def]
    part = make()
    f = push_function(part)
    mins, maxs = _extrema_by_sampling(part)
    step = TWO_PI / 200_000
    assert len(mins) == f.n_stable and len(maxs) == f.n_stable
    for s in f.stable:
        assert min(_cdist(s, m) for m in mins) <= 2 * step
    for u in f.unstable:
        assert min(_cdist(u, m) for m in maxs) <= 2 * step


def test_brute_force_extrema_on_random_parts() -> None:
    rng = np.random.default_rng(3)
    checked = 0
    for k in range(40):
        part = (random_convex if k % 2 else random_star)(rng, int(rng.integers(3, 12)))
        f = push_function(part)
        if min(f.left_environments.min(), f.right_environments.min()) < 1e-3:
            continue  # sampling cannot resolve nearly meta-stable edges
        mins, maxs = _extrema_by_sampling(part, 100_000)
        assert len(mins) == f.n_stable, part.vertices.tolist()
        assert len(maxs) == f.n_stable
        checked += 1
    assert checked >= 30


@given(st.integers(3, 12), st.integers(0, 2**31), st.floats(0, TWO_PI))
def test_push_function_agrees_with_contact_by_contact_simulation(n: int, seed: int,
                                                                 phi: float) -> None:
    part = random_simple_part(n, seed=seed)
    f = push_function(part)
    if min(abs(math.remainder(phi - u, TWO_PI)) for u in f.unstable) < 1e-7:
        return
    assert _cdist(simulate_push(part, phi), float(f(phi))) < 1e-9


def test_environments_and_period_of_canonical_parts() -> None:
    f = push_function(rectangle())  # 3 x 1
    assert f.n_stable == 4
    assert np.isclose(f.period(), math.pi)
    # the long edges' environments reach to the diagonals' directions
    w = math.atan2(3, 1)  # from the normal of a long edge to a corner direction
    envs = sorted(np.round(f.left_environments, 9))
    assert np.allclose(envs, sorted([w, w, math.pi / 2 - w, math.pi / 2 - w]))
    assert np.allclose(f.left_environments, f.right_environments)


# ----------------------------------------------------------- meta-stable edges
def meta_stable_part(dc: float = 0.0) -> Part:
    """A square with a cut corner whose given centre of mass projects exactly
    onto the end point (1, 2) of the cut edge (2, 1)-(1, 2) (shifted by
    ``dc`` along the edge for perturbation tests)."""
    c = np.array([0.5, 1.5]) + dc * np.array([-1.0, 1.0]) / math.sqrt(2)
    return Part.from_vertices([[0, 0], [2, 0], [2, 1], [1, 2], [0, 2]], name="cut-square",
                              center_of_mass=c)


def test_meta_stable_edge_is_not_a_stable_orientation() -> None:
    part = meta_stable_part()
    f = push_function(part)
    cut = 5 * math.pi / 4  # contact direction of the cut edge: inward normal -(1, 1)/√2
    assert all(_cdist(s, cut) > 1e-3 for s in f.stable)
    # stable: left, bottom and top edges; the right edge (2,0)-(2,1) is not
    # (c projects to y = 1.5) and the cut edge is meta-stable
    assert f.n_stable == 3
    # the cut edge's direction lies inside a step: pushing flush on it rolls the
    # part over the meta-stable vertex onto the next edge, in the simulation too
    out = simulate_push(part, cut)
    assert _cdist(out, float(f(cut))) < 1e-9
    # every environment has positive length (no zero half-step survived)
    assert min(f.left_environments.min(), f.right_environments.min()) > DEFAULT_TOLERANCE.angle


@pytest.mark.parametrize("dc", [0.0, 1e-13, -1e-13, 1e-3, -1e-3])
def test_plans_verify_at_and_near_meta_stability(dc: float) -> None:
    part = meta_stable_part(dc)
    pp = plan_push(part)
    sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                             unstable=pp.function.unstable, n_random=300)
    assert sim.verified
    f = push_function(part)
    cut = 5 * math.pi / 4
    stable_on_cut = any(_cdist(s, cut) < 1e-9 for s in f.stable)
    # strictly inside the edge (dc < 0 moves the projection onto the edge):
    # stable, however close (Mason's rule decided exactly, as the simulator does)
    assert stable_on_cut == (dc < 0)
