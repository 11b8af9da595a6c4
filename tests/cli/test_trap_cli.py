"""``partfeeder trap`` end to end: JSON per docs/formats.md, files, one-line
errors with exit 2, ``--analyse`` round trip, ``partfeeder simulate``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from tests.helpers import part_file, runner
from tests.parts import bracket, square

from partfeeder.cli.main import app
from partfeeder.geometry import Part

TWO_PI = 2 * math.pi


def _rhombus(tmp_path: Path) -> Path:
    return part_file(tmp_path, Part.from_vertices([[0, 0], [2, 0], [3.2, 1.6], [1.2, 1.6]],
                                                  name="rhombus"))


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["gap", "canyon"])
def test_json_fields(tmp_path: Path, kind: str) -> None:
    r = runner.invoke(app, ["trap", str(part_file(tmp_path, bracket())), "--kind", kind,
                            "--json", "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["schema"] == "partfeeder/trap-design@1"
    for key in ("part", "stable_orientations", "period", "final_orientation", "verified",
                "kind", "parameters", "fed_orientation", "orientations", "feasible_region",
                "track_width", "tolerance"):
        assert key in d
    assert d["verified"] is True and d["kind"] == kind
    assert set(d["parameters"]) == ({"length"} if kind == "gap" else {"lower", "upper"})
    assert all(0 <= s < TWO_PI for s in d["stable_orientations"])
    fed = [o for o in d["orientations"] if o["fed"]]
    assert len(fed) == 1 and fed[0]["orientation"] == d["fed_orientation"]
    assert d["final_orientation"] == d["fed_orientation"]
    assert all((o["falls_at"] is None) == o["fed"] for o in d["orientations"])
    files = {p.name for p in (tmp_path / "o").iterdir()}
    assert {f"trap-{kind}.json", f"trap-{kind}.dxf", f"trap-{kind}.png",
            f"trap-{kind}.svg"} <= files


@pytest.mark.slow
def test_table_and_analyse_round_trip(tmp_path: Path) -> None:
    pf = part_file(tmp_path, bracket())
    r = runner.invoke(app, ["trap", str(pf), "--kind", "balcony", "--out", str(tmp_path)])
    assert r.exit_code == 0 and "rejected" in r.stdout and "fed" in r.stdout
    r2 = runner.invoke(app, ["trap", str(pf), "--analyse", str(tmp_path / "trap-balcony.json"),
                             "--json"])
    assert r2.exit_code == 0, r2.output
    d = json.loads(r2.stdout)
    assert d["verified"] and d["kind"] == "balcony"
    # a hand-written trap file that feeds two orientations: analysed, exit 0
    (tmp_path / "t.json").write_text(json.dumps({"kind": "balcony",
                                                 "parameters": {"width": 30.0}}))
    r3 = runner.invoke(app, ["trap", str(pf), "--analyse", str(tmp_path / "t.json"), "--json"])
    d3 = json.loads(r3.stdout)
    assert r3.exit_code == 0 and d3["verified"] is False and d3["fed_orientation"] is None
    assert sum(o["fed"] for o in d3["orientations"]) >= 2


@pytest.mark.slow
def test_simulate_re_checks_a_saved_trap(tmp_path: Path) -> None:
    pf = part_file(tmp_path, bracket())
    runner.invoke(app, ["trap", str(pf), "--kind", "gap", "--out", str(tmp_path)])
    from partfeeder.traps import resimulate

    data = json.loads((tmp_path / "trap-gap.json").read_text())
    rep = resimulate(data, n_random=200, seed=1)
    assert rep["verified"] and all(o["agrees"] for o in rep["orientations"])
    # tamper: claim another orientation is the fed one
    data["fed_orientation"] = next(o["orientation"] for o in data["orientations"]
                                   if not o["fed"])
    assert not resimulate(data, n_random=10)["verified"]


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--kind", "gap"], "no gap feeds exactly one"),
        (["--kind", "blah"], "unknown trap kind"),
        ([], "exactly one of --kind"),
        (["--kind", "slot", "--track-width", "1"], "narrower"),
        (["--analyse", "missing.json"], "no such file"),
    ],
)
def test_one_line_errors(tmp_path: Path, args: list[str], match: str) -> None:
    r = runner.invoke(app, ["trap", str(_rhombus(tmp_path)), *args])
    assert r.exit_code == 2
    assert match in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert "Traceback" not in r.output


def test_symmetric_part_has_no_trap(tmp_path: Path) -> None:
    r = runner.invoke(app, ["trap", str(part_file(tmp_path, square())), "--kind", "balcony"])
    assert r.exit_code == 2 and "only one stable orientation" in r.stderr


def test_bad_trap_file(tmp_path: Path) -> None:
    (tmp_path / "bad.json").write_text(json.dumps({"kind": "gap", "parameters": {}}))
    r = runner.invoke(app, ["trap", str(part_file(tmp_path, bracket())), "--analyse",
                            str(tmp_path / "bad.json")])
    assert r.exit_code == 2 and "malformed" in r.stderr


def test_feed_option(tmp_path: Path) -> None:
    pf = part_file(tmp_path, bracket())
    r = runner.invoke(app, ["trap", str(pf), "--kind", "balcony-pair", "--feed", "270",
                            "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert math.isclose(d["fed_orientation"], 1.5 * math.pi) and d["verified"]
    assert set(d["parameters"]) == {"balcony", "reverse_balcony"}
    r = runner.invoke(app, ["trap", str(pf), "--kind", "canyon", "--feed", "45"])
    assert r.exit_code == 2 and "not a stable orientation" in r.stderr
