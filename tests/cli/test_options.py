"""Options across commands: one name for one bound, defaults and units said
in ``--help``, units checked against the supported list."""

from __future__ import annotations

import pytest
import typer.main

from partfeeder.cli.main import app, main

WEDGE = "src/partfeeder/data/example_wedge.json"


def _commands() -> dict[str, object]:
    return typer.main.get_command(app).commands  # type: ignore[attr-defined,no-any-return]


def _options(cmd: object) -> list[object]:
    return [p for p in cmd.params  # type: ignore[attr-defined]
            if p.param_type_name == "option" and p.name != "help"]


def _run(capsys: pytest.CaptureFixture[str], args: list[str]) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as e:
        main(args)
    out, err = capsys.readouterr()
    return int(e.value.code or 0), out, err


@pytest.mark.parametrize("name", sorted(_commands()))
def test_every_option_says_its_default(name):
    """A value option has a default shown by --help or says what happens
    without it; on/off flags are off by default."""
    for p in _options(_commands()[name]):
        if getattr(p, "is_flag", False) and not p.secondary_opts:  # type: ignore[attr-defined]
            continue
        if p.required or getattr(p, "hidden", False):  # type: ignore[attr-defined]
            continue
        said = "default" in (p.help or "").lower()  # type: ignore[attr-defined]
        assert p.default is not None or said, f"{name} {p.opts}"  # type: ignore[attr-defined]


def test_fence_angle_bounds_have_one_name():
    """Every command with fence-angle bounds calls them --min-angle/--max-angle."""
    with_bounds = {n for n, c in _commands().items()
                   if any("--min-angle" in p.opts for p in _options(c))}  # type: ignore[attr-defined]
    assert {"fences", "plates"} <= with_bounds
    for c in _commands().values():
        for p in _options(c):
            if {"--min-fence", "--max-fence"} & set(p.opts):  # type: ignore[attr-defined]
                assert p.hidden  # type: ignore[attr-defined]  # deprecated alias only


def test_old_name_still_works_with_a_note(capsys):
    code, out, err = _run(capsys, ["plates", WEDGE, "--min-fence", "50", "--max-angle", "40",
                                   "--no-physics"])
    lines = err.splitlines()
    assert code == 2 and out == ""
    assert "--min-fence is deprecated; use --min-angle" in lines[0]
    assert lines[1] == "partfeeder: fence angles need 0 <= --min-angle < --max-angle <= 90°"


def test_help_hides_the_old_names(capsys):
    code, out, _ = _run(capsys, ["plates", "--help"])
    assert code == 0 and "--min-angle" in out and "--min-fence" not in out


@pytest.mark.parametrize("cmd", ["plates", "jaw3d"])
def test_units_are_checked(capsys, cmd):
    code, out, err = _run(capsys, [cmd, WEDGE, "--units", "furlong"])
    assert code == 2 and out == "" and len(err.splitlines()) == 1
    assert "'furlong' is not a supported unit; use one of mm, cm" in err


@pytest.mark.parametrize("name", ["push", "squeeze", "fences", "pull", "trap", "jaw3d",
                                  "plates"])
def test_chord_tolerance_says_its_unit(name):
    p = next(p for p in _options(_commands()[name]) if "--chord-tolerance" in p.opts)  # type: ignore[attr-defined]
    assert "units" in p.help  # type: ignore[attr-defined]


#: how an option's help names the unit of its number
_UNIT = ("degrees", "part units", "part's units", "file's units", "seconds", "friction mu",
         "friction coefficient")


@pytest.mark.parametrize("name", sorted(_commands()))
def test_every_number_option_says_its_unit(name):
    """A decimal-number option says its unit (or that it is a friction
    coefficient) in --help: angles in degrees, lengths in the part's units,
    times in seconds."""
    for p in _options(_commands()[name]):
        if getattr(p, "hidden", False) or p.type_descriptor.annotation is not float:  # type: ignore[attr-defined]
            continue
        text = (p.help or "").lower()  # type: ignore[attr-defined]
        assert any(u in text for u in _UNIT), f"{name} {p.opts}: {p.help}"  # type: ignore[attr-defined]
