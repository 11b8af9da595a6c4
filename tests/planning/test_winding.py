"""Responses that wind (``G(s, a + C) = G(s, a) + w m``, the pulling finger on a
symmetric part): the interval planners against the exhaustive set search and
the finger's simulation, and the shared level-BFS skeleton."""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from tests.parts import hexagon, random_convex, random_star, rectangle, regular_polygon, square
from tests.planning.opaque import Opaque

from partfeeder.errors import InvalidInput, NoDesignExists
from partfeeder.feeders.finger import PullPlan, finger_system, plan_pull, verify
from partfeeder.feeders.jaw import jaw_system
from partfeeder.geometry import Part
from partfeeder.planning import (
    cheapest_plan,
    exhaustive_plan,
    find_plan,
    graph_plan,
    level_search,
    shortest_plan,
    winding_of,
)
from partfeeder.planning.intervals import _INF

TWO_PI = 2 * math.pi
INTERVAL_PLANNERS = (shortest_plan, graph_plan, cheapest_plan, find_plan)


def symmetric_part(rng: np.random.Generator, q: int, k: int, convex: bool) -> Part:
    """A part with ``q``-fold rotational symmetry about the origin: ``k`` random
    vertices in one sector, rotated ``q`` times (their hull when ``convex``,
    else the star-shaped polygon through them); ``k`` is raised to give at
    least three vertices."""
    k = max(k, -(-3 // q))
    ang = np.sort(rng.uniform(0.0, TWO_PI / q, k))
    rad = rng.uniform(0.5, 1.5, k)
    turns = TWO_PI * np.arange(q)[:, None] / q
    a = (ang[None, :] + turns).ravel()
    r = np.tile(rad, q)
    pts = np.column_stack([r * np.cos(a), r * np.sin(a)])
    if convex:
        from scipy.spatial import ConvexHull

        pts = pts[ConvexHull(pts).vertices]
    return Part.from_vertices(pts.tolist(), name=f"sym{q}")


def _check(part: Part) -> tuple[int, int, int]:
    """Every interval planner finds a plan as short as the exhaustive search,
    which orients the part up to symmetry in the discrete model and in the
    finger's simulation.  Returns (m, winding, length)."""
    system, model, fs, mono = finger_system(part)
    assert mono.monotone, part.vertices.tolist()
    ex = exhaustive_plan(system)
    for planner in INTERVAL_PLANNERS:
        p = planner(system)
        assert p.length == ex.length, (planner.__name__, part.vertices.tolist())
        assert np.unique(p.run()).size == 1
    pp = PullPlan(part, model, fs, shortest_plan(system), mono, "shortest_plan")
    sim = verify(pp, n_random=20)
    assert sim.verified, (sim.success_rate, part.vertices.tolist())
    return system.m, winding_of(system.responses["pull"]), ex.length


def test_winding_of() -> None:
    system, *_ = finger_system(rectangle())
    assert winding_of(system.responses["pull"]) == 2
    assert winding_of(jaw_system(rectangle()).responses["push"]) == 1
    assert winding_of(Opaque(system.responses["pull"])) == 1  # type: ignore[arg-type]
    for bad in (0, -2, True, 1.5, "2"):
        with pytest.raises(InvalidInput, match="winding must be a positive integer"):
            winding_of(SimpleNamespace(monotone=True, winding=bad))  # type: ignore[arg-type]


@pytest.mark.parametrize("make,q", [(square, 4), (rectangle, 2), (hexagon, 6),
                                    (lambda: regular_polygon(5), 5),
                                    (lambda: regular_polygon(8, phase=0.3), 8)])
def test_canonical_symmetric_parts(make, q) -> None:  # type: ignore[no-untyped-def]
    m, w, _ = _check(make())
    assert w == q


@pytest.mark.slow
def test_symmetric_parts_against_exhaustive() -> None:
    """Random q-fold symmetric parts (convex hulls and star-shaped polygons, COM at
    the centre): shortest = exhaustive length for every interval planner; the
    sample includes parts on which the winding matters."""
    rng = np.random.default_rng(1)
    checked = wound = needs_lifts = 0
    for it in range(300):
        part = symmetric_part(rng, int(rng.integers(2, 5)), int(rng.integers(1, 9)), it % 2 == 0)
        system, *_, mono = finger_system(part)
        if not mono.monotone or system.symmetry == 1:
            continue
        m, w, length = _check(part)
        checked += 1
        wound += m > 1 and w > 1
        unwound = dataclasses.replace(
            system, responses={"pull": Opaque(system.responses["pull"])})
        try:
            needs_lifts += shortest_plan(unwound).length > length
        except NoDesignExists:
            needs_lifts += 1
    assert checked >= 180 and wound >= 100, (checked, wound)
    # the test can fail: ignoring the winding gives longer plans on some parts
    assert needs_lifts >= 1, needs_lifts


@given(st.integers(0, 2**32 - 1), st.integers(2, 4), st.integers(1, 4), st.booleans())
def test_random_symmetric_parts(seed: int, q: int, k: int, convex: bool) -> None:
    part = symmetric_part(np.random.default_rng(seed), q, k, convex)
    system, *_, mono = finger_system(part)
    if mono.monotone:
        _check(part)


def test_random_asymmetric_parts_unchanged() -> None:
    rng = np.random.default_rng(5)
    checked = 0
    for k in range(40):
        part = (random_convex if k % 2 else random_star)(rng, int(rng.integers(3, 9)))
        system, *_, mono = finger_system(part)
        if not mono.monotone:
            continue
        m, w, _ = _check(part)
        assert w == system.symmetry
        checked += 1
    assert checked >= 25


def test_plan_pull_uses_the_interval_planner_for_symmetric_parts() -> None:
    for part in (rectangle(), symmetric_part(np.random.default_rng(3), 3, 3, True)):
        pp = plan_pull(part)
        assert pp.symmetry > 1 and pp.planner == "shortest_plan"
        assert verify(pp, n_random=50).verified


# ------------------------------------------------------ the level skeleton
def test_level_search_reports_failure_and_the_level_limit() -> None:
    system = jaw_system(rectangle())
    m = system.m

    def nothing(tr, cur):  # type: ignore[no-untyped-def]
        return np.full(m, _INF, dtype=np.int64), np.zeros(m), np.full(m, -1, dtype=np.int64)

    with pytest.raises(NoDesignExists, match="no action sequence"):
        level_search(system, nothing)

    with pytest.raises(NoDesignExists, match="within 0 actions"):
        level_search(system, nothing, max_levels=0)
    # an oriented initial set is a one-action plan
    one = dataclasses.replace(system, initial={"push": (1, 0)})
    p = level_search(one, nothing)
    assert p.length == 1 and p.final_state == 1
