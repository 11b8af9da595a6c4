"""simulate_push_plan runs a plan after its first push once per distinct
orientation on Python floats (PushSimulator.pusher): the same final
orientations, start by start, as every start through the array simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.parts import bracket, random_convex, random_star, rectangle, regular_polygon

from partfeeder.errors import NoDesignExists
from partfeeder.feeders.jaw import plan_push
from partfeeder.mechanics.push import push_function
from partfeeder.simulation.push import PushSimulator, simulate_plan, simulate_push_plan


def _parts(seed: int):  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    yield rectangle()
    yield bracket()
    yield regular_polygon(6)
    for n in (3, 5, 9, 20, 40):
        yield random_convex(rng, n)
        yield random_star(rng, n)


@pytest.mark.parametrize("seed", range(6))
def test_distinct_orientations_give_the_array_simulators_finals(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    checked = 0
    for part in _parts(seed):
        try:
            pp = plan_push(part)
        except NoDesignExists:
            continue
        unstable = push_function(part).unstable
        plans = [pp.reorientations,
                 [float(a) for a in rng.uniform(0, 2 * math.pi, 4)],  # any plan, verified or not
                 [0.0, -0.0, math.pi]]
        for reo in plans:
            for n_random, s in ((32, 0), (200, seed)):
                got = simulate_push_plan(part, reo, pp.period, pp.final_orientation,
                                         unstable=unstable, n_random=n_random, seed=s)
                want = simulate_plan(PushSimulator(part), reo, pp.period, pp.final_orientation,
                                     unstable, n_random=n_random, seed=s)
                assert np.array_equal(got.initial, want.initial)
                assert got.final.dtype == want.final.dtype
                assert np.array_equal(got.final, want.final)
                assert got.verified == want.verified
                assert got.success_rate == want.success_rate == float(np.mean(got.ok))
                assert got.verified == bool(np.all(got.ok))
                checked += 1
    assert checked >= 20
