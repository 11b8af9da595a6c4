"""``partfeeder pull``: table, JSON per docs/formats.md, figures, errors, re-simulation, demo."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from partfeeder.cli.main import app
from partfeeder.demos.pull import demo_section
from partfeeder.feeders.finger import resimulate
from partfeeder.simulation.designs import resimulate as resimulate_any

runner = CliRunner()
TWO_PI = 2 * math.pi

PENTAGON = {"name": "pentagon", "vertices": [[0, 0], [5, 0], [6, 2], [2, 4], [0, 3]]}
POCKET = {"name": "pocket", "vertices": [[-4, 0], [-3, -1.5], [3, -1.5], [4, 0], [0.8, 0],
                                         [0.8, 2.0], [2.5, 2.0], [2.5, 2.3], [0.5, 2.3], [0.5, 0]]}


def _write(tmp_path: Path, obj: dict, name: str = "part.json") -> Path:  # type: ignore[type-arg]
    p = tmp_path / name
    p.write_text(json.dumps(obj))
    return p


def test_json_output_follows_conventions(tmp_path: Path) -> None:
    res = runner.invoke(app, ["pull", str(_write(tmp_path, PENTAGON)), "--json", "--trials", "50"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    assert d["schema"] == "partfeeder/pull-plan@1"
    for key in ("part", "stable_orientations", "period", "final_orientation", "verified",
                "stable_vertices", "reorientations", "final_vertex", "model"):
        assert key in d
    assert d["verified"] is True
    assert d["period"] == TWO_PI
    assert len(d["reorientations"]) == d["pulls"] - 1
    assert all(0 < a < TWO_PI for a in d["reorientations"])
    assert d["stable_orientations"] == sorted(d["stable_orientations"])
    assert all(0 <= a < TWO_PI for a in d["stable_orientations"])
    # final_orientation is sigma of final_vertex: direction from c through it
    c = np.array(d["part"]["center_of_mass"])
    fv = np.array(d["final_vertex"])
    assert math.isclose(d["final_orientation"], math.atan2(*(fv - c)[::-1]) % TWO_PI)
    assert d["final_vertex"] in d["stable_vertices"]
    i = d["stable_vertices"].index(d["final_vertex"])
    assert math.isclose(d["vertex_orientations"][i], d["final_orientation"])
    assert sorted(d["vertex_orientations"]) == d["stable_orientations"]
    assert d["monotone"] is True and d["planner"] == "shortest_plan"
    assert d["lemma_4_6_pulls"] >= d["pulls"]
    # a saved plan re-simulates, by schema
    rep = resimulate_any(d, n_random=50, seed=1)
    assert rep["verified"] and rep["success_rate"] == 1.0


@pytest.mark.slow
def test_table_and_figures(tmp_path: Path) -> None:
    out = tmp_path / "out"
    res = runner.invoke(app, ["pull", str(_write(tmp_path, PENTAGON)), "--out", str(out),
                              "--trials", "20"])
    assert res.exit_code == 0, res.output
    assert "pull plan: 4 pulls" in res.output and "monotonic" in res.output
    assert "verified" in res.output
    for f in ("pull-plan.json", "pull-model.png", "pull-model.svg", "pull-plan.png",
              "pull-plan.svg"):
        assert (out / f).stat().st_size > 1000, f


def test_unfeedable_part_is_one_line_exit_2(tmp_path: Path) -> None:
    res = runner.invoke(app, ["pull", str(_write(tmp_path, POCKET))])
    assert res.exit_code == 2
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and "can never be brought together" in lines[0]
    assert "Traceback" not in res.output


def test_bad_inputs_are_one_line_exit_2(tmp_path: Path) -> None:
    for args in (["pull", str(tmp_path / "missing.json")],
                 ["pull", str(_write(tmp_path, {"vertices": [[0, 0], [1, 0]]}, "bad.json"))],
                 ["pull", str(_write(tmp_path, PENTAGON)), "--max-nodes", "0"],
                 ["pull", "src/partfeeder/data/example_part.json", "--max-nodes", "1"]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, (args, res.output)
        assert len(res.output.strip().splitlines()) == 1 and "Traceback" not in res.output


def test_resimulate_detects_a_tampered_plan(tmp_path: Path) -> None:
    res = runner.invoke(app, ["pull", str(_write(tmp_path, PENTAGON)), "--json", "--trials", "20"])
    d = json.loads(res.stdout)
    d["reorientations"] = d["reorientations"][:-1]
    rep = resimulate(d, n_random=50)
    assert rep["verified"] is False and rep["success_rate"] < 1


@pytest.mark.slow
def test_demo_section(tmp_path: Path) -> None:
    sec = demo_section(tmp_path)
    assert sec.verified
    assert any("pentagon" in line and "monotonic" in line for line in sec.lines)
    assert any("bracket" in line and "not monotonic" in line for line in sec.lines)
    for f in sec.files:
        assert (tmp_path / f).exists()
