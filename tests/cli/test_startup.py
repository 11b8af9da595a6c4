"""What the ``partfeeder`` command loads before it works (docs/performance.md,
"Start-up"): ``--help`` no numerical library, a command only its own module,
and option values converted without pydantic -- to the same values, with the
same errors, as typer's own conversion."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PART = ROOT / "src" / "partfeeder" / "data" / "example_part.json"

_LOADED = r"""
import contextlib, io, json, sys
from partfeeder.cli.main import main
out = io.StringIO()
with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
    try:
        main(sys.argv[1:])
    except SystemExit as e:
        code = e.code
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""


def _loaded(*args: str) -> tuple[int, set[str]]:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "MPLBACKEND": "Agg"}
    r = subprocess.run([sys.executable, "-c", _LOADED, *args], capture_output=True, text=True,
                       env=env, timeout=120, check=True)
    d = json.loads(r.stdout.strip().splitlines()[-1])
    return int(d["code"] or 0), set(d["modules"])


def _top(mods: set[str]) -> set[str]:
    return {m.split(".")[0] for m in mods}


def test_help_loads_no_numerical_library() -> None:
    code, mods = _loaded("--help")
    assert code == 0
    assert not _top(mods) & {"numpy", "pydantic", "shapely", "scipy", "matplotlib", "networkx",
                             "trimesh", "pymunk", "mujoco", "fastapi"}


def test_a_command_loads_its_own_module_and_no_typer_adapters() -> None:
    code, mods = _loaded("push", str(PART))
    assert code == 0
    assert "partfeeder.cli.push" in mods
    others = {m for m in mods if m.startswith("partfeeder.cli.")} - {
        "partfeeder.cli.push", "partfeeder.cli.common", "partfeeder.cli.main",
        "partfeeder.cli.startup"}
    assert not others, others
    # plain option values are converted without typer's pydantic adapters
    assert "typer._adapters" not in mods
    assert not _top(mods) & {"scipy", "matplotlib", "networkx", "trimesh", "pymunk", "mujoco"}


def test_every_command_has_a_one_paragraph_summary() -> None:
    from partfeeder.cli.main import app

    for info in app.registered_commands:
        assert info.short_help and "\n" not in info.short_help, info.name


@pytest.mark.parametrize("annotation, text, expected", [
    (int, "12", 12), (int, " -3 ", -3), (int, "+7", 7),
    (float, "0.5", 0.5), (float, "-1e-3", -1e-3), (float, ".25", 0.25), (float, "3.", 3.0),
    (float, "1E+2", 100.0), (float, "inf", float("inf")), (float, "7", 7.0),
    (str, "xy", "xy"), (Path, "a/b.json", Path("a/b.json")),
])
def test_plain_values_convert_as_typer_does(annotation, text, expected) -> None:
    """The fast path and typer's pydantic adapters give the same value."""
    import typer
    from typer._adapters import try_build_adapter
    from typer.models import OptionInfo
    from typer.testing import CliRunner

    from partfeeder.cli.startup import plain_value_coercion

    plain_value_coercion()  # what partfeeder.cli.main.main does first

    seen = []

    def cmd(value=typer.Option(..., "--value")) -> None:  # type: ignore[no-untyped-def]
        seen.append(value)

    cmd.__annotations__["value"] = annotation
    app = typer.Typer()
    app.command()(cmd)
    r = CliRunner().invoke(app, ["--value", text])
    assert r.exit_code == 0, r.output
    assert seen == [expected] and type(seen[0]) is type(expected)
    # typer's own conversion (a pydantic TypeAdapter) gives the same
    if annotation is not Path:
        own = try_build_adapter(annotation, OptionInfo()).validate_python(text)
        assert own == expected and type(own) is type(expected)


@pytest.mark.parametrize("annotation, text", [
    (int, "abc"), (int, "2.5"), (int, "1e3"), (float, "abc"), (float, "1,5"), (float, "")])
def test_bad_values_get_typers_message(annotation, text) -> None:
    """A value the fast path does not parse goes to typer's own conversion:
    the same one-line usage error (``partfeeder push --chord-tolerance abc``)."""
    import typer
    from typer.testing import CliRunner

    from partfeeder.cli.startup import plain_value_coercion

    plain_value_coercion()

    def cmd(value=typer.Option(..., "--value")) -> None:  # type: ignore[no-untyped-def]
        pass

    cmd.__annotations__["value"] = annotation
    app = typer.Typer()
    app.command()(cmd)
    r = CliRunner().invoke(app, ["--value", text])
    assert r.exit_code == 2
    assert "Invalid value for '--value'" in r.output
    assert "valid" in r.output  # pydantic's "Input should be a valid integer/number"


def test_usage_error_of_a_number_is_one_line(capsys) -> None:
    from partfeeder.cli.main import main

    with pytest.raises(SystemExit) as e:
        main(["push", str(PART), "--chord-tolerance", "abc"])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--chord-tolerance" in err[0] and "number" in err[0]
