"""Usage errors through the real entry point: one line on stderr, exit 2,
for every command; ``--version``; flags shown as flags in ``--help``."""

from __future__ import annotations

import pytest

from partfeeder.cli.main import COMMAND_MODULES, app, main

EXAMPLE = "src/partfeeder/data/example_part.json"


def _run(capsys: pytest.CaptureFixture[str], args: list[str]) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as e:
        main(args)
    out, err = capsys.readouterr()
    return int(e.value.code or 0), out, err


def _commands() -> list[str]:
    import typer.main

    return sorted(typer.main.get_command(app).commands)  # type: ignore[attr-defined]


def test_every_command_is_listed():
    assert set(COMMAND_MODULES) <= set(_commands())


@pytest.mark.parametrize("cmd", _commands())
def test_unknown_option_is_one_line(capsys, cmd):
    code, out, err = _run(capsys, [cmd, "--no-such-option"])
    assert code == 2 and out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("partfeeder: No such option: --no-such-option")
    assert f"partfeeder {cmd} --help" in lines[0]
    assert "╭" not in err and "Traceback" not in err


@pytest.mark.parametrize("args", [
    ["push"],                                   # missing argument
    ["push", EXAMPLE, "--robust-extra", "x"],   # not an integer
    ["fences", EXAMPLE, "--friction", "abc"],   # not a number
    ["no-such-command"],
])
def test_bad_usage_is_one_line(capsys, args):
    code, out, err = _run(capsys, args)
    assert code == 2 and out == ""
    assert len(err.splitlines()) == 1 and err.startswith("partfeeder: "), err


def test_version(capsys):
    from importlib.metadata import version

    code, out, _ = _run(capsys, ["--version"])
    assert code == 0 and out.strip() == f"partfeeder {version('partfeeder')}"


def test_help_shows_flags_as_flags(capsys):
    code, out, _ = _run(capsys, ["push", "--help"])
    assert code == 0
    line = next(ln for ln in out.splitlines() if "--json" in ln)
    assert "<bool>" not in line
    assert "<float>" in next(ln for ln in out.splitlines() if "--chord-tolerance" in ln)


def test_no_arguments_shows_help(capsys):
    code, out, err = _run(capsys, [])
    assert code == 0 and "Usage" in out and err == ""
