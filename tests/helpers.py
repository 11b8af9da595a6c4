"""Helpers shared by the CLI tests: part files and the one-line error check."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from partfeeder.cli.main import app
from partfeeder.geometry import Part

runner = CliRunner()


def part_file(tmp_path: Path, part: Part, name: str | None = None) -> Path:
    """Write ``part`` as a part JSON file (docs/formats.md) named after it, or ``name``."""
    d = {"name": part.name, "units": part.units, "vertices": part.vertices.tolist()}
    if part.com_given:
        d["center_of_mass"] = part.center_of_mass.tolist()
    f = tmp_path / f"{name or part.name}.json"
    f.write_text(json.dumps(d))
    return f


def one_line_error(args: list[str]) -> str:
    """Run ``partfeeder *args``; assert it fails the CLI way (exit 2, nothing on
    stdout, one ``partfeeder: ...`` line on stderr, no traceback); return the line."""
    res = runner.invoke(app, args)
    assert res.exit_code == 2, (res.exit_code, res.stdout, res.stderr)
    assert res.stdout == ""
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and res.stderr.endswith("\n"), res.stderr
    assert lines[0].startswith("partfeeder: "), res.stderr
    assert "Traceback" not in res.stderr
    return lines[0]
