"""The interval planner against the exhaustive set search on random parts."""

import numpy as np
import pytest
from tests.parts import random_convex, random_star

from partfeeder.feeders.jaw import jaw_system, plan_push
from partfeeder.planning import exhaustive_plan
from partfeeder.simulation.push import simulate_push_plan


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["convex", "star"])
def test_shortest_push_plan_matches_exhaustive(kind: str) -> None:
    rng = np.random.default_rng(2024 if kind == "convex" else 7)
    make = random_convex if kind == "convex" else random_star
    checked = 0
    for _ in range(500):
        part = make(rng, int(rng.integers(3, 10)))
        pp = plan_push(part)
        ex = exhaustive_plan(jaw_system(part))
        assert pp.plan.length == ex.length, part.vertices.tolist()
        sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                                 n_random=20)
        assert sim.verified, part.vertices.tolist()
        checked += 1
    assert checked == 500
