"""Fixtures of the web app tests: part files of every format and the CLI's output."""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parents[2] / "src" / "partfeeder" / "data"

#: a small asymmetric tetrahedron: the quickest polyhedral designs
TET = {"name": "tet", "vertices": [[0, 0, 0], [30, 0, 0], [5, 20, 0], [8, 6, 15]]}


#: the outline of the STEP test solid (a prism 8 units high)
STEP_OUTLINE = [[0, 0], [40, 0], [40, 12], [14, 24], [0, 24]]


def write_parts(d: Path) -> dict[str, Path]:
    """One part file of every upload format in ``d``."""
    import ezdxf
    import trimesh

    d.mkdir(parents=True, exist_ok=True)
    files = {"json": d / "bracket.json"}
    files["json"].write_bytes((DATA / "example_part.json").read_bytes())
    doc = ezdxf.new()
    doc.modelspace().add_lwpolyline([(0, 0), (40, 0), (40, 10), (10, 25), (0, 25)], close=True)
    files["dxf"] = d / "plate.dxf"
    doc.saveas(files["dxf"])
    files["svg"] = d / "tab.svg"
    files["svg"].write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 50 30">'
                            '<path d="M 0 0 L 50 0 L 50 10 L 20 30 L 0 30 Z"/></svg>')
    mesh = trimesh.Trimesh(vertices=TET["vertices"], faces=[[0, 2, 1], [0, 1, 3], [1, 2, 3],
                                                            [0, 3, 2]])
    mesh.fix_normals()
    for ext in ("stl", "obj", "ply"):
        files[ext] = d / f"tet.{ext}"
        mesh.export(files[ext])
    files["mesh-json"] = d / "tet.json"
    files["mesh-json"].write_text(json.dumps(TET))
    files["broken"] = d / "broken.dxf"
    files["broken"].write_text("this is not a DXF file\n")
    files["broken-step"] = d / "broken.step"
    files["broken-step"].write_text("ISO-10303-21;\nHEADER;\nthis is not a STEP file\n")
    try:
        from tests.cad.occ_parts import prism_solid, write

        files["step"] = write(d / "block.step", ("block", prism_solid(STEP_OUTLINE, 8.0)))
    except ImportError:  # Open CASCADE (the cad extra) is not installed
        pass
    return files


def have_occ() -> bool:
    """Whether Open CASCADE (cadquery-ocp) is installed: STEP files can be read."""
    try:
        import OCP  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.fixture(scope="session")
def part_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    return write_parts(tmp_path_factory.mktemp("parts"))


def cli(args: list[str], cwd: Path) -> tuple[int, str, str]:
    """``partfeeder ARGS`` in-process, in directory ``cwd``: exit code, stdout, stderr."""
    from typer.testing import CliRunner

    from partfeeder.cli.main import app

    old = os.getcwd()
    os.chdir(cwd)
    try:
        r = CliRunner().invoke(app, args)
    finally:
        with contextlib.suppress(OSError):
            os.chdir(old)
    return r.exit_code, r.stdout, r.stderr
