"""Squeeze and push-grasp plans: the generic planner against the exhaustive
set search and Goldberg's greedy algorithm, every plan verified by the exact
simulation; symmetric parts; the JSON design and its re-simulation."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import (
    bracket,
    hexagon,
    random_convex,
    random_star,
    rectangle,
    square,
    square_off_center,
    triangle,
)

from partfeeder.errors import InvalidDesign, InvalidInput
from partfeeder.feeders.gripper import (
    KINDS,
    SCHEMA,
    StepMapResponse,
    goldberg_plan,
    grasp_system,
    plan_grasp,
    resimulate,
    squeeze_plan_json,
    verify,
)
from partfeeder.feeders.jaw import quotient
from partfeeder.mechanics.squeeze import StepMap, push_grasp_function, squeeze_function
from partfeeder.planning import ShiftResponse, exhaustive_plan
from partfeeder.simulation.designs import resimulate as resimulate_any
from partfeeder.simulation.squeeze import simulate_grasp_plan

PI = math.pi


def _check(part, kind: str) -> int:  # type: ignore[no-untyped-def]
    gp = plan_grasp(part, kind)
    ex = exhaustive_plan(grasp_system(part, kind))
    gr = goldberg_plan(part, kind)
    where = (kind, part.vertices.tolist())
    assert gp.plan.length == ex.length == gr.length, where
    sim = verify(gp, n_random=10)
    assert sim.verified, where
    gsim = simulate_grasp_plan(part, kind, gr.reorientations, gp.period, gr.final_orientation,
                               n_random=10)
    assert gsim.verified, where
    # the planner's margins are real: every chosen reorientation sits inside its interval
    for s in gp.plan.steps[1:]:
        assert s.interval is not None and s.interval[0] < s.reorientation < s.interval[1]
    return gp.plan.length


@pytest.mark.slow
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("shape", ["convex", "star"])
def test_plans_match_exhaustive_and_greedy(kind: str, shape: str) -> None:
    """160 random small parts per shape and kind (320 per kind): shortest plan
    length == exhaustive search == Goldberg's greedy; both plans verified."""
    seeds = {("squeeze", "convex"): 101, ("squeeze", "star"): 102,
             ("push-grasp", "convex"): 201, ("push-grasp", "star"): 202}
    rng = np.random.default_rng(seeds[(kind, shape)])
    make = random_convex if shape == "convex" else random_star
    lengths = []
    outside = 0
    for _ in range(160):
        part = make(rng, int(rng.integers(3, 10)))
        lengths.append(_check(part, kind))
        if kind == "push-grasp":
            H = push_grasp_function(part)
            v = np.asarray(H.value)
            outside += int(np.any((v <= H.lower) | (v >= H.upper)))
    assert len(lengths) == 160
    assert max(lengths) >= 3  # the sample is not trivial
    if kind == "push-grasp":
        # push-grasp maps whose values leave their own step (StepMapResponse) are exercised
        assert outside >= 10


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 14), convex=st.booleans(),
       kind=st.sampled_from(KINDS))
def test_plans_on_hypothesis_parts(seed: int, n: int, convex: bool, kind: str) -> None:
    rng = np.random.default_rng(seed)
    part = random_convex(rng, n) if convex else random_star(rng, n)
    _check(part, kind)


@pytest.mark.parametrize(
    ("make", "kind", "period", "length"),
    [
        (square, "squeeze", PI / 2, 1),
        (rectangle, "squeeze", PI, 2),
        (hexagon, "squeeze", PI / 3, 1),
        (square_off_center, "squeeze", PI / 2, 1),
        (triangle, "squeeze", PI, 3),
        (square, "push-grasp", PI / 2, 1),
        (rectangle, "push-grasp", PI, 2),
        (hexagon, "push-grasp", PI / 3, 1),
        (square_off_center, "push-grasp", 2 * PI, 4),
        (triangle, "push-grasp", 2 * PI, 3),
    ],
)
def test_symmetric_parts(make, kind: str, period: float, length: int) -> None:  # type: ignore[no-untyped-def]
    part = make()
    gp = plan_grasp(part, kind)
    assert gp.period == pytest.approx(period, abs=1e-12)
    assert gp.plan.length == length
    assert gp.symmetric == (period < 2 * PI - 1e-9)
    assert 0 <= gp.final_orientation < gp.period
    assert verify(gp, n_random=100).verified
    if kind == "squeeze":
        assert gp.period <= PI + 1e-12


def test_rectangle_squeeze_plan_in_detail() -> None:
    """Rectangle 3x1: squeeze-stable at 0 (step 36.9° wide) and 90° (143.1°);
    the second squeeze must move 0° into the wide step: |alpha| in (18.4°, 71.6°)."""
    gp = plan_grasp(rectangle(), "squeeze")
    assert gp.final_orientation == pytest.approx(PI / 2)
    (a,) = gp.reorientations
    assert math.atan(1 / 3) < abs(a) < PI / 2 - math.atan(1 / 3)
    lo, hi = gp.plan.steps[1].interval
    assert gp.plan.steps[1].margin == pytest.approx((hi - lo) / 2)


def test_step_map_response_equals_shift_response() -> None:
    """On a squeeze function (values inside their steps) the step-map response
    used for push-grasps agrees with the jaw's ShiftResponse."""
    rng = np.random.default_rng(9)
    for k in range(30):
        part = random_convex(rng, 8) if k % 2 else random_star(rng, 8)
        fq, _ = quotient(squeeze_function(part))
        a = ShiftResponse.of(fq, fq.stable)
        b = StepMapResponse.of(StepMap.from_step_function(fq), fq.stable)
        m = fq.n_stable
        s = rng.integers(-2 * m, 3 * m, 200)
        al = rng.uniform(-7, 7, 200)
        np.testing.assert_array_equal(a.lifted(s, al), b.lifted(s, al))
        t = rng.integers(-2 * m, 3 * m, 200)
        for x, y in zip(a.preimage(s, t, t + 1), b.preimage(s, t, t + 1), strict=True):
            np.testing.assert_allclose(x, y)
        np.testing.assert_allclose(a.breakpoints(1), b.breakpoints(1))


def test_unknown_kind() -> None:
    with pytest.raises(InvalidInput, match="unknown grasp"):
        plan_grasp(square(), "pinch")


def test_json_follows_conventions() -> None:
    part = bracket()
    for kind in KINDS:
        gp = plan_grasp(part, kind)
        d = json.loads(json.dumps(squeeze_plan_json(gp, verify(gp, n_random=50).verified)))
        assert d["schema"] == SCHEMA and d["kind"] == kind and d["verified"] is True
        for key in ("part", "stable_orientations", "period", "final_orientation", "reorientations",
                    "model", "steps"):
            assert key in d
        so = d["stable_orientations"]
        assert so == sorted(so) and all(0 <= x < 2 * PI for x in so)
        assert 0 < d["period"] <= 2 * PI and 0 <= d["final_orientation"] < d["period"]
        assert len(d["reorientations"]) == d["squeezes"] - 1 == len(d["steps"]) - 1
        # the final orientation is one of the stable orientations (mod period)
        assert min(abs(math.remainder(x - d["final_orientation"], d["period"])) for x in so) < 1e-9
        for st_ in d["steps"][1:]:
            lo, hi = st_["interval"]
            assert lo < st_["reorientation"] < hi
            assert st_["margin"] == pytest.approx((hi - lo) / 2)
    sq = squeeze_plan_json(plan_grasp(part, "squeeze"), True)
    assert sq["period"] <= PI  # a squeeze cannot tell opposite orientations apart


def test_resimulate_round_trip_and_errors() -> None:
    for kind in KINDS:
        gp = plan_grasp(triangle(), kind)
        d = json.loads(json.dumps(squeeze_plan_json(gp, True)))
        rep = resimulate_any(d, n_random=40, seed=1)
        assert rep["verified"] and rep["success_rate"] == 1.0 and rep["kind"] == kind
        wrong = dict(d, final_orientation=(d["final_orientation"] + 0.5) % d["period"])
        assert not resimulate(wrong, n_random=20)["verified"]
        if gp.plan.length > 1:
            short = dict(d, reorientations=d["reorientations"][:-1])
            assert resimulate(short, n_random=20)["success_rate"] < 1.0
    d = squeeze_plan_json(plan_grasp(square(), "squeeze"), True)
    with pytest.raises(InvalidDesign, match="missing or has a bad field"):
        resimulate({k: v for k, v in d.items() if k != "reorientations"})
    with pytest.raises(InvalidDesign, match="unknown kind"):
        resimulate(dict(d, kind="pinch"))
    with pytest.raises(InvalidDesign, match="bad period"):
        resimulate(dict(d, period=-1.0))


@pytest.mark.slow
def test_demo_section(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from partfeeder.demos.squeeze import demo_section

    sec = demo_section(tmp_path / "demo")
    assert sec.verified
    for f in sec.files:
        assert (tmp_path / "demo" / f).stat().st_size > 0
    assert json.loads((tmp_path / "demo" / "push-grasp-plan.json").read_text())["verified"]
