"""STEP parts through the commands: the same --json as the same geometry
given as JSON or a mesh; STEP and drawings written by --out."""

from __future__ import annotations

import json

import pytest
from tests.cad.occ_parts import hull_solid, prism_solid, require, write
from tests.helpers import one_line_error, runner

require()

from partfeeder.cli.main import app  # noqa: E402
from partfeeder.io.mesh import example_polyhedron  # noqa: E402
from partfeeder.io.parts import example_part  # noqa: E402

EXAMPLE = "src/partfeeder/data/example_part.json"


def _json(args: list[str]) -> dict:
    res = runner.invoke(app, [*args, "--json"])
    assert res.exit_code == 0, res.stderr
    return json.loads(res.stdout)


@pytest.mark.parametrize("cmd", ["push", "squeeze", "fences"])
def test_planar_commands_read_step(tmp_path, cmd):
    ref = example_part()
    f = write(tmp_path / "bracket.step", ("bracket", prism_solid(ref.vertices, 6.0)))
    a, b = _json([cmd, EXAMPLE]), _json([cmd, str(f)])
    assert a["schema"] == b["schema"]
    assert b["part"]["name"] == "bracket"
    for key in ("stable_orientations", "final_orientation", "period"):
        assert b[key] == pytest.approx(a[key], abs=1e-7), key


@pytest.mark.slow
def test_jaw3d_reads_a_step_solid(tmp_path):
    f = write(tmp_path / "wedge.step", ("wedge", hull_solid(example_polyhedron().vertices)))
    out = tmp_path / "out"
    res = runner.invoke(app, ["jaw3d", str(f), "--out", str(out)])
    assert res.exit_code == 0, res.stderr
    assert (out / "jaw3d-plan.json").exists() or any(out.glob("*.json"))


def test_step_options_are_checked(tmp_path):
    from partfeeder.cad.occ import box

    f = write(tmp_path / "two.step", ("a", box((0, 0, 0), (1, 2, 3))),
              ("b", box((5, 0, 0), (9, 1, 1))))
    assert "--solid" in one_line_error(["push", str(f)])
    assert "no solid named 'c'" in one_line_error(["push", str(f), "--solid", "c"])
    assert "unknown plane" in one_line_error(["push", str(f), "--solid", "a", "--plane", "q"])
    assert "no face 9" in one_line_error(["push", str(f), "--solid", "1", "--face", "9"])
    assert "holds 2 solids" in one_line_error(["jaw3d", str(f)])
    res = runner.invoke(app, ["push", str(f), "--solid", "a", "--json"])
    assert res.exit_code == 0, res.stderr


@pytest.mark.slow
def test_fences_and_trap_out_write_step_and_drawings(tmp_path):
    out = tmp_path / "o"
    res = runner.invoke(app, ["trap", EXAMPLE, "--kind", "gap", "--out", str(out)])
    assert res.exit_code == 0, res.stderr
    for name in ("trap-gap.step", "trap-gap-drawing.pdf", "trap-gap-drawing.svg"):
        assert (out / name).stat().st_size > 0, name
    from partfeeder.io.step import read_step_solids

    names = [s.name for s in read_step_solids(out / "trap-gap.step")]
    assert names == ["track insert 1", "track insert 2", "railing"]
