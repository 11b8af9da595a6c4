"""The most robust fence and push designs (``--robust``, ``--robust-extra``)
and per-side exit angles (physics findings fed back into the design)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import bracket, random_star, rectangle, triangle
from typer.testing import CliRunner

from partfeeder.cli.main import app
from partfeeder.errors import InvalidDesign, InvalidInput
from partfeeder.feeders.fences import FenceModel, design_fences, resimulate, verify_design
from partfeeder.feeders.fences.design import belt_layout, fence_design_json, fences_from_plan
from partfeeder.feeders.fences.layout import layout_fences
from partfeeder.feeders.fences.model import (
    MEASURED_EXIT_ANGLES,
    exit_angles_of,
    reorientation,
    side_offset,
)
from partfeeder.feeders.jaw import plan_push
from partfeeder.planning.robust import brute_force_max_min_margin
from partfeeder.simulation.fences import simulate_fence_traversal
from partfeeder.simulation.push import simulate_push, simulate_push_plan

runner = CliRunner()


# ------------------------------------------------------------------ robust
@pytest.mark.parametrize("part", [bracket(), triangle(), rectangle(40, 20)],
                         ids=lambda p: p.name)
@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_robust_design_is_shortest_with_the_best_smallest_margin(part, mu):
    model = FenceModel(friction=mu)
    short = design_fences(part, model)
    rob = design_fences(part, model, robust=True)
    assert rob.length == short.length and rob.algorithm == "most-robust"
    assert rob.robust_extra == 0 and short.robust_extra is None
    if rob.length > 1:
        best = brute_force_max_min_margin(rob.system, rob.length)
        assert rob.plan.min_margin == pytest.approx(best[0], abs=1e-12)
        assert rob.plan.min_margin >= short.plan.min_margin - 1e-12
    assert verify_design(rob, n_random=200).verified


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(5, 9))
def test_robust_random_parts_against_brute_force(seed, n):
    part = random_star(np.random.default_rng(seed), n)
    rob = design_fences(part, robust=True)
    assert rob.length == design_fences(part).length
    if rob.length > 1 and rob.system.m <= 6:
        assert rob.plan.min_margin == pytest.approx(
            brute_force_max_min_margin(rob.system, rob.length)[0], abs=1e-12)
    assert verify_design(rob, n_random=50).verified


def test_one_more_fence_makes_the_bracket_robust():
    """docs/validation.md: the bracket's shortest design has margins 0.78°,
    0.34°; with one more fence the smallest margin is 6.66°."""
    short = design_fences(bracket())
    rob = design_fences(bracket(), robust_extra=1)
    assert rob.length == short.length + 1 and rob.robust_extra == 1
    assert math.degrees(short.plan.min_margin) < 1.0
    assert math.degrees(rob.plan.min_margin) == pytest.approx(6.66, abs=0.01)
    assert verify_design(rob, n_random=300).verified
    data = fence_design_json(rob, True, layout=belt_layout(rob))
    assert data["algorithm"] == "most-robust" and data["robust_extra"] == 1
    assert data["min_margin"] == pytest.approx(rob.plan.min_margin)
    assert resimulate(data, n_random=50)["verified"]
    # every fence inside the belt (the layout bug found on this design)
    assert all(f["position"] <= data["belt_length"] for f in data["fences"])


def test_robust_modular_design():
    angles = tuple(math.radians(a) for a in (-60, -40, -20, 20, 40, 60))
    model = FenceModel(angles=angles)
    rob = design_fences(bracket(), model, robust=True)
    assert all(min(abs(f.angle - a) for a in angles) < 1e-12 for f in rob.fences)
    assert rob.length == design_fences(bracket(), model).length
    assert verify_design(rob, n_random=100).verified


def test_robust_refuses_costs_and_negative_extra():
    with pytest.raises(InvalidInput, match="quality costs"):
        design_fences(bracket(), robust=True, alternate=True)
    with pytest.raises(InvalidInput, match="quality costs"):
        design_fences(bracket(), robust_extra=1, max_same_side=2)
    with pytest.raises(InvalidInput, match="robust_extra"):
        design_fences(bracket(), robust_extra=-1)
    with pytest.raises(InvalidInput, match="robust_extra"):
        plan_push(bracket(), robust_extra=-2)


def test_robust_push_plan():
    part = bracket()
    short = plan_push(part)
    rob = plan_push(part, robust=True)
    assert rob.plan.length == short.plan.length
    assert rob.plan.min_margin == pytest.approx(
        brute_force_max_min_margin(rob.plan.system, rob.plan.length)[0])
    more = plan_push(part, robust_extra=1)
    assert more.plan.length == short.plan.length + 1
    assert math.degrees(more.plan.min_margin) == pytest.approx(8.87, abs=0.01)
    for pp in (rob, more):
        assert simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                                  unstable=pp.function.unstable).verified


# ---------------------------------------------------------- per-side exit
def _traverse_by_hand(part, fences, phi, exits, mu=0.0):
    """Reference: the exit angle of the fence the part leaves, written out."""
    out, o, prev = [], phi, None
    for side, angle in fences:
        if prev is not None:
            e = exits[0] if prev == "left" else exits[1]
            base = math.pi / 2 if prev == "left" else -math.pi / 2
            o = o + angle + base - e
        o = simulate_push(part, o, offset=side_offset(side, mu))
        out.append(o)
        prev = side
    return out


@settings(max_examples=30, deadline=None)
@given(phi=st.floats(0, 2 * math.pi), el=st.floats(-0.2, 0.2), er=st.floats(-0.2, 0.2),
       sides=st.lists(st.sampled_from(["left", "right"]), min_size=2, max_size=4))
def test_simulation_uses_the_exit_angle_of_the_side_left(phi, el, er, sides):
    part = bracket()
    fences = [(s, -0.6 if s == "left" else 0.7) for s in sides]
    got = simulate_fence_traversal(part, fences, phi, exit_angle=(el, er))
    assert got == pytest.approx(_traverse_by_hand(part, fences, phi, (el, er)))


def test_a_pair_of_equal_exit_angles_is_the_single_value():
    e = math.radians(2)
    a = design_fences(bracket(), FenceModel(exit_angle=e))
    b = design_fences(bracket(), FenceModel(exit_angle=(e, e)))
    assert [f.angle for f in a.fences] == pytest.approx([f.angle for f in b.fences])
    assert reorientation("right", 0.4, (0.1, -0.2)) == pytest.approx(
        reorientation("right", 0.4, -0.2))


@pytest.mark.parametrize("exits", [MEASURED_EXIT_ANGLES, (0.05, -0.08)])
def test_per_side_design_verifies_and_round_trips(exits):
    model = FenceModel(exit_angle={"left": exits[0], "right": exits[1]})
    assert model.exit_angle == exits
    d = design_fences(bracket(), model)
    for prev, f in zip(d.fences, d.fences[1:], strict=False):
        e = exits[0] if prev.side == "left" else exits[1]
        assert f.reorientation == pytest.approx(reorientation(prev.side, f.angle, e))
    assert verify_design(d, n_random=200).verified
    data = json.loads(json.dumps(fence_design_json(d, True, layout=belt_layout(d))))
    assert data["exit_angle"] == {"left": exits[0], "right": exits[1]}
    assert exit_angles_of(data) == exits
    assert resimulate(data, n_random=50)["verified"]
    assert "(left)" in data["model"] and "(right)" in data["model"]
    # the design's fences assume the per-side exits: with the two values
    # swapped the model's reorientations change by their difference
    if d.length > 1:
        f1, f2 = d.fences[0], d.fences[1]
        swapped = reorientation(f1.side, f2.angle, exits[::-1])
        assert abs(swapped - f2.reorientation) == pytest.approx(abs(exits[0] - exits[1]))


def test_float_exit_angle_stays_a_number_in_json():
    d = design_fences(triangle(), FenceModel(exit_angle=0.01))
    data = fence_design_json(d, True)
    assert data["exit_angle"] == 0.01
    assert exit_angles_of({"schema": "x"}) == 0.0
    with pytest.raises(InvalidDesign, match="exit_angle"):
        exit_angles_of({"exit_angle": [0.1, 0.2, 0.3]})
    with pytest.raises(InvalidDesign, match="exit_angle"):
        exit_angles_of({"exit_angle": {"left": 0.1}})
    with pytest.raises(InvalidInput, match="exit_angle"):
        FenceModel(exit_angle=(0.1, 2.0))
    with pytest.raises(InvalidInput, match="exit_angle"):
        FenceModel(exit_angle=(0.1, float("nan")))


def test_layout_tips_end_along_their_sides_exit_angle():
    part = bracket()
    exits = (0.05, -0.03)
    lay = layout_fences(part, [("left", -0.7), ("right", 0.6), ("left", -0.4)], exit_angle=exits)
    for f in lay.fences:
        t = np.asarray(f.points[-1]) - np.asarray(f.points[-2])
        ang = math.atan2(t[0], -t[1])  # ccw from downstream
        want = exits[0] if f.side == "left" else exits[1]
        assert f.exit_angle == want
        assert ang == pytest.approx(want, abs=2e-3)
    with pytest.raises(InvalidInput, match="exit_angle"):
        layout_fences(part, [("left", -0.7)], exit_angle=(0.1, 0.2, 0.3))  # type: ignore[arg-type]


def test_tips_are_built_along_tip_exit_angle_else_exit_angle():
    """A measured residual of ideal tips is a model parameter, not a tip to
    build: the layout follows ``tip_exit_angle`` when it is set."""
    measured = design_fences(bracket(), FenceModel(exit_angle=MEASURED_EXIT_ANGLES,
                                                   tip_exit_angle=0.0))
    assert all(f.exit_angle == 0.0 for f in belt_layout(measured).fences)
    built = design_fences(bracket(), FenceModel(exit_angle=MEASURED_EXIT_ANGLES))
    for f in belt_layout(built).fences:
        assert f.exit_angle == (0.004 if f.side == "left" else -0.004)
    data = fence_design_json(measured, True)
    assert data["tip_exit_angle"] == 0.0
    assert data["exit_angle"] == {"left": 0.004, "right": -0.004}
    with pytest.raises(InvalidInput, match="tip_exit_angle"):
        FenceModel(tip_exit_angle=(0.0, 1.6))


def test_fences_from_plan_is_public_and_matches_the_design():
    d = design_fences(bracket(), robust_extra=1)
    again = fences_from_plan(d.plan, d.model)
    assert again == d.fences


# --------------------------------------------------------------------- CLI
@pytest.fixture()
def part_file(tmp_path: Path) -> Path:
    p = tmp_path / "bracket.json"
    p.write_text(json.dumps({"name": "bracket", "vertices": [[0, 0], [60, 0], [60, 12], [24, 12],
                                                             [24, 40], [8, 40], [0, 28]]}))
    return p


def _json(args: list[str]) -> dict:  # type: ignore[type-arg]
    r = runner.invoke(app, [*args, "--json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


@pytest.mark.slow
def test_cli_fences_robust(part_file: Path):
    short = _json(["fences", str(part_file), "--shortest"])
    rob = _json(["fences", str(part_file), "--robust", "--min-angle", "0", "--max-angle", "90"])
    more = _json(["fences", str(part_file), "--robust-extra", "1", "--min-angle", "0",
                  "--max-angle", "90"])
    assert rob["n_fences"] == short["n_fences"] and rob["algorithm"] == "most-robust"
    assert rob["min_margin"] >= short["min_margin"]
    assert more["n_fences"] == short["n_fences"] + 1 and more["robust_extra"] == 1
    assert math.degrees(more["min_margin"]) > 6
    assert all(d["verified"] for d in (short, rob, more))
    r = runner.invoke(app, ["fences", str(part_file), "--robust-extra", "1", "--min-angle", "0",
                            "--max-angle", "90"])
    assert r.exit_code == 0 and "most robust fence design (+1" in r.stdout
    assert "smallest margin 6.66°" in r.stdout


def test_cli_fences_exit_angles(part_file: Path):
    d = _json(["fences", str(part_file), "--exit-angle", "measured"])
    assert d["exit_angle"] == {"left": 0.004, "right": -0.004} and d["verified"]
    assert d["tip_exit_angle"] == 0.0  # the residual was measured on ideal tips
    d = _json(["fences", str(part_file), "--exit-angle", "0.5,-0.25"])
    assert d["exit_angle"]["left"] == pytest.approx(math.radians(0.5))
    assert d["exit_angle"]["right"] == pytest.approx(math.radians(-0.25))
    assert d["tip_exit_angle"] == d["exit_angle"]  # docs/formats.md: tips end along exit_angle
    for bad in ("1,2,3", "abc", "95", "0,-90"):
        r = runner.invoke(app, ["fences", str(part_file), "--exit-angle", bad])
        assert r.exit_code == 2 and "--exit-angle" in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1
    r = runner.invoke(app, ["fences", str(part_file), "--robust", "--alternate"])
    assert r.exit_code == 2 and "quality costs" in r.stderr
    r = runner.invoke(app, ["fences", str(part_file), "--robust-extra", "-1"])
    assert r.exit_code == 2 and "--robust-extra" in r.stderr


def test_cli_push_robust(part_file: Path):
    short = _json(["push", str(part_file)])
    rob = _json(["push", str(part_file), "--robust"])
    more = _json(["push", str(part_file), "--robust-extra", "1"])
    assert rob["pushes"] == short["pushes"] and rob["min_margin"] >= short["min_margin"]
    assert more["pushes"] == short["pushes"] + 1
    assert math.degrees(more["min_margin"]) == pytest.approx(8.87, abs=0.01)
    assert more["verified"]
    r = runner.invoke(app, ["push", str(part_file), "--robust-extra", "-1"])
    assert r.exit_code == 2 and "--robust-extra" in r.stderr
