"""Monte Carlo tolerance analysis: spec parsing, Wilson intervals,
perturbations, classification cross-checked against the exact simulation, and
the margin property (action errors below every step's margin never fail)."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import bracket, random_star, rectangle, square, triangle

from partfeeder.errors import InvalidDesign, InvalidInput
from partfeeder.feeders.jaw import MODEL, plan_push, push_plan_json
from partfeeder.geometry import Part
from partfeeder.simulation.designs import resimulate
from partfeeder.validation.tolerance import (
    DEFAULT_SPEC,
    ToleranceSpec,
    classify_final,
    design_margins,
    monte_carlo,
    perturb_design,
    wilson_interval,
)


def _design(part: Part) -> dict:
    return push_plan_json(plan_push(part), True, MODEL)


# ------------------------------------------------------------------ spec
def test_parse_units_and_relative_lengths() -> None:
    s = ToleranceSpec.parse("vertex=0.1, com=2%, angle=1deg, position=0.3, mu=0.04")
    assert s.vertex == 0.1 and s.com == 0.02 and s.relative == ("com",)
    assert s.angle == pytest.approx(math.radians(1))
    r = s.resolve(50.0)
    assert r.com == pytest.approx(1.0) and r.vertex == 0.1 and r.relative == ()
    assert ToleranceSpec.parse("angle=0.01rad").angle == 0.01
    assert ToleranceSpec.parse("none").is_zero
    assert ToleranceSpec.parse(None) == DEFAULT_SPEC


def test_parse_keeps_defaults_and_reads_degrees() -> None:
    # a bare angle is in degrees, like every angle on the command line
    assert ToleranceSpec.parse("angle=0.5").angle == pytest.approx(math.radians(0.5))
    # naming one tolerance keeps the others at their defaults
    s = ToleranceSpec.parse("mu=0.1")
    assert s.mu == 0.1 and s.vertex == DEFAULT_SPEC.vertex and s.angle == DEFAULT_SPEC.angle
    assert s.relative == DEFAULT_SPEC.relative
    # a length given in part units is no longer relative
    assert "vertex" not in ToleranceSpec.parse("vertex=0.2").relative
    # "none,..." starts from zeros
    z = ToleranceSpec.parse("none, angle=1")
    assert z.vertex == z.com == z.position == z.mu == 0.0 and z.relative == ()
    assert z.angle == pytest.approx(math.radians(1))


@pytest.mark.parametrize("text, msg", [
    ("vertex", "is not NAME=VALUE"),
    ("size=1", "unknown tolerance 'size'"),
    ("angle=abc", "is not a number"),
    ("angle=-1", "must be a finite number >= 0"),
    ("angle=nan", "is not a number|finite"),
    ("mu=5%", "cannot be given in %"),
    ("vertex=1deg", "cannot be given in deg"),
    ("mu=1rad", "cannot be given in rad"),
])
def test_parse_rejects(text: str, msg: str) -> None:
    with pytest.raises(InvalidInput, match=msg):
        ToleranceSpec.parse(text)


# ----------------------------------------------------------------- Wilson
def test_wilson_known_values() -> None:
    # textbook values (Wilson 1927; Newcombe 1998 table I): 8/10 and 0/10
    lo, hi = wilson_interval(8, 10)
    assert (round(lo, 4), round(hi, 4)) == (0.4902, 0.9433)
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and round(hi, 4) == 0.2775
    assert wilson_interval(5, 0) == (0.0, 1.0)
    with pytest.raises(InvalidInput):
        wilson_interval(1, 2, confidence=1.5)


@given(n=st.integers(1, 5000), frac=st.floats(0, 1), conf=st.sampled_from([0.8, 0.95, 0.99]))
def test_wilson_properties(n: int, frac: float, conf: float) -> None:
    k = int(round(frac * n))
    lo, hi = wilson_interval(k, n, conf)
    assert 0.0 <= lo <= k / n <= hi <= 1.0
    lo2, hi2 = wilson_interval(k, n, 0.999)
    assert lo2 <= lo + 1e-12 and hi2 >= hi - 1e-12  # wider at higher confidence


# --------------------------------------------------------- classification
def test_classify_final_by_nominal_edges() -> None:
    hull = np.asarray(rectangle().hull)
    # the rectangle's contact directions are 0, pi/2, pi, 3pi/2 and period pi
    finals = np.array([0.0, 0.02, math.pi + 0.01, math.pi / 2, 2 * math.pi - 0.01])
    ok = classify_final(finals, hull, 0.0, math.pi)
    assert ok.tolist() == [True, True, True, False, True]
    ok2 = classify_final(finals, hull, 0.0, 2 * math.pi)
    assert ok2.tolist() == [True, True, False, False, True]


# ------------------------------------------------------------ perturbation
def test_perturbation_bounds_and_determinism() -> None:
    d = _design(bracket())
    spec = ToleranceSpec(vertex=0.3, com=0.2, angle=0.01)
    a, used = perturb_design(d, spec, np.random.default_rng(5))
    b, _ = perturb_design(d, spec, np.random.default_rng(5))
    assert a == b and used == ["angle", "com", "vertex"]
    assert d == _design(bracket())  # the input is not modified
    v0, v1 = np.array(d["part"]["vertices"]), np.array(a["part"]["vertices"])
    assert v0.shape == v1.shape and np.max(np.abs(v1 - v0)) <= 0.3
    assert np.max(np.abs(v1 - v0)) > 0
    free = Part.from_vertices(v1)  # com follows the centroid, then moves by <= 0.2
    dc = np.array(a["part"]["center_of_mass"]) - free.center_of_mass
    assert np.max(np.abs(dc)) <= 0.2 + 1e-12
    r0, r1 = np.array(d["reorientations"]), np.array(a["reorientations"])
    assert np.max(np.abs(r1 - r0)) <= 0.01 and np.any(r1 != r0)


def test_perturbation_too_large_is_reported() -> None:
    d = _design(triangle())
    with pytest.raises(InvalidInput, match="too large for this part"):
        perturb_design(d, ToleranceSpec(com=50.0), np.random.default_rng(0), max_tries=20)


def test_fence_fields_are_perturbed_consistently() -> None:
    d = {"schema": "partfeeder/fence-design@1", "friction": 0.3,
         "fences": [{"side": "left", "angle": -0.5, "reorientation": None, "position": 10.0},
                    {"side": "right", "angle": 0.4, "reorientation": 0.4 - math.pi / 2 + 0.1,
                     "position": 20.0}],
         "reorientations": [0.4 - math.pi / 2 + 0.1]}
    p, used = perturb_design(d, ToleranceSpec(angle=0.05, position=1.0, mu=0.1),
                             np.random.default_rng(1))
    assert used == ["angle", "mu"]  # positions are not in the exact model (spec 3.1)
    f0, f1 = d["fences"][1], p["fences"][1]
    assert f1["angle"] - f0["angle"] == pytest.approx(f1["reorientation"] - f0["reorientation"])
    assert p["reorientations"] == [f1["reorientation"]]
    assert p["fences"][0]["position"] == 10.0 and abs(p["friction"] - 0.3) <= 0.1


# ------------------------------------------------------------- Monte Carlo
def test_zero_tolerance_always_succeeds() -> None:
    for part in (bracket(), square(), rectangle(), triangle()):
        r = monte_carlo(_design(part), ToleranceSpec(), 5, seed=0)
        assert r.successes == 5 and r.orientation_success_rate == 1.0
        assert r.interval[1] == 1.0


def test_classification_matches_exact_simulation_for_action_errors() -> None:
    """Cross-check: with action errors only the predicted orientation is
    unchanged, so the design's own exact re-simulation (``verified``) must
    agree with the classification of every trial."""
    d = _design(bracket())
    rng = np.random.default_rng(3)
    spec = ToleranceSpec(angle=math.radians(1.0))
    agree = fails = 0
    for _ in range(60):
        p, _ = perturb_design(d, spec, rng)
        rep = resimulate(copy.deepcopy(p), n_random=10, seed=0)
        ok = classify_final(np.array(rep["final_orientations"]), np.array(d["part"]["hull"]),
                            d["final_orientation"], d["period"])
        assert bool(np.all(ok)) == bool(rep["verified"])
        agree += 1
        fails += not rep["verified"]
    assert agree == 60 and 0 < fails < 60  # both outcomes occur at 1°


def test_errors_below_margin_never_fail_and_far_above_do() -> None:
    d = _design(bracket())
    mm = min(design_margins(d))
    assert mm == pytest.approx(d["min_margin"])
    r = monte_carlo(d, ToleranceSpec(angle=0.95 * mm), 60, seed=1)
    assert r.successes == 60
    r = monte_carlo(d, ToleranceSpec(angle=10 * mm), 60, seed=1)
    assert r.successes < 30
    errs = np.array([t.max_action_error for t in r.trials])
    ok = np.array([t.success for t in r.trials])
    assert np.all(errs <= 10 * mm) and np.all(ok[errs < mm])


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_random_parts_below_margin_succeed(seed: int) -> None:
    rng = np.random.default_rng(seed)
    part = random_star(rng, int(rng.integers(4, 9)))
    d = _design(part)
    margins = design_margins(d)
    if not margins:
        return  # a one-push plan (every orientation already the same up to symmetry)
    r = monte_carlo(d, ToleranceSpec(angle=0.9 * min(margins)), 8, seed=seed, n_random=5)
    assert r.successes == r.n


def test_shape_noise_lowers_success_and_is_reported() -> None:
    d = _design(bracket())
    r = monte_carlo(d, ToleranceSpec.parse("none,vertex=3%,com=3%"), 40, seed=2)
    assert 0 < r.successes < 40
    assert r.applied == ("com", "vertex") and r.ignored == ()
    rd = r.to_dict()
    assert rd["trials"] == 40 and len(rd["trial_success"]) == 40
    lo, hi = rd["interval"]
    assert lo <= rd["success_probability"] <= hi


def test_fields_outside_the_model_are_named() -> None:
    r = monte_carlo(_design(rectangle()), ToleranceSpec(mu=0.1, position=1.0), 3, seed=0)
    assert r.ignored == ("mu", "position") and "mu, position" in r.notes[0]
    assert r.successes == 3


def test_bad_designs() -> None:
    d = _design(rectangle())
    with pytest.raises(InvalidInput, match="at least 1"):
        monte_carlo(d, ToleranceSpec(), 0)
    bad = dict(d)
    del bad["part"]
    with pytest.raises(InvalidDesign, match="no 'part' object"):
        monte_carlo(bad, ToleranceSpec(), 1)
    bad = dict(d, final_orientation="x")
    with pytest.raises(InvalidDesign, match="bad field"):
        monte_carlo(bad, ToleranceSpec(), 1)
    bad = dict(d, schema="partfeeder/nothing@9")
    with pytest.raises(InvalidDesign, match="unknown design schema"):
        monte_carlo(bad, ToleranceSpec(), 1)


@pytest.mark.parametrize("kind", ["squeeze", "pull"])
def test_other_one_mode_devices_use_their_own_verdict(kind: str) -> None:
    """Squeeze and pull plans are judged by their re-simulation's verdict:
    action errors below the smallest margin always work, part-shape
    tolerances are reported as not applied."""
    import json
    from importlib import resources

    from typer.testing import CliRunner

    from partfeeder.cli.main import app

    path = str(resources.files("partfeeder").joinpath("data/example_part.json"))
    res = CliRunner().invoke(app, [kind, path, "--json"])
    assert res.exit_code == 0, res.stderr
    d = json.loads(res.stdout)
    mm = min(design_margins(d))
    r = monte_carlo(d, ToleranceSpec(angle=0.9 * mm, vertex=0.1), 10, seed=0, n_random=5)
    assert r.successes == 10 and r.ignored == ("vertex",)
    assert "part-shape tolerances" in r.notes[0]
    r = monte_carlo(d, ToleranceSpec(angle=20 * mm), 10, seed=0, n_random=5)
    assert r.successes < 10


def test_quaternion_actions_are_rotated_by_at_most_the_tolerance() -> None:
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(4)
    acts = [list(Rotation.random(random_state=rng).as_quat()[[3, 0, 1, 2]]) for _ in range(6)]
    d = {"schema": "partfeeder/jaw3d-plan@1", "actions": acts}
    p, used = perturb_design(d, ToleranceSpec(angle=0.05), np.random.default_rng(0))
    assert used == ["angle"]
    for q0, q1 in zip(acts, p["actions"], strict=True):
        r0 = Rotation.from_quat([q0[1], q0[2], q0[3], q0[0]])
        r1 = Rotation.from_quat([q1[1], q1[2], q1[3], q1[0]])
        ang = (r1 * r0.inv()).magnitude()
        assert 0 < ang <= 0.05 + 1e-12
