"""Fence designs: optimality against the exhaustive search, completeness
(Theorem 3.10) on 1000 random polygons, friction, modular fences, quality
costs, JSON and re-simulation."""

import copy
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import bracket, hexagon, random_convex, random_star, rectangle, square, triangle

from partfeeder.errors import InvalidDesign, InvalidInput, NoDesignExists
from partfeeder.feeders.fences import (
    FenceModel,
    design_fences,
    fence_system,
    resimulate,
    verify_design,
)
from partfeeder.feeders.fences.design import SCHEMA, design_and_verify, fence_design_json
from partfeeder.geometry.random import near_regular_part, random_convex_part, random_simple_part
from partfeeder.mechanics.construct import worst_case_part
from partfeeder.planning import exhaustive_plan


def _sides_ok(design) -> None:  # type: ignore[no-untyped-def]
    for f in design.fences:
        assert (-math.pi / 2 < f.angle < 0) if f.side == "left" else (0 < f.angle < math.pi / 2)


@pytest.mark.slow
def test_shortest_length_equals_exhaustive_on_500_small_parts() -> None:
    rng = np.random.default_rng(31)
    checked = 0
    for k in range(500):
        make = random_convex if k % 2 else random_star
        part = make(rng, int(rng.integers(3, 9)))
        d = design_fences(part)
        ex = exhaustive_plan(fence_system(part))
        assert d.length == ex.length, part.vertices.tolist()
        assert np.all(d.plan.run() == d.plan.final_state)
        checked += 1
    assert checked == 500


def test_friction_and_modular_lengths_equal_exhaustive() -> None:
    rng = np.random.default_rng(5)
    compared = 0
    for k in range(120):
        part = (random_convex if k % 2 else random_star)(rng, int(rng.integers(3, 8)))
        model = (FenceModel(friction=float(rng.uniform(0.05, 0.6))) if k % 3 else
                 FenceModel(angles=(-math.pi / 4, math.pi / 4, -math.pi / 8, math.pi / 3)))
        try:
            system = fence_system(part, model)
        except NoDesignExists:
            continue
        try:
            ex = exhaustive_plan(system).length
        except NoDesignExists:
            ex = None
        try:
            got = design_fences(part, model).length
        except NoDesignExists:
            got = None
        assert got == ex, (part.vertices.tolist(), model)
        compared += 1
    assert compared >= 100


def _polygons(rng: np.random.Generator, count: int):  # type: ignore[no-untyped-def]
    for k in range(count):
        kind = k % 4
        n = int(rng.integers(3, 16))
        if kind == 0:
            yield random_convex_part(n, rng)
        elif kind == 1:
            yield random_simple_part(max(n, 4), rng)
        elif kind == 2:
            yield near_regular_part(max(n, 5), rng, jitter=0.03)
        else:
            yield random_convex_part(n, rng, aspect=float(rng.uniform(1.0, 4.0)))


@pytest.mark.slow
def test_1000_random_polygons_get_verified_frictionless_designs() -> None:
    """Theorem 3.10: every polygonal part has a fence design; none missing."""
    rng = np.random.default_rng(2026)
    lengths = []
    for part in _polygons(rng, 1000):
        d = design_fences(part)
        _sides_ok(d)
        sim = verify_design(d, n_random=4, seed=len(lengths))
        assert sim.verified, part.vertices.tolist()
        lengths.append(d.length)
    assert len(lengths) == 1000
    assert max(lengths) >= 10  # the near-regular ones need long designs


@pytest.mark.parametrize("n", [6, 15, 30])
def test_worst_case_parts_need_long_designs(n: int) -> None:
    d = design_fences(worst_case_part(n))
    assert d.length >= n - 1  # Omega(n) fences (spec 3.4, Chen and Ierardi)
    assert design_fences(worst_case_part(n), algorithm="graph").length == d.length
    assert verify_design(d, n_random=20).verified


@pytest.mark.parametrize("part", [square(), hexagon(), rectangle(), triangle(), bracket()],
                         ids=lambda p: p.name)
@pytest.mark.parametrize("mu", [0.0, 0.2, 0.5])
def test_canonical_parts_with_friction_verify(part, mu: float) -> None:  # type: ignore[no-untyped-def]
    try:
        design, sim, data = design_and_verify(part, FenceModel(friction=mu), n_random=50)
    except NoDesignExists as exc:
        assert "no fence design" in str(exc) or "stable edge" in str(exc)
        return
    assert sim.verified and data["verified"]
    phi = math.atan(mu)
    assert all(abs(f.angle) > phi for f in design.fences)


def test_friction_designs_verify_on_random_parts() -> None:
    rng = np.random.default_rng(11)
    found = infeasible = 0
    for k in range(80):
        part = (random_convex if k % 2 else random_star)(rng, int(rng.integers(3, 12)))
        mu = float(rng.uniform(0.05, 0.8))
        try:
            d = design_fences(part, FenceModel(friction=mu))
        except NoDesignExists:
            infeasible += 1
            continue
        assert all(abs(f.angle) > math.atan(mu) for f in d.fences)
        assert verify_design(d, n_random=20).verified, (part.vertices.tolist(), mu)
        found += 1
    assert found >= 40


def test_friction_matters_for_the_simulation() -> None:
    # a design made for mu=0.3 is simulated with the friction it was made for;
    # simulated frictionless, the left/right stable edges change and it can fail
    rng = np.random.default_rng(3)
    differs = 0
    for _ in range(40):
        part = random_star(rng, 9)
        try:
            d = design_fences(part, FenceModel(friction=0.4))
        except NoDesignExists:
            continue
        data = fence_design_json(d, True)
        assert resimulate(data, n_random=10)["verified"]
        data0 = dict(data, friction=0.0)
        differs += not resimulate(data0, n_random=10)["verified"]
    assert differs > 0


def test_modular_design_uses_only_the_given_angles() -> None:
    angles = (-math.pi / 4, math.pi / 4)
    d = design_fences(bracket(), FenceModel(angles=angles))
    free = design_fences(bracket())
    assert d.length >= free.length
    for f in d.fences:
        assert min(abs(f.angle - a) for a in angles) < 1e-12
        if f.margin is not None:
            assert f.margin > 0
    assert verify_design(d, n_random=100).verified


def test_modular_infeasible_is_reported() -> None:
    # only right fences at 45 degrees: every reorientation is -45 degrees, a
    # constant map, which never collapses two orientations of the bracket
    with pytest.raises(NoDesignExists, match="no fence design orients"):
        design_fences(bracket(), FenceModel(angles=(math.pi / 4,)))


def test_friction_infeasible_is_reported() -> None:
    with pytest.raises(NoDesignExists):
        design_fences(bracket(), FenceModel(friction=0.3, min_angle=math.radians(80),
                                            max_angle=math.radians(85)))


def test_angle_bounds_are_respected() -> None:
    lo, hi = math.radians(20), math.radians(60)
    rng = np.random.default_rng(8)
    for _ in range(30):
        part = random_star(rng, 8)
        try:
            d = design_fences(part, FenceModel(min_angle=lo, max_angle=hi))
        except NoDesignExists:
            continue
        assert all(lo < abs(f.angle) < hi for f in d.fences)
        assert verify_design(d, n_random=10).verified


def _same_side_runs(d) -> int:  # type: ignore[no-untyped-def]
    return sum(a.side == b.side for a, b in zip(d.fences, d.fences[1:], strict=False))


def _longest_run(d) -> int:  # type: ignore[no-untyped-def]
    best = run = 1
    for a, b in zip(d.fences, d.fences[1:], strict=False):
        run = run + 1 if a.side == b.side else 1
        best = max(best, run)
    return best


def test_quality_costs() -> None:
    rng = np.random.default_rng(17)
    for _ in range(25):
        part = random_star(rng, int(rng.integers(4, 10)))
        short = design_fences(part)
        alt = design_fences(part, alternate=True)
        assert _same_side_runs(alt) <= _same_side_runs(short)
        assert alt.algorithm == "dijkstra"
        assert verify_design(alt, n_random=10).verified
        for k in (1, 2):
            try:
                lim = design_fences(part, max_same_side=k)
            except NoDesignExists:
                continue
            assert _longest_run(lim) <= k
            assert lim.length >= short.length
            assert verify_design(lim, n_random=10).verified
        # without a binding limit the cheapest design is a shortest one
        assert design_fences(part, max_same_side=10_000).length == short.length


def test_json_fields_and_resimulate_round_trip() -> None:
    d, sim, data = design_and_verify(bracket(), FenceModel(friction=0.2), n_random=20)
    assert data["schema"] == SCHEMA and data["verified"] is True
    for key in ("part", "stable_orientations", "period", "final_orientation", "fences",
                "friction", "belt_width", "model"):
        assert key in data
    assert len(data["fences"]) == d.length
    for f in data["fences"]:
        assert {"side", "angle", "reorientation", "margin", "position", "length"} <= set(f)
    assert data["fences"][0]["reorientation"] is None
    assert 0 <= data["final_orientation"] < data["period"]
    rep = resimulate(data, n_random=30)
    assert rep["verified"] and rep["success_rate"] == 1.0
    # a tampered design fails: flip a fence's side and mirror its angle
    bad = copy.deepcopy(data)
    k = len(bad["fences"]) - 1
    bad["fences"][k]["side"] = "right" if bad["fences"][k]["side"] == "left" else "left"
    bad["fences"][k]["angle"] = -bad["fences"][k]["angle"]
    if d.length > 1:
        assert not resimulate(bad, n_random=30)["verified"]


def test_resimulate_rejects_bad_designs() -> None:
    data = fence_design_json(design_fences(bracket()), True)
    with pytest.raises(InvalidDesign, match="side"):
        resimulate(dict(data, fences=[{"side": "up", "angle": 0.3}]))
    with pytest.raises(InvalidDesign, match="outside"):
        resimulate(dict(data, fences=[{"side": "left", "angle": 0.3}]))
    with pytest.raises(InvalidDesign, match="no fences"):
        resimulate(dict(data, fences=[]))
    with pytest.raises(InvalidDesign):
        resimulate({k: v for k, v in data.items() if k != "fences"})


def test_unknown_algorithm() -> None:
    with pytest.raises(InvalidInput, match="algorithm"):
        design_fences(bracket(), algorithm="magic")


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 14),
       angle=st.floats(0, 2 * math.pi), mu=st.sampled_from([0.0, 0.25]))
def test_design_is_invariant_under_rigid_motions(seed: int, n: int, angle: float,
                                                 mu: float) -> None:
    part = random_star(np.random.default_rng(seed), n)
    moved = part.transformed(angle, (3.0, -2.0))
    try:
        a = design_fences(part, FenceModel(friction=mu))
    except NoDesignExists:
        with pytest.raises(NoDesignExists):
            design_fences(moved, FenceModel(friction=mu))
        return
    b = design_fences(moved, FenceModel(friction=mu))
    assert a.length == b.length
    assert verify_design(b, n_random=5).verified


def test_exit_angle_is_part_of_the_model() -> None:
    from partfeeder.feeders.fences.model import reorientation

    e = math.radians(4)
    d = design_fences(bracket(), FenceModel(exit_angle=e))
    for prev, f in zip(d.fences, d.fences[1:], strict=False):
        assert f.reorientation == pytest.approx(reorientation(prev.side, f.angle, e))
    data = fence_design_json(d, True)
    assert resimulate(data, n_random=50)["verified"]
    # the same fences with the ideal tip assumed need not work: the model matters
    ideal = design_fences(bracket())
    assert [f.angle for f in ideal.fences[1:]] != pytest.approx([f.angle for f in d.fences[1:]])


@pytest.mark.parametrize("algorithm", ["output-sensitive", "graph", "bfs"])
def test_one_stable_orientation_needs_one_fence(algorithm: str) -> None:
    from partfeeder.mechanics.construct import part_from_step_function
    from partfeeder.mechanics.steps import StepFunction

    part = part_from_step_function(StepFunction.from_steps([1.0], [0.0]))
    d, sim, data = design_and_verify(part, algorithm=algorithm, n_random=20)
    assert d.system.m == 1 and d.length == 1 and sim.verified
    assert data["min_margin"] is None and data["fences"][0]["reorientation"] is None
    assert design_fences(part, max_same_side=1).length == 1
