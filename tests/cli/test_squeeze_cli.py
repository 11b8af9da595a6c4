"""``partfeeder squeeze`` end to end (CliRunner): the table, ``--json`` per
docs/formats.md for both grasps, ``--out`` figures, one-line errors with exit
status 2, and saved plans re-simulated by ``partfeeder simulate``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from tests.helpers import one_line_error, part_file, runner
from tests.parts import bracket, rectangle, square_off_center

from partfeeder.cli.main import app


def test_table_output(tmp_path: Path) -> None:
    f = part_file(tmp_path, rectangle())
    res = runner.invoke(app, ["squeeze", str(f)])
    assert res.exit_code == 0, res.stderr
    out = res.stdout
    assert "squeeze plan: 2 squeezes" in out and "unknown start" in out
    assert "final orientation 90.00°" in out and "verified" in out
    assert "oriented up to 180.00°" in out
    assert "Goldberg's greedy algorithm: 2 actions" in out


@pytest.mark.parametrize("grasp", ["squeeze", "push-grasp"])
def test_json_and_simulate(tmp_path: Path, grasp: str) -> None:
    f = part_file(tmp_path, bracket())
    res = runner.invoke(app, ["squeeze", str(f), "--grasp", grasp, "--json"])
    assert res.exit_code == 0, res.stderr
    d = json.loads(res.stdout)  # exactly one JSON object
    assert d["schema"] == "partfeeder/squeeze-plan@1" and d["kind"] == grasp
    assert d["verified"] is True
    assert len(d["reorientations"]) == d["squeezes"] - 1
    assert d["period"] == pytest.approx(math.pi if grasp == "squeeze" else 2 * math.pi)
    saved = tmp_path / "plan.json"
    saved.write_text(res.stdout)
    rep = runner.invoke(app, ["simulate", str(saved), "--trials", "50", "--json"])
    assert rep.exit_code == 0, rep.stderr
    r = json.loads(rep.stdout)
    assert r["verified"] and r["design_schema"] == "partfeeder/squeeze-plan@1"


def test_push_grasp_breaks_symmetry_that_squeezing_cannot(tmp_path: Path) -> None:
    f = part_file(tmp_path, square_off_center())
    sq = json.loads(runner.invoke(app, ["squeeze", str(f), "--json"]).stdout)
    pg = json.loads(runner.invoke(app, ["squeeze", str(f), "--grasp", "push-grasp",
                                        "--json"]).stdout)
    assert sq["period"] == pytest.approx(math.pi / 2) and sq["squeezes"] == 1
    assert pg["period"] == pytest.approx(2 * math.pi) and pg["squeezes"] == 4


@pytest.mark.slow  # figures / a thousand re-simulations
def test_out_writes_figures_and_json(tmp_path: Path) -> None:
    f = part_file(tmp_path, rectangle())
    res = runner.invoke(app, ["squeeze", str(f), "--grasp", "push-grasp", "--out",
                              str(tmp_path / "o")])
    assert res.exit_code == 0, res.stderr
    names = {p.name for p in (tmp_path / "o").iterdir()}
    assert {"push-grasp-plan.json", "push-grasp-plan.png", "push-grasp-plan.svg",
            "squeeze-function.png", "squeeze-function.svg"} <= names


def test_errors_are_one_line(tmp_path: Path) -> None:
    f = part_file(tmp_path, rectangle())
    assert "unknown --grasp 'pinch'" in one_line_error(["squeeze", str(f), "--grasp", "pinch"])
    assert "no such file" in one_line_error(["squeeze", str(tmp_path / "missing.json")])
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}))
    assert "self-intersecting" in one_line_error(["squeeze", str(bad), "--json"])
    two = tmp_path / "two.json"
    two.write_text(json.dumps({"vertices": [[0, 0], [1, 0]]}))
    assert "at least 3" in one_line_error(["squeeze", str(two)])
