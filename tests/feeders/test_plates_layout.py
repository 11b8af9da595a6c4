"""Plates with fences: the layout a part can follow and
the friction constraint of ``--friction``.

The layout is checked geometrically: every plate after the first lies
wholly below the previous plate, the previous exit falls vertically into the
next plate's landing zone, consecutive fences are placed by the conveyor
layout (every part leaving a tip meets the next fence).  The friction floor
is cross-checked against the MuJoCo module's critical friction."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from partfeeder.cli.main import app
from partfeeder.errors import InvalidInput
from partfeeder.feeders.plates import (
    FRICTION_SAFETY,
    PlateLimits,
    design_plates,
    plate_design_json,
    verify_design,
)
from partfeeder.geometry.polyhedron import box
from partfeeder.io.mesh import example_polyhedron
from partfeeder.physics.plates import critical_friction


@pytest.fixture(scope="module")
def wedge_json():
    d = design_plates(example_polyhedron("wedge"))
    return plate_design_json(d, True, 0)


def _z_range(p):
    F = np.asarray(p["frame_matrix"])
    o = np.asarray(p["origin"])
    pts = [o + x * F[:, 0] + y * F[:, 1] for x in (0, p["width"]) for y in (0, p["length"])]
    # the curved tip (turning the surface from the slope to vertical) ends
    # tip_radius * cos(slope) below the plate's lower edge
    low = min(q[2] for q in pts) - p["tip_radius"] * math.cos(p["slope"])
    return low, max(q[2] for q in pts)


def test_plates_are_stacked_and_exits_land_in_the_landing_zone(wedge_json):
    plates = wedge_json["plates"]
    assert len(plates) >= 2
    for prev, nxt in zip(plates[:-1], plates[1:], strict=True):
        # wholly below: no plate can catch the falling part early
        assert _z_range(nxt)[1] < _z_range(prev)[0]
        # the previous exit (centre of mass over the tip's end), projected
        # vertically onto the next plate, is the landing point
        F, o = np.asarray(prev["frame_matrix"]), np.asarray(prev["origin"])
        s = prev["slope"]
        gam = 0.5 * math.pi - s
        R = prev["tip_radius"]
        end = o + prev["exit_point"][0] * F[:, 0] + R * (
            math.sin(gam) * (-F[:, 1]) - (1 - math.cos(gam)) * F[:, 2])
        F2, o2 = np.asarray(nxt["frame_matrix"]), np.asarray(nxt["origin"])
        n2 = F2[:, 2]
        # the vertical line through the exit meets the next plate's plane at
        t = float((o2 - end) @ n2) / float(n2[2])
        hit = end + t * np.array([0.0, 0.0, 1.0])
        loc = F2.T @ (hit - o2)
        x_l, y_l = nxt["landing_point"]
        # within half the landing width of the landing point, up to the centre
        # of mass's offset h from the vertical tip (at most the part's radius)
        tolr = 0.5 * nxt["landing_width"]
        assert abs(loc[0] - x_l) < tolr and abs(loc[1] - y_l) < tolr
        assert 0 < x_l < nxt["width"] and 0 < y_l < nxt["length"]


def test_fences_come_from_the_conveyor_layout(wedge_json):
    for p in wedge_json["plates"]:
        xs = []
        for fe in p["fences"]:
            pts = np.asarray(fe["points"])
            assert pts.shape[1] == 2 and len(pts) > 3
            rail = 0.0 if fe["side"] == "left" else p["width"]
            assert pts[0, 0] == pytest.approx(rail)  # mounted on its rail
            assert pts[0, 1] == pytest.approx(fe["position"])
            assert np.all((pts[:, 0] >= -1e-9) & (pts[:, 0] <= p["width"] + 1e-9))
            xs.append((fe["side"], pts[-1, 0]))
        # two left fences in a row: the second reaches further across (the
        # part leaving the first tip lies beyond it), and symmetrically
        for (s1, x1), (s2, x2) in zip(xs[:-1], xs[1:], strict=True):
            if s1 == s2 == "left":
                assert x2 > x1
            if s1 == s2 == "right":
                assert x2 < x1


@pytest.mark.slow
def test_friction_floor_and_the_critical_friction_agree():
    lim = PlateLimits(friction=0.1)
    assert lim.fence_floor == pytest.approx(
        math.asin(FRICTION_SAFETY * 0.1 / math.tan(lim.min_slope)))
    assert PlateLimits().fence_floor == PlateLimits().min_fence
    part = example_polyhedron("wedge")
    d = design_plates(part, lim)
    sim = verify_design(d, 200)
    assert sim.verified
    data = plate_design_json(d, True, sim.n)
    mu_c, _, _ = critical_friction(data)
    assert mu_c > FRICTION_SAFETY * 0.1
    assert data["limits"]["friction"] == 0.1
    # the frictionless design of the same part needs far less friction
    mu0, _, _ = critical_friction(plate_design_json(design_plates(part), True, 0))
    assert mu0 < mu_c


def test_bad_friction_is_refused():
    with pytest.raises(InvalidInput, match="friction must be a number >= 0"):
        PlateLimits(friction=-0.1)
    with pytest.raises(InvalidInput, match="raise --min-slope"):
        PlateLimits(friction=0.5)
    # a steeper slope floor admits the same friction
    assert PlateLimits(min_slope=math.radians(40), friction=0.5).fence_floor < math.radians(85)


def test_cli_friction(tmp_path):
    f = tmp_path / "box.json"
    b = box(4.0, 3.0, 1.0)
    f.write_text(json.dumps({"name": "box", "vertices": np.asarray(b.vertices).tolist()}))
    r = CliRunner().invoke(app, ["plates", str(f), "--json", "--friction", "0.1", "--no-physics"])
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    assert data["verified"] and data["limits"]["friction"] == 0.1
    r = CliRunner().invoke(app, ["plates", str(f), "--friction", "0.9"])
    assert r.exit_code == 2 and "raise --min-slope" in r.output


def test_each_plate_reports_its_rise(wedge_json):
    # the rise is the plate's own height: its top edge above the end of its
    # curved tip, computed here from the frame, length and tip radius
    for p in wedge_json["plates"]:
        low, high = _z_range(p)
        assert p["rise"] == pytest.approx(high - low, rel=1e-9)
        assert p["rise"] == pytest.approx(
            p["length"] * math.sin(p["slope"]) + p["tip_radius"] * math.cos(p["slope"]))
        for k in ("slope", "heading", "length", "width", "drop"):
            assert math.isfinite(p[k])
