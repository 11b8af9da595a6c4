"""The most robust shortest plan (leximin over per-step margins), built on the
generic planner: compared with brute-force enumeration, with the planner's
own plan, and verified by the exact push simulation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import bracket, random_convex, random_star, rectangle, square

from partfeeder.errors import NoDesignExists
from partfeeder.feeders.jaw import jaw_system
from partfeeder.planning import Transition, exhaustive_plan, shortest_plan
from partfeeder.planning.robust import (
    brute_force_max_min_margin,
    interval_edges,
    most_robust_plan,
    set_cells,
)
from partfeeder.simulation.push import simulate_push_plan


def _verify(part, plan) -> bool:  # type: ignore[no-untyped-def]
    sysm = plan.system
    sim = simulate_push_plan(part, plan.reorientations, sysm.circumference,
                             float(sysm.positions[plan.final_state]), n_random=30)
    return sim.verified


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 100_000), convex=st.booleans())
def test_robust_plan_is_shortest_optimal_and_verified(seed: int, convex: bool) -> None:
    rng = np.random.default_rng(seed)
    part = (random_convex if convex else random_star)(rng, int(rng.integers(3, 9)))
    sysm = jaw_system(part)
    base = shortest_plan(sysm)
    rob = most_robust_plan(sysm)
    assert rob.length == base.length == exhaustive_plan(sysm).length
    assert rob.min_margin >= base.min_margin - 1e-12
    got = tuple(sorted(s.margin for s in rob.steps[1:]))
    assert np.allclose(got, brute_force_max_min_margin(sysm, rob.length))
    assert _verify(part, rob)
    # every step's margin is the half-width of its interval, around its reorientation
    for s in rob.steps[1:]:
        lo, hi = s.interval
        assert lo < s.reorientation < hi
        assert s.margin == pytest.approx(0.5 * (hi - lo))


def test_bracket_more_pushes_buy_margin() -> None:
    sysm = jaw_system(bracket())
    k = shortest_plan(sysm).length
    r0 = most_robust_plan(sysm)
    r1 = most_robust_plan(sysm, length=k + 1)
    assert r0.length == k == 3 and r1.length == 4
    assert math.degrees(r0.min_margin) < 0.5 < 5 < math.degrees(r1.min_margin)
    assert _verify(bracket(), r0) and _verify(bracket(), r1)


def test_symmetric_parts() -> None:
    for part in (square(), rectangle()):
        sysm = jaw_system(part)
        rob = most_robust_plan(sysm)
        assert rob.length == shortest_plan(sysm).length
        assert _verify(part, rob)


def test_too_short_is_reported() -> None:
    sysm = jaw_system(bracket())
    with pytest.raises(NoDesignExists, match="of 2 actions"):
        most_robust_plan(sysm, length=2)
    with pytest.raises(NoDesignExists, match="at least 1"):
        most_robust_plan(sysm, length=0)


def test_modular_transition_keeps_its_angles() -> None:
    """A modular device (spec 3.7): only some reorientations exist; the robust
    plan uses only those and matches the brute force."""
    sysm0 = jaw_system(bracket())
    angles = tuple(float(a) for a in np.linspace(-math.pi + 0.05, math.pi - 0.05, 37))
    tr = dataclasses.replace(sysm0.transitions[0], angles=angles)
    sysm = dataclasses.replace(sysm0, transitions=(tr,))
    rob = most_robust_plan(sysm)
    assert all(min(abs(a - b) for b in angles) < 1e-12 for a in rob.reorientations)
    assert np.allclose(sorted(s.margin for s in rob.steps[1:]),
                       brute_force_max_min_margin(sysm, rob.length))
    assert _verify(bracket(), rob)


def test_cells_partition_the_transition() -> None:
    sysm = jaw_system(bracket())
    tr = sysm.transitions[0]
    states = tuple(range(sysm.m))
    cells = set_cells(sysm, tr, states)
    total = sum(2 * mg for _a, mg, _img in cells)
    assert total == pytest.approx(tr.hi - tr.lo)
    # the full set's cells give exactly the candidate transfer maps of the planner
    from partfeeder.planning import candidate_actions

    maps = {tuple(int(x) for x in sysm.apply(np.arange(sysm.m), tr.target, a))
            for a, _mg, _img in cells}
    assert maps == {img for _a, img in candidate_actions(sysm, tr)}
    # interval edges from the full interval reach every image interval
    edges = interval_edges(sysm, tr, (0, sysm.m - 1))
    assert edges and all(0 <= d[0] < sysm.m and 0 <= d[1] < sysm.m for _a, _mg, d in edges)


def test_one_state_transitions_rejected_gracefully() -> None:
    # a transition with no room (lo == hi) has no cells
    sysm = jaw_system(bracket())
    tr = Transition("push", "push", 0.3, 0.3)
    assert set_cells(sysm, tr, (0, 1)) == []


def test_robust_fence_design_is_verified_and_at_least_as_robust() -> None:
    from partfeeder.feeders.fences.design import design_and_verify, resimulate
    from partfeeder.validation.report import robust_design

    _d, _s, data = design_and_verify(bracket(), n_random=50)
    rd = robust_design(data)
    assert rd["schema"] == "partfeeder/fence-design@1" and rd["verified"]
    assert rd["n_fences"] == data["n_fences"]
    assert rd["min_margin"] >= data["min_margin"] - 1e-12
    assert resimulate(rd, n_random=50)["verified"]
    r1 = robust_design(data, 1)
    assert r1["n_fences"] == data["n_fences"] + 1 and r1["min_margin"] > 10 * data["min_margin"]
    assert all(f["position"] is not None for f in r1["fences"])  # laid out on a belt
