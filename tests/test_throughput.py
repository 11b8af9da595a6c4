"""Feed rates: arithmetic, input checks, and the quasi-static orientation
probabilities against brute-force sampling of the push function."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from partfeeder.errors import InvalidInput
from partfeeder.mechanics.push import push_function
from partfeeder.throughput import (
    default_spacing,
    default_speed,
    feed_rate,
    orientation_probabilities,
    orienting_feed_rate,
    trap_feed_rate,
)
from partfeeder.traps.model import stable_placements
from tests.parts import bracket, random_convex, rectangle, regular_polygon


def test_feed_rate_arithmetic() -> None:
    r = feed_rate(50.0, 125.0, 0.4)
    assert r.arrivals_per_minute == pytest.approx(24.0)
    assert r.parts_per_minute == pytest.approx(9.6)
    assert r.recirculation == pytest.approx(0.6) and r.passes == pytest.approx(2.5)
    assert feed_rate(1.0, 1.0, 0.0).to_dict()["passes"] is None
    for bad in ((0.0, 1.0, 0.5), (1.0, -1.0, 0.5), (1.0, 1.0, 1.5), (math.nan, 1.0, 0.5)):
        with pytest.raises(InvalidInput):
            feed_rate(*bad)


def test_defaults_follow_units() -> None:
    assert default_speed("mm") == 50.0 and default_speed("m") == pytest.approx(0.05)
    assert default_speed("mm", "belt") == 150.0
    p = rectangle(30.0, 40.0)
    assert default_spacing(p) == pytest.approx(2 * 50.0)


@settings(max_examples=15)
@given(st.integers(0, 10_000), st.integers(3, 9))
def test_probabilities_match_sampled_push_function(seed: int, n: int) -> None:
    """The share of uniformly random orientations the push function maps to
    each stable orientation (mod the period) is its probability."""
    part = random_convex(np.random.default_rng(seed), n)
    probs = orientation_probabilities(part)
    assert sum(p for _, p in probs) == pytest.approx(1.0)
    f = push_function(part)
    period = float(f.period())
    phi = np.random.default_rng(seed + 1).uniform(0, 2 * math.pi, 20_000)
    out = np.mod(f(phi), period)
    for o, p in probs:
        share = float(np.mean(np.abs(np.remainder(out - o + period / 2, period) - period / 2)
                              < 1e-6))
        assert share == pytest.approx(p, abs=0.02)


def test_probabilities_list_the_trap_orientations() -> None:
    for part in (bracket(), rectangle(), regular_polygon(6)):
        pl, _ = stable_placements(part)
        probs = orientation_probabilities(part)
        assert [round(p.orientation, 9) for p in pl] == [round(o, 9) for o, _ in probs]
    # symmetric: one orientation up to the period, probability 1
    assert orientation_probabilities(regular_polygon(6))[0][1] == pytest.approx(1.0)


def test_trap_and_orienting_feed_rates() -> None:
    part = rectangle(40.0, 20.0)
    r, probs = trap_feed_rate(part, math.pi / 2, speed=60.0, spacing=90.0)
    assert r.yield_ == pytest.approx(dict(probs)[math.pi / 2])
    assert r.parts_per_minute == pytest.approx(40.0 * r.yield_)
    assert trap_feed_rate(part, None)[0].yield_ == 0.0
    d = {"part": {"units": "mm", "vertices": [[0, 0, 0], [30, 0, 0], [30, 40, 0]]}}
    assert orienting_feed_rate(d, speed=100.0).parts_per_minute == pytest.approx(60.0)
