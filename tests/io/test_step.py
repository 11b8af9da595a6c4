"""STEP parts in: solids made with Open CASCADE itself give the same parts,
and so the same designs, as the same geometry given as JSON or a mesh."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import shapely
from tests.cad.occ_parts import bracket_solid, hull_solid, prism_solid, require, write

from partfeeder.errors import InvalidInput

require()

from partfeeder.io.mesh import example_polyhedron, load_polyhedron  # noqa: E402
from partfeeder.io.parts import example_part, load_part  # noqa: E402
from partfeeder.io.step import load_step_part, mass_properties, read_step_solids  # noqa: E402


def _same_polygon(a: np.ndarray, b: np.ndarray, eps: float = 1e-6) -> bool:
    pa, pb = shapely.Polygon(a), shapely.Polygon(b)
    return pa.symmetric_difference(pb).area <= eps * pa.area


def test_prism_footprint_is_the_json_part_and_plans_the_same(tmp_path):
    from partfeeder.feeders.jaw import plan_push

    ref = example_part()
    f = write(tmp_path / "bracket.step", ("bracket", prism_solid(ref.vertices, 6.0)))
    got = load_part(f)
    assert got.name == "bracket"
    assert _same_polygon(got.vertices, ref.vertices)
    assert np.allclose(got.center_of_mass, ref.center_of_mass, atol=1e-9 * 100)
    a, b = plan_push(ref), plan_push(got)
    assert a.plan.length == b.plan.length
    assert np.allclose(a.reorientations, b.reorientations, atol=1e-7)
    assert math.isclose(a.final_orientation, b.final_orientation, abs_tol=1e-7)


def test_prism_footprint_on_other_planes(tmp_path):
    ref = example_part()
    f = write(tmp_path / "p.step", ("p", prism_solid(ref.vertices, 6.0)))
    side = load_part(f, plane="zx")  # seen from +y: a 6 mm high band
    xs = np.asarray(side.vertices)
    assert np.ptp(xs[:, 0]) == pytest.approx(6.0)  # z is the first in-plane axis
    with pytest.raises(InvalidInput, match="unknown plane"):
        load_part(f, plane="xz")


def test_wedge_step_is_the_wedge_mesh_and_plans_the_same(tmp_path):
    from partfeeder.feeders.jaw3d import plan_jaw3d

    ref = example_polyhedron()
    f = write(tmp_path / "wedge.step", ("wedge", hull_solid(ref.vertices)))
    got = load_polyhedron(f)
    assert got.volume == pytest.approx(ref.volume, rel=1e-9)
    assert np.allclose(got.center_of_mass, ref.center_of_mass, atol=1e-9)
    assert got.n_facets == ref.n_facets
    a, b = plan_jaw3d(ref), plan_jaw3d(got)
    assert len(a.actions) == len(b.actions)
    for qa, qb in zip(a.actions, b.actions, strict=True):
        assert qa.kind == qb.kind and qa.possible == qb.possible
        assert np.allclose(qa.rotation, qb.rotation, atol=1e-6)


def test_bracket_with_hole_and_fillets(tmp_path):
    solid = bracket_solid()
    vol, com = mass_properties(solid)
    hole = math.pi * 9.0 * 8.0
    corners = 2 * (4.0 - math.pi) * 8.0  # two 2 mm fillets remove (4 - pi) mm^2 each
    assert vol == pytest.approx((50 * 10 + 10 * 20) * 8.0 - hole - corners, rel=1e-9)
    f = write(tmp_path / "bracket.step", ("bracket", solid))
    poly = load_polyhedron(f, chord_tolerance=0.01)
    assert poly.volume == pytest.approx(vol, rel=1e-12)  # exact, not the mesh's
    assert np.allclose(poly.center_of_mass, com)
    part = load_part(f, chord_tolerance=0.01)  # footprint on xy, the hole kept for the COM
    assert np.allclose(part.center_of_mass, com[:2])
    outline = shapely.Polygon(part.vertices)
    assert outline.area == pytest.approx(700.0 - 2 * (4.0 - math.pi), rel=1e-3)
    # the bottom face (z = 0) with its hole: centroid of the face minus the hole
    faces = [load_part(f, face=k, chord_tolerance=0.01) for k in range(8)]
    holed = [p for p in faces if shapely.Polygon(p.vertices).area > 600]
    assert len(holed) == 2  # top and bottom
    # the hole (area a at (30, 5)) moves the centroid c0 of the outline by
    # a / (A - a) |c0 - (30, 5)|, seen from either side (the hole's chords cut 0.4 %)
    a, A = math.pi * 9.0, outline.area
    shift = a / (A - a) * math.dist(outline.centroid.coords[0], (30.0, 5.0))
    for p in holed:
        c = shapely.Polygon(p.vertices).centroid
        assert math.dist(c.coords[0], p.center_of_mass) == pytest.approx(shift, rel=1e-2)  # chords


def test_several_solids_need_a_choice(tmp_path):
    from partfeeder.cad.occ import box

    f = write(tmp_path / "two.step", ("a", box((0, 0, 0), (1, 2, 3))),
              ("b", box((5, 0, 0), (9, 1, 1))))
    s = read_step_solids(f)
    assert [x.name for x in s] == ["a", "b"]
    assert [round(x.volume, 9) for x in s] == [6.0, 4.0]
    with pytest.raises(InvalidInput, match="holds 2 solids .*--solid"):
        load_polyhedron(f)
    assert load_polyhedron(f, solid="b").volume == pytest.approx(4.0)
    assert load_polyhedron(f, solid=0).volume == pytest.approx(6.0)
    with pytest.raises(InvalidInput, match="no solid 7"):
        load_polyhedron(f, solid=7)
    with pytest.raises(InvalidInput, match="no solid named 'c'"):
        load_part(f, solid="c")


def test_bad_step_files(tmp_path):
    bad = tmp_path / "x.step"
    bad.write_text("not a step file")
    with pytest.raises(InvalidInput, match="not a STEP file"):
        load_part(bad)
    with pytest.raises(InvalidInput, match="no such file"):
        load_polyhedron(tmp_path / "none.stp")
    part = tmp_path / "part.step"
    part.write_text(json.dumps({"vertices": [[0, 0], [1, 0], [0, 1]]}))
    with pytest.raises(InvalidInput, match="not a STEP file"):
        load_step_part(part)


def test_chord_tolerance_is_checked(tmp_path):
    f = write(tmp_path / "b.step", ("b", bracket_solid()))
    with pytest.raises(InvalidInput, match="below 1e-6"):
        load_polyhedron(f, chord_tolerance=1e-300)
    with pytest.raises(InvalidInput, match="positive"):
        load_part(f, chord_tolerance=float("nan"))


def test_missing_open_cascade_is_one_line(tmp_path, monkeypatch):
    import partfeeder.io.step as step

    f = write(tmp_path / "b.step", ("b", prism_solid([[0, 0], [1, 0], [0, 1]], 1.0)))
    monkeypatch.setattr(step, "have_occ", lambda: False)
    with pytest.raises(InvalidInput) as e:
        load_part(f)
    assert "\n" not in str(e.value) and "partfeeder[cad]" in str(e.value)
