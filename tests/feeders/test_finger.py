"""Pull plans on the generic planner (spec 4.2-4.4), cross-checked and simulated."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from tests.parts import (
    bracket,
    hexagon,
    pocket,
    random_convex,
    random_star,
    rectangle,
    square,
    square_off_center,
    triangle,
)

from partfeeder.errors import NoDesignExists
from partfeeder.feeders.finger import (
    PullPlan,
    feedability,
    finger_system,
    plan_pull,
    simple_pull_plan,
    verify,
)
from partfeeder.geometry import Part
from partfeeder.planning import exhaustive_plan, shortest_plan
from partfeeder.simulation.pull import simulate_pull_plan

TWO_PI = 2 * math.pi


# ------------------------------------------------------------ response laws
def test_response_satisfies_the_planner_protocol() -> None:
    from partfeeder.planning import Response

    system, *_ = finger_system(triangle())
    assert isinstance(system.responses["pull"], Response)


@given(st.integers(0, 2**32 - 1), st.integers(3, 12), st.booleans())
def test_response_lifting_laws(seed: int, n: int, convex: bool) -> None:
    """G(s+m, a) = G(s, a) + m, G(s, a + 2pi) = G(s, a) + w m, and the images mod m
    are the pull functions' images; monotone where the check says so."""
    rng = np.random.default_rng(seed)
    part = random_convex(rng, n) if convex else random_star(rng, n)
    system, model, fs, mono = finger_system(part)
    R = system.responses["pull"]
    m = system.m
    s = rng.integers(-2 * m, 3 * m, 200)
    a = rng.uniform(-3 * TWO_PI, 3 * TWO_PI, 200)
    G = R.lifted(s, a)
    assert np.array_equal(R.lifted(s + m, a), G + m)
    assert np.array_equal(R.lifted(s, a + TWO_PI), G + R.span)
    img = np.array([fs[int(x) % m](y) for x, y in zip(s, a, strict=True)])
    assert np.array_equal(np.mod(G, m), np.mod(img, m))
    if R.monotone:
        aa = np.sort(rng.uniform(-TWO_PI, 2 * TWO_PI, 300))
        for st0 in range(m):
            g = R.lifted(np.full(aa.shape, st0), aa)
            assert np.all(np.diff(g) >= 0)
            assert np.all(R.lifted(np.full(aa.shape, st0 + 1), aa) >= g)


@given(st.integers(0, 2**32 - 1), st.integers(3, 12))
def test_preimage_matches_brute_force(seed: int, n: int) -> None:
    rng = np.random.default_rng(seed)
    system, *_ = finger_system(random_convex(rng, n))
    R = system.responses["pull"]
    m = system.m
    grid = np.linspace(-TWO_PI, 2 * TWO_PI, 6001)[1:-1]
    for _ in range(10):
        s = int(rng.integers(0, m))
        lo = int(rng.integers(-m, 2 * m))
        hi = lo + int(rng.integers(0, m))
        a, b = R.preimage(np.array([s]), np.array([lo]), np.array([hi]))
        g = R.lifted(np.full(grid.shape, s), grid)
        inside = (g >= lo) & (g <= hi)
        pred = (grid > a[0]) & (grid < b[0])
        near = np.min(np.abs(grid[:, None] - np.array([a[0], b[0]])[None, :]), axis=1) < 2e-3
        assert np.array_equal(inside[~near], pred[~near])


# ------------------------------------------------------------ convex parts
@pytest.mark.slow
def test_shortest_equals_exhaustive_on_300_random_convex_parts() -> None:
    """Done-means: shortest pull-plan lengths agree with exhaustive search on >= 300
    random convex parts, monotonicity (Thm 4.5) holds on them, every plan simulates,
    and Lemma 4.6's simple plan orients the part where it applies and is never shorter."""
    rng = np.random.default_rng(4)
    agreed = simple_checked = 0
    lengths = []
    for _ in range(300):
        part = random_convex(rng, int(rng.integers(3, 12)))
        system, model, fs, mono = finger_system(part)
        assert mono.monotone, (mono.witness, part.vertices.tolist())
        sp = shortest_plan(system)
        ex = exhaustive_plan(system)
        assert sp.length == ex.length, part.vertices.tolist()
        assert np.unique(sp.run()).size == 1
        pp = PullPlan(part, model, fs, sp, mono, "shortest_plan")
        sim = verify(pp, n_random=20)
        assert sim.verified, (sim.success_rate, part.vertices.tolist())
        lengths.append(sp.length)
        agreed += 1
        simple = simple_pull_plan(model, fs)
        if simple is not None:
            states = np.arange(system.m)
            for th in simple:
                states = np.unique(system.apply(states, "pull", th))
            assert states.size == 1
            assert 1 + len(simple) >= sp.length
            vstar = int(np.argmax([f.right_keep for f in fs]))
            assert int(states[0]) == vstar
            ssim = simulate_pull_plan(part, simple, int(model.stable[vstar]), n_random=10)
            assert ssim.verified
            simple_checked += 1
    assert agreed == 300
    assert simple_checked >= 250
    assert max(lengths) >= 3  # the sample is not trivial


def test_canonical_parts() -> None:
    pp = plan_pull(triangle())
    assert pp.planner == "shortest_plan" and pp.plan.length == 3
    assert verify(pp).verified
    pp = plan_pull(square_off_center())
    assert pp.symmetry == 1 and verify(pp).verified


@pytest.mark.parametrize("make,q,length", [(square, 4, 1), (hexagon, 6, 1), (rectangle, 2, 2)])
def test_symmetric_parts_are_oriented_up_to_symmetry(make, q, length) -> None:  # type: ignore[no-untyped-def]
    part = make()
    pp = plan_pull(part)
    assert pp.symmetry == q and pp.plan.system.m == pp.model.m // q
    assert pp.plan.length == length
    sim = verify(pp, n_random=200)
    assert sim.verified and len(sim.equivalent) == q
    # not up to symmetry: a single vertex is never reached
    fin = set(int(x) for x in sim.final)
    assert len(fin) == q


def test_a_wrong_plan_fails_in_simulation() -> None:
    """The verification can fail: dropping the last pull leaves several vertices."""
    pp = plan_pull(square_off_center())
    vi = int(pp.model.stable[pp.final_state])
    sim = simulate_pull_plan(pp.part, pp.reorientations[:-1], vi, n_random=50)
    assert not sim.verified and sim.success_rate < 1
    assert len(set(sim.final.tolist())) >= 2


# -------------------------------------------------------- non-convex parts
def test_bracket_non_monotonic_plan() -> None:
    pp = plan_pull(bracket())
    assert not pp.monotonicity.monotone and pp.planner == "exhaustive_plan"
    assert pp.plan.length == 3
    assert verify(pp).verified
    with pytest.raises(ValueError, match="monotonic"):
        shortest_plan(pp.plan.system)


def test_pocket_cannot_be_fed_and_says_why() -> None:
    part = pocket()
    system, model, fs, mono = finger_system(part)
    fe = feedability(system)
    assert not fe.feedable
    assert fe.separated == ((0, 2), (1, 2))
    assert fe.reachable == ((0, 1), (0, 1), (2,))
    with pytest.raises(NoDesignExists, match=r"v1 \(-4, 0\) and v3 \(2\.5, 2\.3\) can never be"):
        plan_pull(part)
    with pytest.raises(NoDesignExists):
        exhaustive_plan(system)


def test_max_nodes_bound_is_reported() -> None:
    with pytest.raises(NoDesignExists, match="gave up after 1 sets"):
        plan_pull(bracket(), max_nodes=1)


def test_feedability_agrees_with_exhaustive_on_random_stars() -> None:
    """Pair-graph feedability and exhaustive search agree; plans simulate."""
    rng = np.random.default_rng(8)
    nonmono = 0
    for _ in range(40):
        part = random_star(rng, int(rng.integers(4, 10)))
        system, model, fs, mono = finger_system(part)
        nonmono += not mono.monotone
        fe = feedability(system)
        try:
            ex = exhaustive_plan(system)
        except NoDesignExists:
            assert not fe.feedable
            continue
        assert fe.feedable
        pp = PullPlan(part, model, fs, ex, mono, "exhaustive_plan")
        assert verify(pp, n_random=20).verified
        if mono.monotone and system.symmetry == 1:
            assert shortest_plan(system).length == ex.length
    assert nonmono >= 10


def test_two_stable_vertices() -> None:
    """Degenerate: an obtuse triangle has only two stable vertices for the finger."""
    part = Part.from_vertices([[0, 0], [10, 0], [1, 1]])
    pp = plan_pull(part)
    assert pp.model.m == 2
    assert pp.model.stable_points.tolist() == [[0.0, 0.0], [10.0, 0.0]]
    assert pp.plan.length == 2 and verify(pp).verified
