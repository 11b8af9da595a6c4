"""DXF part outlines (io.dxf): generated with ezdxf, checked for area, vertex
count, chord error, and the one-line errors."""

from __future__ import annotations

import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest

from partfeeder.errors import InvalidInput, InvalidPart
from partfeeder.io.dxf import arc_points, read_dxf_part
from partfeeder.io.parts import load_part


def _doc():  # type: ignore[no-untyped-def]
    doc = ezdxf.new()
    doc.units = ezdxf.units.MM
    return doc, doc.modelspace()


def _save(doc, tmp_path: Path, name: str = "part.dxf") -> Path:  # type: ignore[no-untyped-def]
    f = tmp_path / name
    doc.saveas(f)
    return f


def _max_radial_gap(v: np.ndarray, c: tuple[float, float], r: float) -> float:
    """Largest distance between a circle and the chords of an inscribed polygon."""
    mids = 0.5 * (v + np.roll(v, -1, axis=0))
    return float(np.max(r - np.hypot(mids[:, 0] - c[0], mids[:, 1] - c[1])))


def test_closed_lwpolyline(tmp_path: Path) -> None:
    doc, msp = _doc()
    msp.add_lwpolyline([(0, 0), (60, 0), (60, 12), (24, 12), (24, 40), (8, 40), (0, 28)],
                       close=True)
    p = load_part(_save(doc, tmp_path, "bracket.dxf"))
    assert (p.name, p.n, p.units) == ("bracket", 7, "mm")
    # 60 x 12 bar + 24 x 28 upright - the 8 x 12 corner triangle
    assert math.isclose(p.area, 720 + 672 - 48)


def test_polyline_with_repeated_first_point_counts_as_closed(tmp_path: Path) -> None:
    doc, msp = _doc()
    msp.add_lwpolyline([(0, 0), (3, 0), (3, 2), (0, 2), (0, 0)])  # not flagged closed
    p = read_dxf_part(_save(doc, tmp_path))
    assert p.n == 4 and math.isclose(p.area, 6.0)


@pytest.mark.parametrize("chord", [0.5, 0.05, 0.001])
def test_circle_respects_the_chord_tolerance(tmp_path: Path, chord: float) -> None:
    doc, msp = _doc()
    msp.add_circle((3, 4), 10)
    p = read_dxf_part(_save(doc, tmp_path), chord_tolerance=chord)
    v = np.asarray(p.vertices)
    assert np.allclose(np.hypot(v[:, 0] - 3, v[:, 1] - 4), 10)  # vertices on the circle
    assert _max_radial_gap(v, (3, 4), 10) <= chord
    # and not needlessly fine: one vertex fewer would break the tolerance
    d = 2 * math.pi / (p.n - 1)
    assert 10 * (1 - math.cos(d / 2)) > chord
    assert np.allclose(p.center_of_mass, [3, 4])
    assert math.isclose(p.area, math.pi * 100, rel_tol=0.1)


def test_polyline_bulges_are_arcs(tmp_path: Path) -> None:
    doc, msp = _doc()
    # a 10 x 10 square whose right side bulges out into a half circle
    msp.add_lwpolyline([(0, 0, 0), (10, 0, 1), (10, 10, 0), (0, 10, 0)], format="xyb",
                       close=True)
    p = read_dxf_part(_save(doc, tmp_path), chord_tolerance=0.001)
    assert math.isclose(p.area, 100 + math.pi * 25 / 2, rel_tol=1e-3)
    assert math.isclose(float(np.max(p.vertices[:, 0])), 15.0, abs_tol=1e-3)
    # negative bulge: the arc goes inwards
    doc, msp = _doc()
    msp.add_lwpolyline([(0, 0, 0), (10, 0, -1), (10, 10, 0), (0, 10, 0)], format="xyb",
                       close=True)
    q = read_dxf_part(_save(doc, tmp_path, "in.dxf"), chord_tolerance=0.001)
    assert math.isclose(q.area, 100 - math.pi * 25 / 2, rel_tol=1e-3)
    assert len(q.hull) < q.n  # non-convex


def test_old_style_polyline(tmp_path: Path) -> None:
    doc, msp = _doc()
    pl = msp.add_polyline2d([(0, 0), (4, 0), (4, 3)], close=True)
    assert pl.is_closed
    p = read_dxf_part(_save(doc, tmp_path))
    assert p.n == 3 and math.isclose(p.area, 6.0)


def test_chain_of_lines_and_arcs_with_a_hole(tmp_path: Path) -> None:
    doc, msp = _doc()
    # a slot: two lines and two half circles, drawn in no particular order or direction
    msp.add_line((10, 10), (0, 10))
    msp.add_arc((10, 5), 5, 270, 90)
    msp.add_line((10, 0), (0, 0))
    msp.add_arc((0, 5), 5, 90, 270)
    msp.add_circle((2, 5), 1.5)  # a hole off-centre
    p = read_dxf_part(_save(doc, tmp_path), chord_tolerance=0.001)
    assert math.isclose(p.area, 100 + 25 * math.pi, rel_tol=1e-3)  # hole not in the polygon
    # but it moves the centre of mass to the right of the slot's centre
    slot, hole = 100 + 25 * math.pi, math.pi * 1.5**2
    cx = (slot * 5 - hole * 2) / (slot - hole)
    assert p.com_given
    assert np.allclose(p.center_of_mass, [cx, 5], atol=1e-3)


def test_outer_loop_is_chosen_and_blocks_are_exploded(tmp_path: Path) -> None:
    doc, msp = _doc()
    blk = doc.blocks.new("PLATE")
    blk.add_lwpolyline([(0, 0), (20, 0), (20, 10), (0, 10)], close=True)
    msp.add_blockref("PLATE", (100, 0))
    msp.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)  # smaller, outside
    p = read_dxf_part(_save(doc, tmp_path))
    assert math.isclose(p.area, 200.0)
    assert np.allclose(p.center_of_mass, [110, 5])


def test_units_from_the_header(tmp_path: Path) -> None:
    doc, msp = _doc()
    doc.units = ezdxf.units.IN
    msp.add_lwpolyline([(0, 0), (1, 0), (0, 1)], close=True)
    assert read_dxf_part(_save(doc, tmp_path)).units == "in"


def test_errors(tmp_path: Path) -> None:
    with pytest.raises(InvalidInput, match="no such file"):
        load_part(tmp_path / "missing.dxf")
    bad = tmp_path / "garbage.dxf"
    bad.write_bytes(b"\x00\x01 this is not a drawing \xff")
    with pytest.raises(InvalidInput, match="is binary data"):
        load_part(bad)
    doc, msp = _doc()
    msp.add_line((0, 0), (1, 0))
    msp.add_line((1, 0), (1, 1))  # an open chain
    with pytest.raises(InvalidPart, match="stays open near"):
        load_part(_save(doc, tmp_path, "open.dxf"))
    doc, msp = _doc()
    msp.add_text("nothing here")
    with pytest.raises(InvalidPart, match="no closed outline"):
        load_part(_save(doc, tmp_path, "empty.dxf"))
    doc, msp = _doc()
    msp.add_lwpolyline([(0, 0), (1, 1), (1, 0), (0, 1)], close=True)
    with pytest.raises(InvalidPart, match="self-intersecting"):
        load_part(_save(doc, tmp_path, "bowtie.dxf"))
    doc, msp = _doc()
    msp.add_circle((0, 0), 1)
    f = _save(doc, tmp_path, "c.dxf")
    for c in (0.0, -1.0, math.nan, "x"):
        with pytest.raises(InvalidInput, match="chord tolerance"):
            read_dxf_part(f, chord_tolerance=c)  # type: ignore[arg-type]


def test_arc_points_sweeps_both_ways() -> None:
    a = arc_points((0.0, 0.0), 1.0, 0.0, -math.pi / 2, 0.01)
    assert np.allclose(a[0], [1, 0]) and np.allclose(a[-1], [0, -1])
    assert np.all(np.diff(np.arctan2(a[:, 1], a[:, 0])) < 0)
    tiny = arc_points((0.0, 0.0), 0.001, 0.0, 2 * math.pi, 0.01)
    assert len(tiny) == 3  # radius below the tolerance: a couple of chords suffice


def test_closed_ellipse_and_spline(tmp_path: Path) -> None:
    doc, msp = _doc()
    msp.add_ellipse((0, 0), major_axis=(10, 0), ratio=0.5)
    p = read_dxf_part(_save(doc, tmp_path, "e.dxf"), chord_tolerance=0.01)
    assert math.isclose(p.area, math.pi * 10 * 5, rel_tol=5e-3)
    assert np.allclose(p.center_of_mass, [0, 0], atol=1e-6)
    doc, msp = _doc()
    # fit points of a closed curve: the last repeats the first
    pts = [(0, 0), (10, 0), (10, 10), (0, 10), (0, 0)]
    msp.add_spline(fit_points=pts)
    q = read_dxf_part(_save(doc, tmp_path, "s.dxf"), chord_tolerance=0.01)
    assert q.n > 10
    v = np.asarray(q.vertices)
    for fp in pts[:-1]:  # the outline passes through the fit points
        assert float(np.min(np.hypot(*(v - np.array(fp)).T))) < 0.05
