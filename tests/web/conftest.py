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
    return files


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
