"""Solids for manufacturing: fence belts, trap inserts and plate cascades
written as STEP assemblies read back with the expected volumes and boxes,
and the drawings' dimensions equal the design."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from tests.cad.occ_parts import require
from tests.parts import bracket

require()

from partfeeder.cad import occ  # noqa: E402
from partfeeder.cad.solids import (  # noqa: E402
    fence_hardware,
    fence_solids,
    plate_solids,
    trap_solids,
)
from partfeeder.feeders.fences.layout import layout_fences  # noqa: E402
from partfeeder.io.step import read_step_solids, write_step  # noqa: E402

FENCES = [("left", -0.25 * math.pi), ("right", 0.2 * math.pi), ("left", -0.3 * math.pi)]


@pytest.fixture(scope="module")
def layout():
    return layout_fences(bracket(), FENCES)


def test_fence_belt_assembly_round_trip(tmp_path, layout):
    hw = fence_hardware(layout)
    solids = fence_solids(layout, hw)
    names = [n for n, _ in solids]
    assert names[:3] == ["belt", "rail left", "rail right"]
    assert len(names) == 3 + len(FENCES)
    back = read_step_solids(write_step(solids, tmp_path / "belt.step"))
    assert [s.name for s in back] == names
    W, L = layout.belt_width, layout.belt_length
    box = occ.bounding_box(solids[0][1])
    assert np.allclose(box, [[0, 0, -hw.belt_thickness], [W, L, 0]])
    for (name, shape), s in zip(solids, back, strict=True):
        assert s.volume == pytest.approx(occ.volume(shape), rel=1e-9), name
    # each fence: (DXF outline + mounting tab) x height, minus two holes
    r = 0.5 * hw.hole_diameter
    for k, f in enumerate(layout.fences):
        outline = shapely.Polygon(f.outline(thickness=layout.thickness, belt_width=W))
        vol = back[3 + k].volume
        holes = 2 * math.pi * r * r * hw.height
        tab_area = (vol + holes) / hw.height - outline.area
        assert tab_area > 0
        # the tab lies over the rail, wholly outside the belt
        bb = occ.bounding_box(solids[3 + k][1])
        if f.side == "left":
            assert bb[0, 0] == pytest.approx(-hw.rail_width)
        else:
            assert bb[1, 0] == pytest.approx(W + hw.rail_width)
        assert bb[0, 2] == pytest.approx(hw.clearance)
        assert bb[1, 2] == pytest.approx(hw.clearance + hw.height)


def test_fence_solid_face_is_the_dxf_face(layout):
    """The fence solid's footprint is exactly the DXF outline (plus its tab)."""
    from partfeeder.cad.solids import _fence_plate

    f = layout.fences[1]
    hw = fence_hardware(layout)
    solid = _fence_plate(f, layout.thickness, layout.belt_width, 0.0, 1.0, hw.rail_width,
                         hw.hole_diameter)
    outline = shapely.Polygon(f.outline(thickness=layout.thickness,
                                        belt_width=layout.belt_width))
    inside = occ.cut(solid, occ.prism(np.asarray(outline.exterior.coords)[:-1], -1, 2))
    # what is left after removing the outline's prism is the tab only
    tab = occ.volume(inside)
    assert tab < occ.volume(solid) - 0.99 * outline.area


@pytest.mark.parametrize("kind", ["gap", "balcony", "slot"])
def test_trap_insert_volume(tmp_path, kind):
    from partfeeder.traps.design import design_trap

    d = design_trap(bracket(), kind)
    t = 3.0
    solids = trap_solids(d.trap, track_thickness=t, railing_height=10.0)
    back = read_step_solids(write_step(solids, tmp_path / "trap.step"))
    names = [s.name for s in back]
    assert names[-1] == "railing"
    assert names[:-1] == (["track insert 1", "track insert 2"] if kind == "gap"
                          else ["track insert"])  # a gap splits the insert
    W = d.trap.track_width
    xs = np.concatenate([T[:, 0] for T in d.trap.polygons])
    x0, x1 = xs.min() - 0.5 * W, xs.max() + 0.5 * W
    strip = shapely.box(x0, 0, x1, W)
    cut = shapely.union_all([shapely.Polygon(T) for T in d.trap.polygons]).intersection(strip)
    insert = sum(s.volume for s in back[:-1])
    assert insert == pytest.approx((strip.area - cut.area) * t, rel=1e-6)
    bb = occ.bounding_box(occ.fuse(*[s for _, s in solids[:-1]]))
    assert np.allclose(bb, [[x0, 0, -t], [x1, W, 0]], atol=1e-9 * W)


def test_plate_cascade(tmp_path):
    from partfeeder.feeders.plates import design_plates, plate_design_json
    from partfeeder.geometry.polyhedron import box

    part = box(40.0, 20.0, 10.0)
    data = plate_design_json(design_plates(part), True, 1000)
    solids = plate_solids(data["plates"], thickness=2.0, fence_height=8.0)
    n_f = sum(len(p["fences"]) for p in data["plates"])
    assert len(solids) == len(data["plates"]) + n_f
    back = read_step_solids(write_step(solids, tmp_path / "plates.step"))
    assert len(back) == len(solids)
    for (name, shape), s in zip(solids, back, strict=True):
        assert s.volume == pytest.approx(occ.volume(shape), rel=1e-9)
        assert s.volume > 0, name
    # each plate contains its origin (the plate frame's corner) on its top face
    for i, p in enumerate(data["plates"]):
        bb = occ.bounding_box(solids[[n for n, _ in solids].index(f"plate {i + 1}")][1])
        o = np.asarray(p["origin"])
        assert np.all(bb[0] - 1e-6 <= o) and np.all(o <= bb[1] + 1e-6)
        # the slab's volume: W x L x t plus the curved tip
        assert occ.volume(solids[[n for n, _ in solids].index(f"plate {i + 1}")][1]) \
            >= p["width"] * p["length"] * 2.0 * (1 - 1e-9)
