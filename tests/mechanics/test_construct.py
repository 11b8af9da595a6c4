"""Theorem 2.8: a polygon realising a given step function (spec 2.2.3)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from tests.parts import random_convex, random_star

from partfeeder.errors import InvalidInput
from partfeeder.feeders.jaw import jaw_system, plan_push
from partfeeder.mechanics.construct import (
    part_from_step_function,
    worst_case_part,
    worst_case_step_function,
)
from partfeeder.mechanics.push import push_function
from partfeeder.mechanics.steps import StepFunction
from partfeeder.planning import exhaustive_plan
from partfeeder.simulation.push import simulate_push, simulate_push_plan

TWO_PI = 2 * math.pi


def _cdist(a: np.ndarray, b: np.ndarray) -> float:
    """Largest circular distance between matching angles."""
    return float(np.max(np.abs(np.mod(np.asarray(a) - np.asarray(b) + math.pi, TWO_PI) - math.pi)))


@st.composite
def step_functions(draw: st.DrawFn) -> StepFunction:
    """Random push functions: 1-10 steps, every half-step at least 0.03 rad,
    left and right environments not too unbalanced."""
    n = draw(st.integers(1, 10))
    w = np.array(draw(st.lists(st.floats(0.2, 1.0), min_size=2 * n, max_size=2 * n)))
    w = w / w.sum() * TWO_PI
    if w.min() < 0.03:
        w = np.maximum(w, 0.03)
        w = w / w.sum() * TWO_PI
    start = draw(st.floats(0.0, TWO_PI))
    b = start + np.concatenate([[0.0], np.cumsum(w)[:-1]])
    return StepFunction.from_steps(b[1::2], b[0::2])


@given(step_functions())
def test_push_function_of_constructed_part_reproduces_the_step_function(f: StepFunction) -> None:
    p = part_from_step_function(f)
    g = push_function(p)
    assert g.n_stable == f.n_stable
    assert _cdist(g.stable, f.stable) < 1e-9
    assert _cdist(g.lower, f.lower) < 1e-9
    assert np.allclose(g.left_environments, f.left_environments, atol=1e-9)
    assert len(p.hull) == p.n  # convex: every vertex is a hull vertex
    assert p.com_given and p.center_of_mass.tolist() == [0.0, 0.0]
    assert math.isclose(p.scale, 1.0, rel_tol=1e-12)


@given(step_functions(), st.integers(0, 2**31))
def test_constructed_part_pushes_like_the_step_function_in_simulation(f: StepFunction,
                                                                      seed: int) -> None:
    """Independent check: the contact-by-contact simulation of the constructed
    part ends where the step function says, from random directions."""
    p = part_from_step_function(f)
    rng = np.random.default_rng(seed)
    for phi in rng.uniform(0, TWO_PI, 40):
        # stay clear of the step boundaries (unstable equilibria)
        if _cdist(np.full(f.n_stable, phi), f.lower) < 1e-6:
            continue
        assert _cdist([simulate_push(p, float(phi))], [float(f(phi))]) < 1e-9


def test_realises_the_push_function_of_random_parts_with_the_same_plans() -> None:
    rng = np.random.default_rng(11)
    for k in range(60):
        part = (random_convex if k % 2 else random_star)(rng, int(rng.integers(3, 9)))
        f = push_function(part)
        if min(f.left_environments.min(), f.right_environments.min()) < 1e-3:
            continue  # nearly meta-stable: too fine a polygon for a quick test
        q = part_from_step_function(f)
        g = push_function(q)
        assert _cdist(g.stable, f.stable) < 1e-9 and _cdist(g.lower, f.lower) < 1e-9
        assert plan_push(q).plan.length == plan_push(part).plan.length


def test_zero_length_half_step_is_refused() -> None:
    # built without from_steps, which would merge the meta-stable orientation
    s = np.array([1.0, 3.0])
    lo = np.array([1.0, 2.0])
    f = StepFunction(s, lo, np.array([2.0, 1.0 + TWO_PI]))
    with pytest.raises(InvalidInput, match="zero-length half-step"):
        part_from_step_function(f)


def test_bad_arguments_are_refused() -> None:
    f = StepFunction.from_steps([0.5, 2.0], [0.0, 1.5], circumference=math.pi)
    with pytest.raises(InvalidInput, match="full circle"):
        part_from_step_function(f)
    g = StepFunction.from_steps([1.0, 4.0], [0.0, 3.0])
    for r in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(InvalidInput, match="radius"):
            part_from_step_function(g, radius=r)
    # one tiny right environment against a huge left one: needs a fine polygon
    h = StepFunction.from_steps([TWO_PI - 0.1], [0.0])
    with pytest.raises(InvalidInput, match="max_vertices"):
        part_from_step_function(h, max_vertices=1000)


def test_single_step_and_radius() -> None:
    f = StepFunction.from_steps([math.pi], [0.0])
    p = part_from_step_function(f, radius=25.0)
    assert push_function(p).n_stable == 1
    assert math.isclose(p.scale, 25.0, rel_tol=1e-12)
    # one stable orientation: oriented by one push, whatever the start
    pp = plan_push(p)
    assert pp.plan.length == 1
    assert simulate_push_plan(p, pp.reorientations, pp.period, pp.final_orientation).verified


@pytest.mark.parametrize("n", [3, 4, 5, 6, 8, 12, 16])
def test_worst_case_parts_need_linearly_many_pushes(n: int) -> None:
    """Chen and Ierardi (spec 2.2.2): these parts need n pushes; the plan is
    verified by simulation, and for small n checked against the exhaustive
    search."""
    part = worst_case_part(n)
    f = push_function(part)
    assert f.n_stable == n and f.symmetry_order() == 1
    assert _cdist(f.stable, worst_case_step_function(n).stable) < 1e-9
    pp = plan_push(part)
    assert pp.plan.length == n
    sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                             n_random=50)
    assert sim.verified
    if n <= 6:
        assert exhaustive_plan(jaw_system(part)).length == n


def test_worst_case_arguments() -> None:
    for bad in (1, 2.5):
        with pytest.raises(InvalidInput):
            worst_case_step_function(bad)  # type: ignore[arg-type]
    with pytest.raises(InvalidInput):
        worst_case_step_function(5, spread=1.5)
