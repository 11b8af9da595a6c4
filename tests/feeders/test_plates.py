"""Plates with fences (spec 5.4): gravity constraints, verified designs,
JSON for the physics simulation, CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import partfeeder
from partfeeder.cli.main import app
from partfeeder.errors import InvalidDesign, InvalidInput, NoDesignExists
from partfeeder.feeders.fences import reorientation
from partfeeder.feeders.plates import (
    PlateLimits,
    actions_from_plates,
    design_plates,
    plate_design_json,
    plate_frame,
    resimulate,
    tip_transform,
    verify_design,
)
from partfeeder.geometry.polyhedron import box, random_hull, tetrahedron
from partfeeder.io.mesh import example_polyhedron
from partfeeder.mechanics.push3d import rot_z

UP = np.array([0.0, 0.0, 1.0])


def _check_constraints(design):
    lim = design.limits
    for p in design.plates:
        assert lim.min_slope < p.slope < lim.max_slope
        assert p.fences, "every plate carries at least one fence"
        for fe in p.fences:
            if fe.side == "left":
                assert -lim.max_fence < fe.angle < -lim.min_fence
            else:
                assert lim.min_fence < fe.angle < lim.max_fence
    acts = actions_from_plates(design.plates)
    k = 0
    for i, p in enumerate(design.plates):
        for j, fe in enumerate(p.fences):
            if j > 0:  # a fence after a fence: docs/formats.md's reorientation
                a = reorientation(p.fences[j - 1].side, fe.angle)
                assert np.allclose(acts[k], rot_z(-a))
            elif i > 0:
                # Fig. 5.10: the next plate touches from below: in the last fence's
                # frame world up is +y after a left fence, -y after a right one, and
                # the new contact direction makes the new slope with it
                prev = design.plates[i - 1]
                T = tip_transform(prev.slope, prev.heading, prev.fences[-1].side)
                up = T.T @ UP
                sgn = 1.0 if prev.fences[-1].side == "left" else -1.0
                assert np.allclose(up, [0, sgn, 0], atol=1e-12)
                w = acts[k].T @ UP
                assert w @ up == pytest.approx(math.cos(p.slope))
                assert sgn * w[1] > 0
            k += 1
    assert k == len(acts)


def test_plate_frame_and_tip():
    for s in (0.3, 0.9, 1.2):
        for h in (0.0, 1.0, -2.5):
            F = plate_frame(s, h)
            assert np.allclose(F.T @ F, np.eye(3)) and np.linalg.det(F) == pytest.approx(1.0)
            assert F[:, 2] @ UP == pytest.approx(math.cos(s))  # slope of the normal
            assert F[:, 1] @ UP == pytest.approx(math.sin(s))  # y_P uphill
            assert abs(F[:, 0] @ UP) < 1e-12  # x_P horizontal
            for side in ("left", "right"):
                T = tip_transform(s, h, side)
                assert abs((T @ UP)[2]) < 1e-12  # at the tip the plate normal is horizontal


@pytest.mark.slow
@pytest.mark.parametrize("part", [box(3, 2, 1), tetrahedron(), example_polyhedron("bracket")],
                         ids=lambda p: p.name)
def test_designs_obey_constraints_and_verify(part):
    d = design_plates(part)
    _check_constraints(d)
    sim = verify_design(d, n_random=250, seed=2)
    assert sim.verified and sim.unstable == 0


@pytest.mark.slow
def test_printed_design_verified_from_1000_orientations():
    d = design_plates(example_polyhedron("wedge"))
    sim = verify_design(d, n_random=1000, seed=5)
    assert sim.n >= 1000 and sim.verified
    assert d.up_to == "pose"


def test_tight_slope_limits_still_respected_or_refused():
    lim = PlateLimits(min_slope=math.radians(30), max_slope=math.radians(40))
    try:
        d = design_plates(tetrahedron(), lim)
    except NoDesignExists as exc:
        assert "slope" in str(exc)
    else:
        _check_constraints(d)
        assert verify_design(d, 150).verified
    with pytest.raises(InvalidInput):
        PlateLimits(min_slope=1.0, max_slope=0.5)


@pytest.mark.slow
@settings(max_examples=4, deadline=None)
@given(seed=st.integers(0, 100_000), n=st.integers(6, 14))
def test_random_hulls_have_verified_designs(seed, n):
    part = random_hull(np.random.default_rng(seed), n)
    try:
        d = design_plates(part)
    except NoDesignExists as exc:
        # rare (about 1 in 40 random hulls): every collision needs a plate
        # steeper or flatter than the default limits; wider limits must work
        assert "slope" in str(exc)
        d = design_plates(part, PlateLimits(math.radians(5), math.radians(85)))
    _check_constraints(d)
    assert verify_design(d, n_random=100, seed=seed).verified


@pytest.mark.slow
def test_json_is_physical_and_resimulates():
    part = example_polyhedron("wedge")
    d = design_plates(part)
    sim = verify_design(d, 200)
    data = json.loads(json.dumps(plate_design_json(d, sim.verified, sim.n, "wedge.json")))
    assert data["schema"] == "partfeeder/plate-design@1" and data["verified"]
    for key in ("stable_faces", "actions", "final_orientation", "final_face", "plates",
                "world_frame", "part_mesh", "stable_orientations", "period"):
        assert key in data
    assert data["n_plates"] == len(data["plates"]) == len(d.plates)
    for p in data["plates"]:
        F = np.asarray(p["frame_matrix"])
        assert np.allclose(F, plate_frame(p["slope"], p["heading"]))
        for fe in p["fences"]:
            assert fe["side"] in ("left", "right") and 0 <= fe["position"] <= p["length"]
            assert fe["length"] > 0
    # consecutive plates go down
    z = [p["origin"][2] for p in data["plates"]]
    assert all(a > b for a, b in zip(z, z[1:], strict=False))
    rep = resimulate(data, n_random=200, seed=1)
    assert rep["verified"]
    # the physical fields are what is simulated: a changed fence angle breaks it
    broken = json.loads(json.dumps(data))
    broken["plates"][0]["fences"][-1]["angle"] *= 0.5
    assert not resimulate(broken, n_random=200, seed=1)["verified"]
    with pytest.raises(InvalidDesign):
        resimulate({**data, "plates": [{"slope": 0.5}]})


WEDGE = str(Path(partfeeder.__file__).parent / "data" / "example_wedge.json")


@pytest.mark.slow
def test_cli_plates(tmp_path):
    runner = CliRunner()
    r = runner.invoke(app, ["plates", WEDGE, "--json", "--no-physics",
                            "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["verified"] and d["verified_initial_orientations"] >= 1000
    # dimensions: per plate length, width and drop; the part's diameter
    assert d["part_diameter"] > 0 and d["plates"][0]["drop"] == 0.0
    assert all(p["drop"] > 0 for p in d["plates"][1:])
    assert all(p["length"] > p["landing_point"][1] for p in d["plates"])
    assert "physics" not in d  # --no-physics: spec 5.4's model only
    for name in ("plate-design.json", "plate-design.png", "plate-design.svg", "resting-poses.png"):
        assert (tmp_path / name).is_file()
    r = runner.invoke(app, ["plates", WEDGE,
                            "--min-slope", "80"])
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1
