"""Every command given each kind of wrong file: one line on stderr, exit 2,
saying what the file is, what was expected and which command takes it
(never a decoding error, a traceback or a design for the wrong thing)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from partfeeder.cli.main import main

DATA = Path(__file__).resolve().parents[2] / "src" / "partfeeder" / "data"
PART = DATA / "example_part.json"

_FENCE = {"schema": "partfeeder/fence-design@1", "part": {"name": "p"}}
_TRAP_DESIGN = {"schema": "partfeeder/trap-design@1", "part": {"name": "p"}}


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """One file of every kind (the designs need only their schema: the kind
    is refused before any field is read)."""
    d = tmp_path_factory.mktemp("kinds")
    out = {
        "mesh": d / "bracket.stl",
        "mesh-json": d / "wedge.json",
        "part": d / "part.json",
        "part-dxf": d / "part.dxf",
        "fence-design": d / "fence.json",
        "trap-design": d / "trap-design.json",
        "trap-file": d / "trap.json",
        "report": d / "sim.json",
        "binary": d / "junk.json",
        "binary-bin": d / "junk.bin",
        "empty": d / "empty.json",
        "folder": d / "afolder",
    }
    shutil.copy(DATA / "example_bracket.stl", out["mesh"])
    shutil.copy(DATA / "example_wedge.json", out["mesh-json"])
    shutil.copy(PART, out["part"])
    out["part-dxf"].write_text("0\nSECTION\n2\nENTITIES\n0\nENDSEC\n0\nEOF\n")
    out["fence-design"].write_text(json.dumps(_FENCE))
    out["trap-design"].write_text(json.dumps(_TRAP_DESIGN))
    out["trap-file"].write_text(json.dumps({"kind": "gap", "parameters": {"length": 30}}))
    out["report"].write_text(json.dumps({"schema": "partfeeder/simulation@1"}))
    junk = bytes(range(256)) * 8
    out["binary"].write_bytes(junk)
    out["binary-bin"].write_bytes(junk)
    out["empty"].write_bytes(b"")
    out["folder"].mkdir()
    return out


#: command -> (how to call it with FILE, what it expects, the wrong kinds)
_PLANAR_WRONG = ("mesh", "mesh-json", "fence-design", "trap-design", "trap-file", "report",
                 "binary", "binary-bin", "empty", "folder")
_MESH_WRONG = ("part", "part-dxf", "fence-design", "trap-design", "trap-file", "report",
               "binary", "binary-bin", "empty", "folder")
_DESIGN_WRONG = ("mesh", "mesh-json", "part", "part-dxf", "trap-file", "report", "binary",
                 "binary-bin", "empty", "folder")
_TRAP_WRONG = ("mesh", "mesh-json", "part", "part-dxf", "fence-design", "report", "binary",
               "binary-bin", "empty", "folder")
_CATALOGUE_WRONG = ("fence-design", "trap-design", "trap-file", "report", "binary",
                    "binary-bin", "empty")

COMMANDS: dict[str, tuple[list[str], str, tuple[str, ...]]] = {
    "push": (["push", "FILE"], "a planar part", _PLANAR_WRONG),
    "squeeze": (["squeeze", "FILE"], "a planar part", _PLANAR_WRONG),
    "fences": (["fences", "FILE", "--physics-trials", "0"], "a planar part", _PLANAR_WRONG),
    "pull": (["pull", "FILE"], "a planar part", _PLANAR_WRONG),
    "trap": (["trap", "FILE", "--kind", "gap"], "a planar part", _PLANAR_WRONG),
    "jaw3d": (["jaw3d", "FILE"], "a polyhedral part", _MESH_WRONG),
    "plates": (["plates", "FILE", "--no-physics"], "a polyhedral part", _MESH_WRONG),
    "simulate": (["simulate", "FILE"], "a design", _DESIGN_WRONG),
    "validate": (["validate", "FILE", "--trials", "2"], "a design", _DESIGN_WRONG),
    "trap --analyse": (["trap", str(PART), "--analyse", "FILE"], "a trap file", _TRAP_WRONG),
    "batch": (["batch", "FILE", "--out", "OUT", "--jobs", "1"], "a catalogue",
              _CATALOGUE_WRONG),
}

#: the command(s) each kind of file is meant for, named in the message
TAKEN_BY = {
    "mesh": "`partfeeder jaw3d` or `partfeeder plates`",
    "mesh-json": "`partfeeder jaw3d` or `partfeeder plates`",
    "part": "`partfeeder push`",
    "part-dxf": "`partfeeder push`",
    "fence-design": "`partfeeder simulate` or `partfeeder validate`",
    "trap-design": "`partfeeder simulate`",
    "trap-file": "`partfeeder trap PART --analyse FILE`",
    "folder": "`partfeeder batch`",
}

#: what the message says the file is
IS = {
    "mesh": "is a polyhedral part", "mesh-json": "is a polyhedral part",
    "part": "is a planar part", "part-dxf": "is a planar part",
    "fence-design": "is a fences design", "trap-design": "is a trap design",
    "trap-file": "is a trap file", "report": "is a simulation report",
    "binary": "is binary data", "binary-bin": "is binary data",
    "empty": "is an empty file", "folder": "is a folder",
}

CASES = [(cmd, kind) for cmd, (_, _, wrong) in COMMANDS.items() for kind in wrong]


@pytest.mark.parametrize(("cmd", "kind"), CASES, ids=[f"{c}-{k}" for c, k in CASES])
def test_wrong_kind_is_one_line_naming_the_right_command(capsys, tmp_path, files, cmd, kind):
    argv, expected, _ = COMMANDS[cmd]
    f = files[kind]
    args = [str(f) if a == "FILE" else str(tmp_path / "out") if a == "OUT" else a for a in argv]
    with pytest.raises(SystemExit) as e:
        main(args)
    out, err = capsys.readouterr()
    assert e.value.code == 2, err
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    line = lines[0]
    assert line.startswith(f"partfeeder: {f} {IS[kind]}"), line
    assert f"not {expected}" in line, line
    if kind in TAKEN_BY:
        assert TAKEN_BY[kind] in line, line
    assert "codec" not in line and "Traceback" not in err
    assert not (tmp_path / "out").exists()  # refused before any work


@pytest.mark.parametrize("kind", ["part", "mesh", "fence-design", "trap-file", "folder"])
def test_right_kinds_pass_the_check(files, kind):
    """The check refuses only the wrong kinds: each file passes for the
    reader it is meant for."""
    from partfeeder.io.kinds import json_kind, path_kind, require_kind

    want = {"part": "part", "mesh": "mesh", "fence-design": "design", "trap-file": "trap",
            "folder": "catalogue"}[kind]
    f = files[kind]
    require_kind(f, want)
    if f.suffix == ".json":
        require_kind(f, want, json_kind(json.loads(f.read_text())))
    assert path_kind(f).kind in {"unknown", "mesh", "folder"}


def test_binary_mesh_is_not_binary_junk(files):
    """A binary STL is a mesh, not 'binary data'."""
    from partfeeder.io.kinds import path_kind

    assert path_kind(files["mesh"]).kind == "mesh"


def test_trap_kinds_match_the_trap_schemas():
    from partfeeder.io.kinds import TRAP_KINDS
    from partfeeder.io.schemas import TRAP_PARAMETERS

    assert tuple(TRAP_PARAMETERS) == TRAP_KINDS


def test_help_imports_no_heavy_module():
    """``partfeeder --help`` starts without numpy, pydantic, scipy, matplotlib,
    networkx or shapely (benchmarks/bench_startup.py measures the time)."""
    import subprocess
    import sys

    code = ("import sys, contextlib, io\nfrom partfeeder.cli.main import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n        main(['--help'])\n    except SystemExit:\n        pass\n"
            "print(sorted(m for m in ('numpy', 'pydantic', 'scipy', 'matplotlib', 'networkx', "
            "'shapely', 'trimesh') if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "[]", r.stdout
