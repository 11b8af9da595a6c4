"""``validate TRAP.json --physics``: per orientation counts against the
exact prediction, random arrivals, and the CLI report."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from tests.helpers import part_file, runner

pytest.importorskip("mujoco")

from partfeeder.cli.main import app  # noqa: E402
from partfeeder.geometry import Part  # noqa: E402
from partfeeder.traps import design_trap, trap_json  # noqa: E402
from partfeeder.validation.physics import run_physics  # noqa: E402
from partfeeder.validation.traps import rejection_depths, unsafe_lengths  # noqa: E402

RECT = Part.from_vertices([[0, 0], [40, 0], [40, 20], [0, 20]], name="rect")


def test_balcony_on_the_track_agrees_with_the_analysis() -> None:
    d = design_trap(RECT, "balcony")
    res = run_physics(trap_json(d), 3, seed=1, random_trials=4)
    rows = res.extra["per_orientation"]
    assert len(rows) == len(d.verdicts) and len(res.success) == 3 * len(rows)
    for r, v in zip(rows, d.verdicts, strict=True):
        assert r["predicted"] == ("fed" if v.fed else "rejected")
        assert r["fed"] + r["fell"] + r["stuck"] + r["turned"] == 3
        assert r["agrees"], r
    assert res.success_rate == 1.0 and not res.notes
    rnd = res.extra["random"]
    assert rnd["trials"] == 4 and 0 <= rnd["yield"] <= 1
    assert sum(o["measured"] for o in rnd["orientation_probability"]) + rnd["unsettled"] \
        == pytest.approx(1.0)
    assert 20 < res.extra["conveying_speed"] < 150


def test_unsafe_lengths_and_depths() -> None:
    d = design_trap(RECT, "balcony")
    lengths = unsafe_lengths(d.verdicts)
    depths = rejection_depths(d.placements, d.verdicts, d.trap)
    for v, ln, (dep, towards) in zip(d.verdicts, lengths, depths, strict=True):
        if v.fed:
            assert ln == 0 and dep == 0
        else:
            # the standing rectangle (c_y = 20) over a balcony of width 15 falls
            # away from the railing, 5 beyond the edge, over the whole balcony
            assert dep == pytest.approx(20 - d.parameters["width"], abs=0.05)
            assert not towards and ln > 40


def test_validate_cli_prints_the_table(tmp_path: Path) -> None:
    r = runner.invoke(app, ["trap", str(part_file(tmp_path, RECT)), "--kind", "balcony",
                            "--json"])
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert data["feed_rate"]["yield"] == pytest.approx(
        next(o["probability"] for o in data["orientations"] if o["fed"]))
    f = tmp_path / "trap.json"
    f.write_text(r.stdout)
    r = runner.invoke(app, ["validate", str(f), "--physics", "--trials", "2",
                            "--tolerance", "none"])
    assert r.exit_code == 0, r.output
    assert "predicted fed" in r.output and "random arrivals" in r.output


def test_plot_trap_physics(tmp_path: Path) -> None:
    from partfeeder.render.traps import plot_trap_physics

    ph = {"per_orientation": [
        {"orientation": 0.0, "predicted": "fed", "fed_rate": 0.9, "fed_interval": [0.6, 0.98],
         "agrees": False, "trials": 10},
        {"orientation": 1.5, "predicted": "rejected", "fed_rate": 0.0,
         "fed_interval": [0.0, 0.3], "agrees": True, "trials": 10}],
        "random": {"trials": 10, "unsettled": 0.2, "yield": 0.4, "orientation_probability": [
            {"orientation": 0.0, "quasi_static": 0.5, "measured_settled": 0.6},
            {"orientation": 1.5, "quasi_static": 0.5, "measured_settled": 0.4}]}}
    files = plot_trap_physics(ph, tmp_path / "track")
    assert [f.suffix for f in files] == [".png", ".svg"] and all(f.stat().st_size for f in files)
