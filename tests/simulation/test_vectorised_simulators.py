"""The O(log n) simulators (PushSimulator, SqueezeSimulator, PushGraspSimulator,
vectorised fence traversal) against the contact-by-contact reference
simulations, start by start, on random parts: at random directions, exactly
on every edge normal and its antipode, just beside them, and on the basin
boundaries (unstable equilibria), where the rules' ties are decided."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import bracket, random_convex, random_star, rectangle, regular_polygon

from partfeeder.feeders.fences.model import side_offset
from partfeeder.geometry.random import near_regular_part
from partfeeder.mechanics.push import edge_contact_directions, push_function
from partfeeder.mechanics.squeeze import on_full_circle, squeeze_function
from partfeeder.planning.system import nearest_on_circle
from partfeeder.simulation.fences import simulate_fence_design, simulate_fence_traversal
from partfeeder.simulation.push import PushSimulator, initial_orientations, simulate_push
from partfeeder.simulation.squeeze import (
    PushGraspSimulator,
    SqueezeSimulator,
    simulate_push_grasp,
    simulate_squeeze,
)

TWO_PI = 2 * math.pi


def _same(a: float, b: float) -> bool:
    return abs(math.remainder(a - b, TWO_PI)) <= 1e-12


def _probes(part, rng: np.random.Generator) -> np.ndarray:  # type: ignore[no-untyped-def]
    th = edge_contact_directions(part)
    b = push_function(part).unstable
    s = on_full_circle(squeeze_function(part)).unstable
    return np.concatenate([rng.uniform(0, TWO_PI, 40), th, th + 1e-7, th - 1e-7,
                           th - math.pi, b, s, s + 1e-7])


def _parts(seed: int):  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    yield rectangle()
    yield bracket()
    yield regular_polygon(6)
    yield near_regular_part(12, rng)
    for n in (3, 5, 9, 20):
        yield random_convex(rng, n)
        yield random_star(rng, n)


@pytest.mark.parametrize("offset", [0.0, 0.25, -0.4])
def test_push_simulator_matches_contact_by_contact(offset: float) -> None:
    rng = np.random.default_rng(1)
    checked = 0
    for part in _parts(11):
        sim = PushSimulator(part, offset=offset)
        for p in _probes(part, rng):
            try:
                ref = simulate_push(part, float(p), offset=offset)
            except RuntimeError:  # so much friction that the part never settles
                with pytest.raises(RuntimeError):
                    sim([p])
                continue
            assert _same(ref, float(sim([p])[0])), (part.name, p)
            checked += 1
    assert checked > 500


def test_squeeze_and_push_grasp_simulators_match_contact_by_contact() -> None:
    rng = np.random.default_rng(2)
    for part in _parts(12):
        sq, pg = SqueezeSimulator(part), PushGraspSimulator(part)
        phis = _probes(part, rng)
        for p, f, g in zip(phis, sq(phis), pg(phis), strict=True):
            assert _same(simulate_squeeze(part, float(p)), float(f)), (part.name, p)
            assert _same(simulate_push_grasp(part, float(p)), float(g)), (part.name, p)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(3, 40))
def test_random_parts_hypothesis(seed: int, n: int) -> None:
    rng = np.random.default_rng(seed)
    part = random_star(rng, n) if seed % 2 else random_convex(rng, n)
    phis = _probes(part, rng)
    fp, fs = PushSimulator(part)(phis), SqueezeSimulator(part)(phis)
    for p, a, b in zip(phis, fp, fs, strict=True):
        assert _same(simulate_push(part, float(p)), float(a))
        assert _same(simulate_squeeze(part, float(p)), float(b))


@pytest.mark.parametrize("friction", [0.0, 0.3])
def test_fence_design_simulation_matches_traversals(friction: float) -> None:
    rng = np.random.default_rng(3)
    part = bracket()
    fences = [("left", -0.6), ("right", 0.4), ("right", 1.1), ("left", -0.2), ("left", -1.3)]
    unstable = push_function(part, offset=side_offset("left", friction)).unstable
    sim = simulate_fence_design(part, fences, TWO_PI, 0.0, friction=friction,
                                exit_angle=(0.01, -0.02), n_random=50, seed=4,
                                unstable=unstable)
    assert len(sim.initial) == 3 * len(unstable) + 50
    for p, f in zip(sim.initial, sim.final, strict=True):
        ref = simulate_fence_traversal(part, fences, float(p), friction=friction,
                                       exit_angle=(0.01, -0.02))[-1]
        assert _same(ref, float(f))
    del rng


def test_start_set_is_every_basin_plus_the_random_ones() -> None:
    b = np.array([0.5, 2.0, 4.0])
    init = initial_orientations(b, n_random=32, seed=0)
    assert len(init) == 3 * 3 + 32
    mids = init[:3]
    assert np.allclose(mids, [1.25, 3.0, (4.0 + 0.5 + TWO_PI) / 2 % TWO_PI])


@given(values=st.lists(st.floats(-20, 20), min_size=1, max_size=30),
       positions=st.lists(st.floats(0, 6.28), min_size=1, max_size=30, unique=True))
def test_nearest_on_circle_against_dense_argmin(values: list[float],
                                                positions: list[float]) -> None:
    v, pos = np.array(values), np.array(positions)
    got = nearest_on_circle(v, pos, TWO_PI)
    diff = np.abs((v[:, None] - pos[None, :] + math.pi) % TWO_PI - math.pi)
    best = diff.min(axis=1)
    assert np.allclose(diff[np.arange(len(v)), got], best, atol=1e-12)
