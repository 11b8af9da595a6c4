"""``partfeeder push`` and ``partfeeder simulate`` end to end (CliRunner):
one-line errors with exit status 2 for every malformed input,
``--json`` checked field by field, symmetric parts, saved plans re-simulated."""

from __future__ import annotations

import json
import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from tests.helpers import one_line_error, part_file, runner
from tests.parts import hexagon, rectangle, square, square_off_center, triangle

from partfeeder.cli.main import app
from partfeeder.geometry import Part
from partfeeder.simulation.push import simulate_push

TWO_PI = 2 * math.pi


def _write(tmp_path: Path, name: str, text: str | bytes) -> Path:
    f = tmp_path / name
    if isinstance(text, bytes):
        f.write_bytes(text)
    else:
        f.write_text(text)
    return f


def _dxf(tmp_path: Path, name: str, build) -> Path:  # type: ignore[no-untyped-def]
    doc = ezdxf.new()
    build(doc.modelspace())
    f = tmp_path / name
    doc.saveas(f)
    return f


MALFORMED = [
    ("few.json", '{"vertices": [[0, 0], [1, 0]]}', "2 vertices; a polygon needs at least 3"),
    ("flat.json", '{"vertices": [[0, 0], [1, 0], [2, 0]]}', "zero area"),
    ("point.json", '{"vertices": [[1, 1], [1, 1], [1, 1], [1, 1]]}', "zero area"),
    ("bowtie.json", '{"vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}', "self-intersecting"),
    ("nan.json", '{"vertices": [[0, 0], [1, NaN], [0, 1]]}', "NaN or infinite"),
    ("inf.json", '{"vertices": [[0, 0], [Infinity, 0], [0, 1]]}', "NaN or infinite"),
    ("com.json", '{"vertices": [[0, 0], [1, 0], [0, 1]], "center_of_mass": [2, 2]}',
     "is not inside the part"),
    ("badjson.json", '{"vertices": [[0, 0], [1, 0], ', "is not valid JSON"),
    ("list.json", "[[0, 0], [1, 0], [0, 1]]", "must hold a JSON object"),
    ("novert.json", '{"name": "x"}', "no 'vertices' list"),
    ("words.json", '{"vertices": "square"}', "vertices"),
    ("part.txt", "0 0\n1 0\n0 1\n", "unknown part format '.txt'"),
    ("part", "0 0\n1 0\n0 1\n", "unknown part format ''"),
    ("garbage.dxf", b"\x00\x01\x02 not a drawing", "is binary data"),
    ("garbage.svg", "<svg><path", "not a valid SVG file"),
    ("open.svg", '<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0 L1 0 L1 1"/></svg>',
     "no closed path"),
    ("latin1.json", b'{"name": "\xe9", "vertices": []}', "not UTF-8 text"),
]


@pytest.mark.parametrize(("name", "text", "message"), MALFORMED,
                         ids=[m[0] for m in MALFORMED])
def test_malformed_input_gets_one_line_and_exit_2(tmp_path: Path, name: str, text: str,
                                                  message: str) -> None:
    line = one_line_error(["push", str(_write(tmp_path, name, text))])
    assert message in line
    # the same with --json: still nothing on stdout
    one_line_error(["push", "--json", str(tmp_path / name)])


def test_missing_file_and_dxf_errors(tmp_path: Path) -> None:
    assert "no such file" in one_line_error(["push", str(tmp_path / "nope.json")])
    assert "is a folder" in one_line_error(["push", str(tmp_path)])
    f = _dxf(tmp_path, "open.dxf", lambda m: m.add_line((0, 0), (1, 0)))
    assert "no closed outline" in one_line_error(["push", str(f)])
    g = _dxf(tmp_path, "c.dxf", lambda m: m.add_circle((0, 0), 5))
    assert "chord tolerance" in one_line_error(["push", str(g), "--chord-tolerance", "-1"])
    h = _dxf(tmp_path, "bow.dxf",
             lambda m: m.add_lwpolyline([(0, 0), (1, 1), (1, 0), (0, 1)], close=True))
    assert "self-intersecting" in one_line_error(["push", str(h)])


def test_simulate_errors(tmp_path: Path) -> None:
    assert "no such file" in one_line_error(["simulate", str(tmp_path / "d.json")])
    assert "not valid JSON" in one_line_error(["simulate", str(_write(tmp_path, "d.json", "{"))])
    assert "no 'schema'" in one_line_error(["simulate", str(_write(tmp_path, "e.json", "{}"))])
    f = _write(tmp_path, "f.json", json.dumps({"schema": "partfeeder/nothing@9"}))
    assert "unknown design schema" in one_line_error(["simulate", str(f)])
    g = _write(tmp_path, "g.json", json.dumps({"schema": "partfeeder/push-plan@1",
                                              "part": {"vertices": [[0, 0], [1, 0], [0, 1]]}}))
    assert "missing or has a bad field" in one_line_error(["simulate", str(g)])


def _push_json(tmp_path: Path, part: Part) -> dict:  # type: ignore[type-arg]
    res = runner.invoke(app, ["push", "--json", str(part_file(tmp_path, part))])
    assert res.exit_code == 0, res.stderr
    assert res.stderr == ""
    return json.loads(res.stdout)  # exactly one JSON object, nothing else


def _signed_area(v: list[list[float]]) -> float:
    a = np.asarray(v)
    x, y = a[:, 0], a[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _check_push_json(d: dict, part: Part) -> None:  # type: ignore[type-arg]
    """Every docs/formats.md field, checked against an independent simulation."""
    assert d["schema"] == "partfeeder/push-plan@1"
    assert d["part"]["name"] == part.name and d["part"]["units"] == part.units
    assert np.allclose(d["part"]["center_of_mass"], part.center_of_mass)
    assert _signed_area(d["part"]["hull"]) > 0  # ccw
    assert len(d["part"]["hull"]) == len(part.hull)
    st = d["stable_orientations"]
    assert st == sorted(st) and all(0 <= s < TWO_PI for s in st)
    period = d["period"]
    assert 0 < period <= TWO_PI + 1e-12
    q = round(TWO_PI / period)
    assert math.isclose(q * period, TWO_PI, rel_tol=1e-9)
    assert d["symmetry_order"] == q
    assert d["oriented_up_to_symmetry"] is (q > 1)
    assert len(st) % q == 0
    final = d["final_orientation"]
    assert 0 <= final < period
    assert min(abs(math.remainder(final - s, period)) for s in st) < 1e-9
    k = d["pushes"]
    assert len(d["reorientations"]) == k - 1 and len(d["steps"]) == k
    assert d["verified"] is True
    assert "frictionless" in d["model"]
    assert d["steps"][0]["reorientation"] is None and d["steps"][0]["interval"] is None
    for step, a in zip(d["steps"][1:], d["reorientations"], strict=True):
        lo, hi = step["interval"]
        assert lo < a < hi and math.isclose(step["margin"], min(a - lo, hi - a), rel_tol=1e-6)
    assert d["steps"][-1]["possible_orientations"] == [final]
    if k > 1:
        assert math.isclose(d["min_margin"], min(s["margin"] for s in d["steps"][1:]))
    # independent check: the contact-by-contact simulation from a fine grid
    for phi in np.linspace(0, TWO_PI, 181, endpoint=False) + 1e-4:
        o = simulate_push(part, float(phi))
        for a in d["reorientations"]:
            o = simulate_push(part, o + a)
        assert abs(math.remainder(o - final, period)) < 1e-9


@pytest.mark.parametrize(
    ("make", "period", "pushes"),
    [
        (square, math.pi / 2, 1),
        (rectangle, math.pi, 2),
        (hexagon, math.pi / 3, 1),
        (square_off_center, TWO_PI, None),
        (triangle, TWO_PI, None),
    ],
)
def test_push_json_field_by_field(tmp_path: Path, make, period: float,  # type: ignore[no-untyped-def]
                                  pushes: int | None) -> None:
    part = make()
    d = _push_json(tmp_path, part)
    _check_push_json(d, part)
    assert math.isclose(d["period"], period, rel_tol=1e-9)
    if pushes is not None:
        assert d["pushes"] == pushes
    if make is square_off_center:
        # the given centre of mass breaks the square's symmetry: fully oriented
        assert d["oriented_up_to_symmetry"] is False and d["symmetry_order"] == 1
        assert len(d["stable_orientations"]) <= 4


@pytest.mark.slow  # figures / a thousand re-simulations
def test_text_output_and_figures(tmp_path: Path) -> None:
    out = tmp_path / "out"
    res = runner.invoke(app, ["push", str(part_file(tmp_path, rectangle())), "--out", str(out)])
    assert res.exit_code == 0, res.stderr
    assert "push plan: 2 pushes" in res.stdout and "period 180.00°" in res.stdout
    assert "verified" in res.stdout
    for f in ("push-plan.json", "push-function.png", "push-function.svg", "push-plan.png",
              "push-plan.svg"):
        assert (out / f).stat().st_size > 0


@pytest.mark.slow  # figures / a thousand re-simulations
def test_simulate_a_saved_plan(tmp_path: Path) -> None:
    part = square_off_center()
    d = _push_json(tmp_path, part)
    saved = _write(tmp_path, "plan.json", json.dumps(d))
    res = runner.invoke(app, ["simulate", str(saved), "--json", "--trials", "200", "--seed", "3"])
    assert res.exit_code == 0, res.stderr
    rep = json.loads(res.stdout)
    assert rep["verified"] is True and rep["success_rate"] == 1.0
    assert rep["design_schema"] == "partfeeder/push-plan@1"
    assert len(rep["initial_orientations"]) == len(rep["final_orientations"]) >= 200
    assert all(abs(math.remainder(f - d["final_orientation"], d["period"])) < 1e-6
               for f in rep["final_orientations"])
    # a tampered plan (one reorientation dropped) does not verify: exit 1
    if len(d["reorientations"]) > 0:
        bad = dict(d, reorientations=d["reorientations"][:-1])
        res = runner.invoke(app, ["simulate", str(_write(tmp_path, "bad.json",
                                                         json.dumps(bad)))])
        assert res.exit_code == 1
        assert "verified: False" in res.stdout
    text = runner.invoke(app, ["simulate", str(saved)])
    assert text.exit_code == 0 and "success rate 100.0%" in text.stdout


def test_push_reads_dxf_and_svg_end_to_end(tmp_path: Path) -> None:
    def slot(m):  # type: ignore[no-untyped-def]
        m.add_line((0, 0), (40, 0))
        m.add_arc((40, 5), 5, 270, 90)
        m.add_line((40, 10), (0, 10))
        m.add_arc((0, 5), 5, 90, 270)
        m.add_circle((-1, 5), 2)  # a hole off-centre breaks the symmetry

    f = _dxf(tmp_path, "slot.dxf", slot)
    res = runner.invoke(app, ["push", "--json", "--chord-tolerance", "0.5", str(f)])
    assert res.exit_code == 0, res.stderr
    d = json.loads(res.stdout)
    assert d["verified"] is True and d["part"]["name"] == "slot"
    assert d["part"]["center_of_mass"][0] > 20  # moved right by the hole
    s = _write(tmp_path, "tri.svg", '<svg xmlns="http://www.w3.org/2000/svg">'
                                    '<path d="M 0 0 L 40 0 L 10 -20 Z"/></svg>')
    res = runner.invoke(app, ["push", "--json", str(s)])
    assert res.exit_code == 0, res.stderr
    d = json.loads(res.stdout)
    assert d["verified"] is True
    # y flipped: the apex at SVG y = -20 is at +20 in the part frame
    assert max(v[1] for v in d["part"]["hull"]) == 20.0


def test_meta_stable_part_through_the_cli(tmp_path: Path) -> None:
    """The cut square whose centre of mass projects exactly onto an end point
    of the cut edge: the edge is not reported as stable; the plan verifies."""
    part = Part.from_vertices([[0, 0], [2, 0], [2, 1], [1, 2], [0, 2]], name="cut-square",
                              center_of_mass=[0.5, 1.5])
    d = _push_json(tmp_path, part)
    _check_push_json(d, part)
    cut = 5 * math.pi / 4
    assert len(d["stable_orientations"]) == 3
    assert all(abs(math.remainder(s - cut, TWO_PI)) > 1e-3 for s in d["stable_orientations"])
