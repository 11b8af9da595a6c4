"""STEP files in a catalogue: planar devices design for the solid's footprint,
as for the same outline given as JSON."""

from __future__ import annotations

import json
from pathlib import Path

from tests.cad.occ_parts import prism_solid, require, write
from tests.helpers import part_file
from tests.parts import triangle

from partfeeder.batch import run_batch
from partfeeder.batch.catalogue import read_catalogue


def test_a_step_prism_is_fed_like_its_outline(tmp_path: Path) -> None:
    require()
    cat = tmp_path / "parts"
    cat.mkdir()
    part_file(cat, triangle(), "outline")
    write(cat / "prism.step", ("prism", prism_solid(triangle().vertices, 2.0)))
    assert [e.id for e in read_catalogue(cat)] == ["outline.json", "prism.step"]
    res = run_batch(cat, "push", tmp_path / "out", report=False)
    rows = {r["part_id"]: r for r in res.rows}
    assert rows["prism.step"]["status"] == "feasible", rows["prism.step"]
    assert rows["prism.step"]["part_kind"] == "planar"
    a, b = (json.loads((res.out / rows[k]["design_file"]).read_text())
            for k in ("outline.json", "prism.step"))
    assert a["pushes"] == b["pushes"]
    assert abs(a["final_orientation"] - b["final_orientation"]) < 1e-7
