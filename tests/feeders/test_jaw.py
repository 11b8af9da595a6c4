"""Push plans for a jaw (feeders.jaw): symmetric parts, invariance under
rigid motions, constructed parts against the exhaustive search."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from tests.parts import hexagon, rectangle, regular_polygon, square, square_off_center

from partfeeder.feeders.jaw import MODEL, jaw_system, plan_push, push_plan_json
from partfeeder.geometry.random import random_convex_part, random_simple_part
from partfeeder.mechanics.construct import part_from_step_function
from partfeeder.mechanics.steps import StepFunction
from partfeeder.planning import exhaustive_plan
from partfeeder.simulation.push import simulate_push_plan

TWO_PI = 2 * math.pi


def _verify(part, pp) -> bool:  # type: ignore[no-untyped-def]
    return simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                              unstable=pp.function.unstable, n_random=100).verified


@pytest.mark.parametrize(
    ("part", "period", "q"),
    [
        (square(), math.pi / 2, 4),
        (rectangle(), math.pi, 2),
        (hexagon(), math.pi / 3, 6),
        (regular_polygon(5, phase=0.3), TWO_PI / 5, 5),
        (square_off_center(), TWO_PI, 1),
    ],
    ids=["square", "rectangle", "hexagon", "pentagon", "square-off-centre"],
)
def test_symmetric_parts_are_oriented_up_to_their_period(part, period: float, q: int) -> None:  # type: ignore[no-untyped-def]
    pp = plan_push(part)
    assert math.isclose(pp.period, period, rel_tol=1e-9)
    assert pp.plan.system.symmetry == q and pp.symmetric is (q > 1)
    assert _verify(part, pp)
    d = push_plan_json(pp, True, MODEL)
    assert d["oriented_up_to_symmetry"] is (q > 1) and d["symmetry_order"] == q
    assert 0 <= d["final_orientation"] < period
    assert len(d["stable_orientations"]) == pp.function.n_stable
    if q > 1:
        # one push suffices for regular polygons (every orientation is "the same")
        assert pp.plan.length == (2 if part.name == "rectangle" else 1)
    # the final orientation is really reached only up to the period: a plan
    # cannot tell symmetric orientations apart, so checking modulo 2*pi fails
    if q > 1:
        sim = simulate_push_plan(part, pp.reorientations, TWO_PI, pp.final_orientation)
        assert not sim.verified


@given(st.integers(3, 9), st.integers(0, 2**31), st.floats(-10, 10), st.floats(-50, 50),
       st.floats(-50, 50), st.booleans())
def test_plan_is_invariant_under_rigid_motions(n: int, seed: int, angle: float, dx: float,
                                               dy: float, convex: bool) -> None:
    part = (random_convex_part if convex else random_simple_part)(n, seed=seed)
    moved = part.transformed(angle, (dx, dy))
    a, b = plan_push(part), plan_push(moved)
    assert a.plan.length == b.plan.length
    assert math.isclose(a.period, b.period, rel_tol=1e-9)
    assert a.function.n_stable == b.function.n_stable
    # stable orientations rotate with the part (contact directions in the part frame)
    sa = np.asarray(a.function.stable) + angle
    sb = np.asarray(b.function.stable)
    d = np.abs(np.mod(sa[:, None] - sb[None, :] + math.pi, TWO_PI) - math.pi)
    assert d.min(axis=1).max() < 1e-6 and d.min(axis=0).max() < 1e-6
    assert _verify(moved, b)


def test_constructed_parts_match_the_exhaustive_search() -> None:
    """Random step functions made into parts (Thm 2.8): the planner's plan
    length equals the exhaustive search's, and the plan verifies."""
    rng = np.random.default_rng(99)
    checked = 0
    while checked < 100:
        n = int(rng.integers(2, 8))
        w = rng.uniform(0.3, 1.0, 2 * n)
        w = w / w.sum() * TWO_PI
        b = rng.uniform(0, TWO_PI) + np.concatenate([[0.0], np.cumsum(w)[:-1]])
        part = part_from_step_function(StepFunction.from_steps(b[1::2], b[0::2]))
        pp = plan_push(part)
        assert pp.plan.length == exhaustive_plan(jaw_system(part)).length
        assert _verify(part, pp)
        checked += 1


def test_one_stable_orientation_needs_one_push() -> None:
    part = part_from_step_function(StepFunction.from_steps([2.0], [0.5]))
    pp = plan_push(part)
    assert pp.plan.length == 1 and pp.reorientations == []
    d = push_plan_json(pp, True, MODEL)
    assert d["reorientations"] == [] and d["min_margin"] is None
    assert _verify(part, pp)
