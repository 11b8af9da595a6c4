"""Dimensioned drawings: every dimension on the drawing equals the design."""

from __future__ import annotations

import math

import pytest
from tests.parts import bracket

from partfeeder.feeders.fences.layout import layout_fences
from partfeeder.render.drawings import (
    angle_text,
    fence_drawing,
    length_text,
    read_drawing_dimensions,
    trap_drawing,
)

FENCES = [("left", -0.25 * math.pi), ("right", 0.2 * math.pi), ("left", -0.3 * math.pi)]


def test_fence_drawing_dimensions_match_the_layout(tmp_path):
    from partfeeder.cad.solids import fence_hardware

    part = bracket()
    lay = layout_fences(part, FENCES)
    pdf, svg = fence_drawing(lay, tmp_path / "belt", part_name=part.name, units="mm",
                             hardware=fence_hardware(lay), parameters=[("friction", "0")])
    assert pdf.read_bytes()[:5] == b"%PDF-"
    dims = read_drawing_dimensions(svg)
    assert dims["dim:belt:width"] == length_text(lay.belt_width)
    assert dims["dim:belt:length"] == length_text(lay.belt_length)
    for k, f in enumerate(lay.fences, start=1):
        d = f.to_dict()
        assert dims[f"dim:fence{k}:position"] == length_text(d["position"])
        assert dims[f"dim:fence{k}:length"] == length_text(d["length"])
        assert dims[f"dim:fence{k}:angle"] == angle_text(d["angle"])
        assert dims[f"dim:fence{k}:tip_radius"] == "R " + length_text(d["tip_radius"])
    assert dims["title:part"] == part.name and dims["title:units"] == "mm"
    assert dims["title:fences"] == str(len(FENCES))


@pytest.mark.parametrize("kind", ["gap", "canyon"])
def test_trap_drawing_dimensions_match_the_design(tmp_path, kind):
    from partfeeder.traps.design import design_trap

    d = design_trap(bracket(), kind)
    _, svg = trap_drawing(d.trap, tmp_path / "trap", part_name="bracket", units="mm",
                          kind=kind, parameters=d.parameters, track_thickness=3.0)
    dims = read_drawing_dimensions(svg)
    assert dims["dim:track:width"] == length_text(d.trap.track_width)
    for name, v in d.parameters.items():
        assert dims[f"dim:trap:{name}"] == length_text(v)
        assert dims[f"title:{name}"] == length_text(v)


def test_text_formats():
    assert length_text(12.345) == "12.3"
    assert angle_text(-1e-12) == "0.00°"
    assert angle_text(math.pi / 4) == "45.00°"
