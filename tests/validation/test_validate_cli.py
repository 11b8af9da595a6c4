"""``partfeeder validate`` end to end: the validation@1 JSON, files, one-line
errors with exit status 2, and the demo section."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from typer.testing import CliRunner

from partfeeder.cli.main import app
from partfeeder.feeders.jaw import MODEL, plan_push, push_plan_json
from partfeeder.io.parts import example_part

runner = CliRunner()


@pytest.fixture()
def push_file(tmp_path: Path) -> Path:
    f = tmp_path / "push.json"
    f.write_text(json.dumps(push_plan_json(plan_push(example_part()), True, MODEL)))
    return f


def test_validate_json(push_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    res = runner.invoke(app, ["validate", str(push_file), "--trials", "30", "--seed", "4",
                              "--tolerance", "none,angle=0.5deg,vertex=0.2%", "--robust-extra", "1",
                              "--json", "--out", str(out)])
    assert res.exit_code == 0, res.stderr
    rep = json.loads(res.stdout)
    assert rep["schema"] == "partfeeder/validation@1"
    assert rep["design_schema"] == "partfeeder/push-plan@1" and rep["verified"] is True
    assert rep["final_orientation"] == pytest.approx(math.pi / 2)
    t = rep["tolerance"]
    assert t["trials"] == 30 and t["tolerances"]["angle"] == pytest.approx(math.radians(0.5))
    assert t["tolerances"]["vertex"] > 0 and t["interval"][0] <= t["success_probability"]
    rob = rep["robust"]
    assert rob["design"]["schema"] == "partfeeder/push-plan@1" and rob["design"]["verified"]
    assert rob["design"]["pushes"] == 4 and rob["min_margin"] > rep["min_margin"]
    # a margin of 8.9° dwarfs 0.5° of action error: every instance works
    assert rob["tolerance"]["successes"] == 30 > t["successes"]
    assert rep["physics"] is None
    for name in ("validation.json", "validation.png", "validation.svg",
                 "validation-robust-design.json"):
        assert (out / name).is_file()
    saved = json.loads((out / "validation-robust-design.json").read_text())
    res = runner.invoke(app, ["simulate", str(out / "validation-robust-design.json")])
    assert res.exit_code == 0 and saved["reorientations"] == rob["design"]["reorientations"]


def test_same_seed_same_report(push_file: Path) -> None:
    args = ["validate", str(push_file), "--trials", "15", "--json"]
    a = json.loads(runner.invoke(app, args).stdout)
    b = json.loads(runner.invoke(app, args).stdout)
    c = json.loads(runner.invoke(app, [*args, "--seed", "9"]).stdout)
    assert a == b
    assert a["tolerance"]["max_action_errors"] != c["tolerance"]["max_action_errors"]


def test_text_output(push_file: Path) -> None:
    res = runner.invoke(app, ["validate", str(push_file), "--trials", "10"])
    assert res.exit_code == 0
    assert "Wilson interval" in res.stdout and "°" in res.stdout


@pytest.mark.parametrize("extra, msg", [
    (["--trials", "0"], "at least 1"),
    (["--tolerance", "angle=x"], "is not a number"),
    (["--tolerance", "none"], "nothing to do"),
    (["--robust-extra", "-1"], ">= 0"),
])
def test_one_line_errors(push_file: Path, extra: list[str], msg: str) -> None:
    res = runner.invoke(app, ["validate", str(push_file), *extra])
    assert res.exit_code == 2, (res.stdout, res.stderr)
    assert res.stdout == "" and len(res.stderr.splitlines()) == 1
    assert res.stderr.startswith("partfeeder: ") and msg in res.stderr


def test_bad_files(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    for f, msg in ((tmp_path / "missing.json", "no such file"), (bad, "not valid JSON")):
        res = runner.invoke(app, ["validate", str(f)])
        assert res.exit_code == 2 and msg in res.stderr and len(res.stderr.splitlines()) == 1
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"schema": "partfeeder/trap-design@1"}))
    res = runner.invoke(app, ["validate", str(other), "--robust"])
    assert res.exit_code == 2 and len(res.stderr.splitlines()) == 1


def test_demo_section(tmp_path: Path) -> None:
    from partfeeder.demos.validation import demo_section

    sec = demo_section(tmp_path)
    assert sec.verified and "validation-push.json" in sec.files
    assert (tmp_path / "validation-push.png").is_file()
    assert any("Wilson" in line for line in sec.lines)
    rep = sec.data["validation_push"]
    assert rep["schema"] == "partfeeder/validation@1" and rep["robust"]["extra_actions"] == 1
    assert rep["robust"]["tolerance"]["successes"] == 100  # the 4-push plan has 8.9° margins


def test_sensitivity(push_file: Path) -> None:
    res = runner.invoke(app, ["validate", str(push_file), "--trials", "20", "--sensitivity",
                              "--tolerance", "none,angle=2deg,vertex=0.1%", "--json"])
    assert res.exit_code == 0, res.stderr
    rep = json.loads(res.stdout)
    sens = rep["sensitivity"]
    assert set(sens) == {"angle", "vertex"}
    # 2° of action error dwarfs the 0.34° margin: the angle alone fails more often
    assert sens["angle"]["successes"] < sens["vertex"]["successes"]
    assert rep["tolerance"]["successes"] <= min(s["successes"] for s in sens.values()) + 5


def test_push_plans_run_in_physics(push_file: Path) -> None:
    res = runner.invoke(app, ["validate", str(push_file), "--physics", "--trials", "2",
                              "--tolerance", "none", "--json"])
    assert res.exit_code == 0, res.stderr
    ph = json.loads(res.stdout)["physics"]
    assert ph["trials"] == 2 and ph["engine"].startswith("pymunk") and "jaw" in ph["model"]
