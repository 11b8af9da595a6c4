"""``partfeeder fences``: table, JSON per docs/formats.md, one-line errors (exit 2)."""

import json
import math
from pathlib import Path

import pytest
from typer.testing import CliRunner

from partfeeder.cli.fences import parse_angles
from partfeeder.cli.main import app
from partfeeder.errors import InvalidInput

runner = CliRunner()


@pytest.fixture()
def part_file(tmp_path: Path) -> Path:
    p = tmp_path / "bracket.json"
    p.write_text(json.dumps({"name": "bracket", "vertices": [[0, 0], [60, 0], [60, 12], [24, 12],
                                                             [24, 40], [8, 40], [0, 28]]}))
    return p


def _json(args: list[str]) -> dict:  # type: ignore[type-arg]
    r = runner.invoke(app, ["fences", *args, "--json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


def test_table(part_file: Path) -> None:
    r = runner.invoke(app, ["fences", str(part_file)])
    assert r.exit_code == 0, r.output
    for word in ("fence design", "side", "angle", "reorientation", "margin", "verified", "°"):
        assert word in r.stdout


@pytest.mark.parametrize("algorithm", ["graph", "output-sensitive", "bfs"])
def test_json_per_conventions(part_file: Path, algorithm: str) -> None:
    d = _json([str(part_file), "--algorithm", algorithm])
    assert d["schema"] == "partfeeder/fence-design@1"
    assert d["verified"] is True and d["algorithm"] == algorithm
    assert set(d["part"]) >= {"name", "center_of_mass", "hull", "units"}
    assert d["stable_orientations"] == sorted(d["stable_orientations"])
    assert all(0 <= s < 2 * math.pi for s in d["stable_orientations"])
    assert d["period"] == pytest.approx(2 * math.pi)
    for f in d["fences"]:
        assert f["side"] in ("left", "right")
        assert (-math.pi / 2 < f["angle"] < 0) if f["side"] == "left" else (
            0 < f["angle"] < math.pi / 2)
        assert {"reorientation", "margin", "position", "length"} <= set(f)
    assert d["friction"] == 0.0 and "belt_width" in d


@pytest.mark.slow
def test_options_reach_the_design(part_file: Path) -> None:
    d = _json([str(part_file), "--friction", "0.2", "--min-angle", "15", "--max-angle", "80"])
    assert all(math.radians(15) < abs(f["angle"]) < math.radians(80) for f in d["fences"])
    assert d["friction"] == 0.2
    d = _json([str(part_file), "--angles", "-45,45,-30"])
    assert {round(math.degrees(f["angle"]), 9) for f in d["fences"]} <= {-45.0, 45.0, -30.0}
    d = _json([str(part_file), "--max-same-side", "1"])
    sides = [f["side"] for f in d["fences"]]
    assert all(a != b for a, b in zip(sides, sides[1:], strict=False))
    d = _json([str(part_file), "--alternate"])
    alt = [f["side"] for f in d["fences"]]
    plain = [f["side"] for f in _json([str(part_file)])["fences"]]
    assert d["selection"] == "trade-off" and d["min_margin"] >= math.radians(2.5)

    def succ(s: list[str]) -> int:
        return sum(a == b for a, b in zip(s, s[1:], strict=False))

    assert succ(alt) <= succ(plain)
    d = _json([str(part_file), "--algorithm", "bfs", "--max-same-side", "2"])
    assert d["algorithm"] == "dijkstra" and d["selection"] == "shortest"
    d = _json([str(part_file), "--exit-angle", "3"])
    assert d["exit_angle"] == pytest.approx(math.radians(3)) and d["verified"]


@pytest.mark.slow
def test_out_dir_and_simulate(part_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    r = runner.invoke(app, ["fences", str(part_file), "--friction", "0.1", "--out", str(out)])
    assert r.exit_code == 0, r.output
    for name in ("fence-design.json", "fence-layout.dxf", "fence-layout.png",
                 "fence-layout.svg", "fence-traversal.gif"):
        assert (out / name).stat().st_size > 0, name
    r = runner.invoke(app, ["simulate", str(out / "fence-design.json"), "--json"])
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["verified"] is True


@pytest.mark.parametrize("args, message", [
    (["--friction", "3"], "no fence angle is admissible"),
    (["--friction", "3", "--min-angle", "72", "--max-angle", "89"], "no stable edge"),
    (["--friction", "-1"], "friction"),
    (["--angles", "45"], "no fence design"),
    (["--angles", "abc"], "not a number"),
    (["--angles", "95"], "not in"),
    (["--min-angle", "60", "--max-angle", "30"], "no fence angle is admissible"),
    (["--max-angle", "120"], "--max-angle"),
    (["--max-same-side", "0"], "at least 1"),
    (["--algorithm", "fast"], "unknown algorithm"),
    (["--belt-width", "-3"], "belt-width"),
    (["--belt-width", "1"], "narrowest needs"),
    (["--exit-angle", "100"], "exit-angle"),
])
def test_errors_are_one_line_exit_2(part_file: Path, args: list[str], message: str) -> None:
    r = runner.invoke(app, ["fences", str(part_file), *args])
    assert r.exit_code == 2, r.output
    err = r.stderr.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert "Traceback" not in r.output


def test_missing_part_file(tmp_path: Path) -> None:
    r = runner.invoke(app, ["fences", str(tmp_path / "nope.json")])
    assert r.exit_code == 2
    assert len(r.stderr.strip().splitlines()) == 1


def test_parse_angles() -> None:
    assert parse_angles("-45,45,") == pytest.approx((-math.pi / 4, math.pi / 4))
    with pytest.raises(InvalidInput):
        parse_angles(" , ")
    with pytest.raises(InvalidInput):
        parse_angles("0")
