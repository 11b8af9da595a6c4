"""Every design command prints and writes the feed rate (yield, parts per
minute) with its assumptions, and ``--speed`` / ``--spacing`` set them:
``trap`` (track, default 50 mm/s), ``fences`` and ``plates`` (belt, default
150 mm/s); spacing default two diameters."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from tests.helpers import part_file, runner
from tests.parts import bracket

import partfeeder
from partfeeder.cli.main import app

WEDGE = str(Path(partfeeder.__file__).parent / "data" / "example_wedge.json")


def _args(cmd: str, tmp_path: Path) -> list[str]:
    if cmd == "plates":
        return ["plates", WEDGE, "--no-physics"]
    f = str(part_file(tmp_path, bracket()))
    if cmd == "trap":
        return ["trap", f, "--kind", "gap"]
    return ["fences", f, "--physics-trials", "0"]


@pytest.mark.parametrize("cmd,default_speed", [("trap", 50.0), ("fences", 150.0),
                                               ("plates", 150.0)])
def test_feed_rate_is_printed_and_settable(tmp_path: Path, cmd: str,
                                           default_speed: float) -> None:
    args = _args(cmd, tmp_path)
    r = runner.invoke(app, [*args, "--json"])
    assert r.exit_code == 0, r.output
    fr = json.loads(r.stdout)["feed_rate"]
    assert fr["speed"] == pytest.approx(default_speed) and fr["spacing"] > 0
    assert 0 < fr["yield"] <= 1 and fr["basis"]
    assert fr["parts_per_minute"] == pytest.approx(60 * fr["speed"] / fr["spacing"] * fr["yield"])
    r = runner.invoke(app, [*args, "--json", "--speed", "80", "--spacing", "120"])
    assert r.exit_code == 0, r.output
    fr2 = json.loads(r.stdout)["feed_rate"]
    assert (fr2["speed"], fr2["spacing"]) == (80.0, 120.0) and fr2["yield"] == fr["yield"]
    assert fr2["parts_per_minute"] == pytest.approx(40.0 * fr["yield"])
    assert fr2["recirculation"] == pytest.approx(1 - fr["yield"])
    # the table states the rate and both assumptions
    r = runner.invoke(app, [*args, "--speed", "80", "--spacing", "120"])
    assert r.exit_code == 0, r.output
    line = next(x for x in r.stdout.splitlines() if "parts/min" in x)
    m = re.search(r"([\d.]+) parts/min .*yield ([\d.]+) %", line)
    assert m and float(m.group(1)) == pytest.approx(40.0 * fr["yield"], abs=0.06)
    assert float(m.group(2)) == pytest.approx(100 * fr["yield"], abs=0.06)
    text = " ".join(r.stdout.split())
    assert "at 80 mm/s" in text and "spacing 120 mm" in text
    r = runner.invoke(app, [*args, "--speed", "0"])
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1


def test_trap_jam_check_option(tmp_path: Path) -> None:
    """``--jam-check N`` runs the design on the track and reports the jam
    rule's measurement in the JSON; the bracket's gap jams in 270°."""
    f = str(part_file(tmp_path, bracket()))
    r = runner.invoke(app, ["trap", f, "--kind", "gap", "--jam-check", "3", "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    jc = d["jam_check"]
    assert jc["trials"] == 3 and jc["runs"] == 3 * len(d["orientations"])
    assert jc["jams"] is (jc["max_rate"] > 0.05)
    assert jc["jams"] and any(w.startswith("jams:") for w in d["track_warnings"])
    r = runner.invoke(app, ["trap", f, "--kind", "gap", "--jam-check", "-1"])
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1
