"""An outside checker's test: every design command's ``--json`` output read by
docs/formats.md alone, and malformed input everywhere.

For each design command (``push``, ``squeeze`` both grasps, ``fences``
frictionless / with friction / modular / alternating, ``pull``, ``trap`` of
every kind, ``jaw3d``, ``plates``) on the embedded example parts and on
canonical parts (``tests/parts.py``) the test asserts what docs/formats.md
promises: exactly one JSON object on stdout, the common fields
(``schema``, ``part``, ``stable_orientations``, ``period``,
``final_orientation``, ``verified``), the device's fields, radians
everywhere, and that ``partfeeder simulate`` re-verifies the saved design.
Push plans and frictionless fence designs are also re-run in an independent
radius-function model written here from the spec (2.2) and the fence-angle
convention, so a wrong sign in a convention cannot pass unnoticed.

Then every command gets malformed input (missing file, bad JSON, NaN vertex,
self-intersecting polygon, zero area, centre of mass outside, for meshes an
open mesh, for saved designs a tampered design) and must fail the CLI way:
exit status 2, one line on stderr, nothing on stdout, no traceback.

Runs in-process through typer's CliRunner (one run per command and part,
cached for the module), plus a few runs of the real entry point in a
subprocess running the same source tree as this test.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation
from tests.helpers import one_line_error, part_file, runner
from tests.parts import (
    hexagon,
    random_convex,
    random_star,
    rectangle,
    square,
    square_off_center,
    triangle,
)

import partfeeder
from partfeeder.cli.main import app

TWO_PI = 2 * math.pi
EPS = 1e-9  # float slack of a checker reading printed radians (not a model tolerance)

# --------------------------------------------------------------------- parts
PLANAR = {
    "bracket": None,  # the embedded example part (src/partfeeder/data/example_part.json)
    "square": square,
    "rectangle": rectangle,
    "triangle": triangle,
    "hexagon": hexagon,
    "square-off": square_off_center,
}
MESHES = {"wedge": "example_wedge.json", "bracket-stl": "example_bracket.stl"}


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Every part of the test as a file, by name."""
    d = tmp_path_factory.mktemp("conventions")
    out: dict[str, Path] = {}
    data = resources.files("partfeeder").joinpath("data")
    for name, make in PLANAR.items():
        if make is None:
            f = d / "bracket.json"
            f.write_text(data.joinpath("example_part.json").read_text())
            out[name] = f
        else:
            out[name] = part_file(d, make(), name)
    for name, fname in MESHES.items():
        f = d / fname
        f.write_bytes(data.joinpath(fname).read_bytes())
        out[name] = f
    out["dir"] = d
    return out


# ------------------------------------------------------------ design cases
#: (command arguments, part) -> expected schema kind
SCHEMA_KIND = {
    "push": "push-plan", "squeeze": "squeeze-plan", "fences": "fence-design",
    "pull": "pull-plan", "trap": "trap-design", "jaw3d": "jaw3d-plan",
    "plates": "plate-design",
}
TRAP_KINDS = ("balcony", "reverse-balcony", "balcony-pair", "gap", "canyon", "slot", "polygon")



#: commands (or trap kinds) whose designs take tens of seconds: run by CI, not by
#: ``pytest -m "not slow"``
SLOW_COMMANDS = ("jaw3d", "plates", "polygon")


def _cases() -> list[Any]:
    c: list[Any] = []

    def add(
        args: tuple[str, ...], parts: tuple[str, ...], marks: dict[str, Any] | None = None
    ) -> None:
        for p in parts:
            m = list((marks or {}).get(p, ()))
            if args[0] in SLOW_COMMANDS or args[-1] in SLOW_COMMANDS:
                m.append(pytest.mark.slow)  # tens of seconds each: 3D search, polygon traps
            c.append(pytest.param(args, p, id=" ".join((*args, p)), marks=m))

    planar = tuple(PLANAR)
    add(("push",), planar)
    add(("squeeze",), planar)
    add(("squeeze", "--grasp", "push-grasp"), ("bracket", "triangle", "square-off"))
    add(("fences",), ("bracket", "triangle", "rectangle", "square-off", "hexagon"))
    add(("fences", "--friction", "0.3"), ("bracket", "triangle", "square-off", "hexagon"))
    add(("fences", "--angles=-45,45"), ("bracket", "rectangle"))
    add(("fences", "--alternate"), ("bracket", "triangle", "square-off"))
    add(("pull",), planar)
    for k in TRAP_KINDS:
        add(("trap", "--kind", k), ("bracket",))
    add(("trap", "--kind", "balcony"), ("triangle", "rectangle", "square-off"))
    add(("trap", "--kind", "gap"), ("triangle",))
    add(("jaw3d",), tuple(MESHES))
    add(("plates", "--no-physics"), tuple(MESHES))
    return c


CASES = _cases()
UNMARKED = [pytest.param(*c.values, id=c.id, marks=[m for m in c.marks if m.name == "slow"])
            for c in CASES]

#: requests that have no design: exit 2 with one line, like bad input
INFEASIBLE = [
    (("trap", "--kind", "balcony"), "hexagon", "only one stable orientation up to symmetry"),
    (("trap", "--kind", "gap"), "square", "only one stable orientation up to symmetry"),
    (("fences", "--angles=-45,45"), "triangle", "no fence design"),
    (("fences", "--friction", "5"), "bracket", "no fence design exists"),
]


@cache
def _run(args: tuple[str, ...], path: str) -> tuple[int, str, str, str]:
    res = runner.invoke(app, [*args, "--json", path])
    exc = "" if res.exception is None or isinstance(res.exception, SystemExit) else repr(
        res.exception)
    return res.exit_code, res.stdout, res.stderr, exc


def design(files: dict[str, Path], args: tuple[str, ...], part: str) -> dict[str, Any]:
    """Run one design command; assert stdout is exactly one JSON object; return it."""
    code, out, err, exc = _run(args, str(files[part]))
    assert exc == "", exc
    assert code == 0, (code, err)
    assert err == "", f"stderr of a successful --json run: {err!r}"
    obj = json.loads(out)  # raises on anything but one JSON document
    assert isinstance(obj, dict)
    assert out.strip().startswith("{") and out.strip().endswith("}")
    return obj


# ---------------------------------------------------- independent push model
def _signed_area(v: np.ndarray) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


class RadiusPush:
    """Frictionless push function of a convex hull from its radius function
    (spec 2.2), written from docs/formats.md only: the orientation is the contact
    direction (inward normal of the jaw line, the push direction) in the part
    frame; the part turns so that its radius decreases, and rests where the
    radius has a local minimum, which is at an edge whose perpendicular from
    the centre of mass falls strictly inside it."""

    def __init__(self, hull: np.ndarray, com: np.ndarray) -> None:
        self.v = np.asarray(hull, float) - np.asarray(com, float)
        n = len(self.v)
        e = np.roll(self.v, -1, axis=0) - self.v
        # edge i = v[i] -> v[i+1]; inward normal of a ccw polygon is (-dy, dx)
        self.theta = np.mod(np.arctan2(e[:, 0], -e[:, 1]), TWO_PI)
        t = np.einsum("ij,ij->i", -self.v, e) / np.einsum("ij,ij->i", e, e)
        self.stable_edge = (t > EPS) & (t < 1 - EPS)
        self.n = n

    @property
    def stable(self) -> np.ndarray:
        return np.sort(self.theta[self.stable_edge])

    def _slope(self, i: int, th: float) -> float:
        w = self.v[i]  # r(th) = w . (-u(th)) on the arc of vertex i
        return float(w[0] * math.sin(th) - w[1] * math.cos(th))

    def __call__(self, th: float) -> float:
        th = th % TWO_PI
        for i in range(self.n):  # vertex i touches on the arc (theta[i-1], theta[i])
            lo, hi = self.theta[i - 1], self.theta[i]
            if (th - lo) % TWO_PI < (hi - lo) % TWO_PI:
                break
        if self._slope(i, th) < 0:  # radius decreases with th: turn ccw
            edge = i
            while not self.stable_edge[edge]:
                edge = (edge + 1) % self.n
        else:
            edge = (i - 1) % self.n
            while not self.stable_edge[edge]:
                edge = (edge - 1) % self.n
        return float(self.theta[edge])


class GridSqueeze:
    """Frictionless squeeze function (Goldberg 1993) on a fine grid, written
    from docs/formats.md only: the orientation is the contact direction of jaw 1;
    the part turns so that its width between the jaws decreases and rests at a
    local minimum of the width.  Steepest descent on ``2**17`` grid angles,
    every start's sink found by pointer doubling."""

    def __init__(self, hull: np.ndarray, n: int = 2**17) -> None:
        th = np.arange(n) * (TWO_PI / n)
        proj = np.c_[np.cos(th), np.sin(th)] @ np.asarray(hull, float).T
        w = proj.max(axis=1) - proj.min(axis=1)
        idx = np.arange(n)
        left, right = np.roll(w, 1), np.roll(w, -1)
        go_left = (left < w) & (left <= right)
        go_right = (right < w) & ~go_left
        sink = np.where(go_left, idx - 1, np.where(go_right, idx + 1, idx)) % n
        for _ in range(int(math.log2(n)) + 2):
            sink = sink[sink]
        self.sink, self.step, self.n = sink, TWO_PI / n, n

    @property
    def stable(self) -> np.ndarray:
        return np.unique(self.sink) * self.step

    def __call__(self, th: float) -> float:
        return float(self.sink[int(round((th % TWO_PI) / self.step)) % self.n] * self.step)


def _same_angle(a: float, b: float, period: float = TWO_PI, eps: float = 1e-7) -> bool:
    d = (a - b) % period
    return min(d, period - d) < eps


def _run_pushes(model: Any, reorientations: list[float], n: int = 720) -> set[float]:
    """Final orientations of the plan from ``n`` initial orientations."""
    out = []
    for th0 in np.random.default_rng(1).uniform(0, TWO_PI, n):
        th = model(float(th0))
        for a in reorientations:
            th = model(th + a)
        out.append(th)
    return set(np.round(out, 9))


# ------------------------------------------------------------ field checks
ANGLE_KEY = re.compile(r"angle|orientation|slope|heading|roll|period")
COUNT_KEY = re.compile(r"^n_|^verified_initial_orientations$|^initial_orientations$")


def _numbers_under_angle_keys(obj: Any, key: str = "") -> list[tuple[str, float]]:
    found: list[tuple[str, float]] = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            assert "deg" not in k.lower(), f"field {k!r} in degrees"
            found += _numbers_under_angle_keys(v, k)
    elif isinstance(obj, list):
        for v in obj:
            found += _numbers_under_angle_keys(v, key)
    elif isinstance(obj, int | float) and not isinstance(obj, bool) and ANGLE_KEY.search(key):
        if not (isinstance(obj, int) and COUNT_KEY.search(key)):
            found.append((key, float(obj)))
    return found


def check_radians(d: dict[str, Any]) -> None:
    """No angle looks like degrees: every number under an angle-like key is in [-2pi, 2pi]."""
    for key, x in _numbers_under_angle_keys(d):
        assert math.isfinite(x) and abs(x) <= TWO_PI + EPS, f"{key} = {x} is not radians"


def check_planar_part(p: dict[str, Any]) -> None:
    assert isinstance(p["name"], str) and p["name"]
    assert isinstance(p["units"], str) and p["units"]
    com = np.asarray(p["center_of_mass"], float)
    hull = np.asarray(p["hull"], float)
    assert com.shape == (2,) and hull.ndim == 2 and hull.shape[1] == 2 and len(hull) >= 3
    assert np.all(np.isfinite(hull)) and np.all(np.isfinite(com))
    assert _signed_area(hull) > 0, "hull vertices are not counter-clockwise"
    e = np.roll(hull, -1, axis=0) - hull
    f = np.roll(e, -1, axis=0)
    assert np.all(e[:, 0] * f[:, 1] - e[:, 1] * f[:, 0] > 0), "hull is not strictly convex"
    to_com = com - hull
    assert np.all(e[:, 0] * to_com[:, 1] - e[:, 1] * to_com[:, 0] > 0), "COM not inside hull"
    if "vertices" in p:
        v = np.asarray(p["vertices"], float)
        assert _signed_area(v) > 0, "part vertices are not counter-clockwise"
        assert _signed_area(v) <= _signed_area(hull) + EPS


def check_mesh_part(p: dict[str, Any]) -> None:
    from scipy.spatial import ConvexHull

    assert isinstance(p["name"], str) and p["name"]
    assert isinstance(p["units"], str) and p["units"]
    com = np.asarray(p["center_of_mass"], float)
    hv = np.asarray(p["hull_vertices"], float)
    assert com.shape == (3,) and hv.shape[1] == 3
    h = ConvexHull(hv)
    assert np.all(h.equations[:, :3] @ com + h.equations[:, 3] < 0), "COM not inside the hull"


def check_part_matches_file(p: dict[str, Any], path: Path, polyhedral: bool) -> None:
    """The printed part is the file's: same units, hull of its vertices, and the
    centre of mass docs/formats.md defines (area centroid of the polygon itself,
    volume centroid of the mesh, unless the file gives one)."""
    if polyhedral:
        import trimesh

        if path.suffix == ".json":
            src = json.loads(path.read_text())
            mesh = trimesh.convex.convex_hull(np.asarray(src["vertices"], float))
        else:
            src = {}
            mesh = trimesh.load(path, force="mesh")
        com = src.get("center_of_mass", mesh.center_mass)
        assert np.asarray(p["center_of_mass"]) == pytest.approx(com, abs=1e-9)
        return
    import shapely

    src = json.loads(path.read_text())
    assert p["name"] == src.get("name", path.stem) and p["units"] == src.get("units", "mm")
    poly = shapely.Polygon(src["vertices"])
    com = src.get("center_of_mass", [poly.centroid.x, poly.centroid.y])
    assert np.asarray(p["center_of_mass"]) == pytest.approx(com, abs=1e-9)
    assert _signed_area(np.asarray(p["hull"])) == pytest.approx(poly.convex_hull.area, rel=1e-12)


def check_common(d: dict[str, Any], command: str, polyhedral: bool) -> None:
    for key in ("schema", "part", "stable_orientations", "period", "final_orientation",
                "verified"):
        assert key in d, f"missing {key!r}"
    m = re.fullmatch(r"partfeeder/([a-z0-9-]+)@([0-9]+)", d["schema"])
    assert m and m.group(1) == SCHEMA_KIND[command], d["schema"]
    assert d["verified"] is True
    (check_mesh_part if polyhedral else check_planar_part)(d["part"])
    s = d["stable_orientations"]
    assert s and all(isinstance(x, float) for x in s)
    assert all(0 <= x < TWO_PI for x in s)
    assert all(b - a > EPS for a, b in zip(s, s[1:], strict=False)), f"not sorted/distinct: {s}"
    period = d["period"]
    assert 0 < period <= TWO_PI + EPS
    k = TWO_PI / period
    assert abs(k - round(k)) < 1e-9, f"period {period} does not divide 2pi"
    # the stable set is invariant under the period
    assert all(any(_same_angle(x + period, y) for y in s) for x in s)
    if not polyhedral:
        f = d["final_orientation"]
        assert isinstance(f, float) and 0 <= f < period + EPS
        assert any(_same_angle(f, x, period) for x in s), (f, s, period)
    check_radians(d)


def check_action_plan(d: dict[str, Any], count_key: str) -> None:
    """Push, squeeze and pull plans: k actions have k-1 reorientations."""
    k = d[count_key]
    r = d["reorientations"]
    assert isinstance(k, int) and k >= 1
    assert len(r) == k - 1 and len(d["steps"]) == k
    assert all(isinstance(a, float) and abs(a) <= TWO_PI for a in r)


def check_fences(d: dict[str, Any]) -> None:
    fences = d["fences"]
    assert fences and d["n_fences"] == len(fences)
    assert d["belt_width"] > 0
    prev = None
    for i, f in enumerate(fences):
        assert f["side"] in ("left", "right")
        a = f["angle"]
        if f["side"] == "left":
            assert -math.pi / 2 < a < 0, f
        else:
            assert 0 < a < math.pi / 2, f
        if prev is None:
            assert f["reorientation"] is None, "the first fence meets an unknown orientation"
        else:
            want = a + math.pi / 2 if prev == "left" else a - math.pi / 2
            assert f["reorientation"] == pytest.approx(want, abs=1e-12), (i, f, prev)
        assert f["position"] is not None and math.isfinite(f["position"])
        assert f["length"] > 0 and f["tip_radius"] >= 0
        prev = f["side"]


def _reorientations_from_angles(fences: list[dict[str, Any]]) -> list[float]:
    """docs/formats.md: reorientation into fence i from the angles and sides alone."""
    return [f["angle"] + (math.pi / 2 if p["side"] == "left" else -math.pi / 2)
            for p, f in zip(fences, fences[1:], strict=False)]


TRAP_PARAMETERS = {
    "balcony": {"width"},
    "reverse-balcony": {"width"},
    "gap": {"length"},
    "canyon": {"lower", "upper"},
    "slot": {"lower", "upper", "length"},
    "polygon": {"vertices"},
}


def check_trap(d: dict[str, Any], kind: str) -> None:
    assert d["kind"] == kind
    par = d["parameters"]
    if kind == "balcony-pair":  # not in docs/formats.md: a balcony and a reverse balcony
        assert set(par) == {"balcony", "reverse_balcony"}
        assert set(par["balcony"]) == {"width"} and set(par["reverse_balcony"]) == {"width"}
    else:
        assert set(par) == TRAP_PARAMETERS[kind], par
    if "lower" in par:
        assert 0 <= par["lower"] < par["upper"]
    for key in ("width", "length"):
        if key in par:
            assert par[key] > 0
    if kind == "polygon":
        v = np.asarray(par["vertices"], float)
        assert v.ndim == 2 and v.shape[1] == 2 and len(v) >= 3
        assert abs(_signed_area(v)) > 0
    s = d["stable_orientations"]
    fed = d["fed_orientation"]
    assert any(_same_angle(fed, x) for x in s)
    assert _same_angle(d["final_orientation"], fed, d["period"])
    ori = d["orientations"]
    listed = [o["orientation"] for o in ori]  # one per stable orientation up to the period
    assert all(any(_same_angle(x, y, d["period"]) for y in listed) for x in s)
    assert all(any(_same_angle(y, x) for x in s) for y in listed)
    assert len(listed) == len(s) * d["period"] / TWO_PI
    assert all(isinstance(o["fed"], bool) for o in ori)
    fed_ones = [o["orientation"] for o in ori if o["fed"]]
    assert len(fed_ones) == 1 and _same_angle(fed_ones[0], fed)


def check_pull(d: dict[str, Any]) -> None:
    check_action_plan(d, "pulls")
    hull = np.asarray(d["part"]["hull"], float)
    sv = np.asarray(d["stable_vertices"], float)
    assert sv.ndim == 2 and sv.shape[1] == 2 and len(sv) == len(d["stable_orientations"])
    for v in sv:
        assert np.min(np.linalg.norm(hull - v, axis=1)) < 1e-9, f"{v} is not a hull vertex"
    fv = np.asarray(d["final_vertex"], float)
    assert np.min(np.linalg.norm(sv - fv, axis=1)) < 1e-9


def _unit_quaternion(q: Any) -> np.ndarray:
    q = np.asarray(q, float)
    assert q.shape == (4,) and abs(np.linalg.norm(q) - 1) < 1e-9, q
    return q


def check_polyhedral(d: dict[str, Any]) -> None:
    hv = np.asarray(d["part"]["hull_vertices"], float)
    com = np.asarray(d["part"]["center_of_mass"], float)
    faces = d["stable_faces"]
    assert faces
    for f in faces:
        n = np.asarray(f["normal"], float)
        assert n.shape == (3,) and abs(np.linalg.norm(n) - 1) < 1e-9
        h = hv @ n
        on = np.sum(h > h.max() - 1e-9 * np.ptp(h))
        assert on >= 3 and com @ n < h.max(), "normal is not an outward facet normal"
    k = d["pushes"] if "pushes" in d else d["n_fences"]
    assert len(d["actions"]) == k
    for q in d["actions"]:
        _unit_quaternion(q)
    w, x, y, z = _unit_quaternion(d["final_orientation"])
    R = Rotation.from_quat([x, y, z, w]).as_matrix()
    # the part rests on the primary plane z = 0 (pushing +z) on its final face ...
    face = faces[d["final_face"]]
    assert R @ np.asarray(face["normal"]) == pytest.approx([0, 0, -1], abs=1e-9)
    # ... and touches the secondary plane x = 0 with an edge of its projection
    px = (hv - com) @ R.T[:, 0]
    assert np.sum(px < px.min() + 1e-9 * np.ptp(px)) >= 2
    assert any(_same_angle(d["final_roll"], r, face["period"]) for r in face["stable_orientations"])


# ------------------------------------------------------------------- tests
@pytest.mark.slow
@pytest.mark.parametrize(("args", "part"), CASES)
def test_design_json_follows_conventions(
    files: dict[str, Path], args: tuple[str, ...], part: str
) -> None:
    cmd = args[0]
    d = design(files, args, part)
    polyhedral = cmd in ("jaw3d", "plates")
    check_common(d, cmd, polyhedral)
    check_part_matches_file(d["part"], files[part], polyhedral)
    if cmd in ("push", "squeeze"):
        check_action_plan(d, {"push": "pushes", "squeeze": "squeezes"}[cmd])
    elif cmd == "fences":
        check_fences(d)
    elif cmd == "pull":
        check_pull(d)
    elif cmd == "trap":
        check_trap(d, args[2])
    else:
        check_polyhedral(d)


@pytest.mark.parametrize("part", list(PLANAR))
def test_push_plan_in_an_independent_radius_model(files: dict[str, Path], part: str) -> None:
    """The stable orientations and the plan, re-run in the radius-function model above."""
    d = design(files, ("push",), part)
    model = RadiusPush(np.asarray(d["part"]["hull"]), np.asarray(d["part"]["center_of_mass"]))
    assert model.stable == pytest.approx(d["stable_orientations"], abs=1e-9)
    finals = _run_pushes(model, d["reorientations"])
    assert all(_same_angle(f, d["final_orientation"], d["period"]) for f in finals), finals


def _safe_on_track(d: dict[str, Any], sigma: float, keep: Any) -> bool:
    """Lemma 6.2 in the docs/formats.md track frame: the part in stable orientation
    ``sigma`` rests on the railing y = 0 with its contact direction along +y;
    it is safe when its centre of mass lies in the convex hull of the part of it
    that the track still supports (``keep``: a shapely region of the track)."""
    import shapely
    from shapely import affinity

    phi = math.pi / 2 - sigma  # rotates the contact direction u(sigma) onto +y
    poly = affinity.rotate(shapely.Polygon(d["part"]["vertices"]), phi, origin=(0, 0),
                           use_radians=True)
    com = affinity.rotate(shapely.Point(d["part"]["center_of_mass"]), phi, origin=(0, 0),
                          use_radians=True)
    dy = -poly.bounds[1]
    poly, com = affinity.translate(poly, 0, dy), affinity.translate(com, 0, dy)
    support = poly.intersection(keep)
    if support.is_empty:
        return False
    scale = max(poly.bounds[2] - poly.bounds[0], poly.bounds[3] - poly.bounds[1])
    return bool(support.convex_hull.distance(com) <= 1e-9 * scale)


TRACK_KEEP = {  # the track that remains under a part fully over the trap (spec Fig. 6.6)
    "balcony": lambda p, big: shapely_box(-big, -big, big, p["width"]),
    "reverse-balcony": lambda p, big: shapely_box(-big, p["width"], big, big),
    "canyon": lambda p, big: shapely_box(-big, -big, big, p["lower"]).union(
        shapely_box(-big, p["upper"], big, big)),
}


def shapely_box(x0: float, y0: float, x1: float, y1: float) -> Any:
    import shapely

    return shapely.box(x0, y0, x1, y1)


TRAP_MODEL_CASES = [c for c in UNMARKED if c.values[0][0] == "trap"
                    and c.values[0][2] in (*TRACK_KEEP, "balcony-pair")]


@pytest.mark.parametrize(("args", "part"), TRAP_MODEL_CASES)
def test_trap_fed_orientations_in_an_independent_track_model(
    files: dict[str, Path], args: tuple[str, ...], part: str
) -> None:
    """Balconies, reverse balconies and canyons run the whole length under the
    part, so the part is fed iff it is safe fully over the trap, where its
    support is smallest (supports at other placements contain it)."""
    d = design(files, args, part)
    kind, par = d["kind"], d["parameters"]
    big = 1e3 * max(np.ptp(np.asarray(d["part"]["hull"]), axis=0))
    for o in d["orientations"]:
        if kind == "balcony-pair":
            pair = (("balcony", "balcony"), ("reverse-balcony", "reverse_balcony"))
            fed = all(_safe_on_track(d, o["orientation"], TRACK_KEEP[k](par[key], big))
                      for k, key in pair)
        else:
            fed = _safe_on_track(d, o["orientation"], TRACK_KEEP[kind](par, big))
        assert fed == o["fed"], (o, kind, par)


@pytest.mark.parametrize("part", list(PLANAR))
def test_squeeze_plan_in_an_independent_width_model(files: dict[str, Path], part: str) -> None:
    """Stable squeeze orientations and the squeeze plan, re-run in the grid model above."""
    d = design(files, ("squeeze",), part)
    model = GridSqueeze(np.asarray(d["part"]["hull"]))
    tol = 2 * model.step
    s = d["stable_orientations"]
    assert len(model.stable) == len(s)
    assert all(any(_same_angle(x, y, eps=tol) for y in s) for x in model.stable)
    finals = _run_pushes(model, d["reorientations"], n=360)
    assert all(_same_angle(f, d["final_orientation"], d["period"], eps=tol) for f in finals)


@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 9), star=st.booleans())
def test_random_parts_push_and_squeeze(tmp_path_factory: pytest.TempPathFactory, seed: int,
                                       n: int, star: bool) -> None:
    """Random convex and star-shaped parts: the push and squeeze --json follow
    docs/formats.md and their plans orient the part in the independent models."""
    rng = np.random.default_rng(seed)
    part = random_star(rng, n + 2) if star else random_convex(rng, n)
    f = part_file(tmp_path_factory.mktemp("random"), part)
    for cmd, count in (("push", "pushes"), ("squeeze", "squeezes")):
        code, out, err, exc = _run((cmd,), str(f))
        assert code == 0 and exc == "" and err == "", (code, err, exc)
        d = json.loads(out)
        check_common(d, cmd, polyhedral=False)
        check_action_plan(d, count)
        hull = np.asarray(d["part"]["hull"])
        if cmd == "push":
            model: Any = RadiusPush(hull, np.asarray(d["part"]["center_of_mass"]))
            tol = 1e-7
        else:
            model = GridSqueeze(hull)
            tol = 2 * model.step
        finals = _run_pushes(model, d["reorientations"], n=200)
        assert all(_same_angle(x, d["final_orientation"], d["period"], eps=tol) for x in finals)


FRICTIONLESS_FENCES = [c for c in CASES if c.values[0] in (("fences",), ("fences", "--alternate"),
                                                        ("fences", "--angles=-45,45"))]


@pytest.mark.parametrize(("args", "part"), FRICTIONLESS_FENCES)
def test_frictionless_fences_in_an_independent_radius_model(
    files: dict[str, Path], args: tuple[str, ...], part: str
) -> None:
    """Frictionless fences are pushes (spec 3.1); the reorientations come from the
    printed angles and sides by the docs/formats.md rule, not from the JSON's own field."""
    d = design(files, args, part)
    model = RadiusPush(np.asarray(d["part"]["hull"]), np.asarray(d["part"]["center_of_mass"]))
    assert model.stable == pytest.approx(d["stable_orientations"], abs=1e-9)
    finals = _run_pushes(model, _reorientations_from_angles(d["fences"]))
    assert all(_same_angle(f, d["final_orientation"], d["period"]) for f in finals), finals
    if "--angles=-45,45" in args:
        assert {round(f["angle"], 12) for f in d["fences"]} <= {round(-math.pi / 4, 12),
                                                                round(math.pi / 4, 12)}
    if "--alternate" in args:
        sides = [f["side"] for f in d["fences"]]
        plain = design(files, ("fences",), part)
        same = sum(a == b for a, b in zip(sides, sides[1:], strict=False))
        plain_sides = [f["side"] for f in plain["fences"]]
        assert same <= sum(a == b for a, b in zip(plain_sides, plain_sides[1:], strict=False))


@pytest.mark.slow
@pytest.mark.parametrize(("args", "part"), UNMARKED)
def test_simulate_reverifies_saved_design(
    files: dict[str, Path], tmp_path: Path, args: tuple[str, ...], part: str
) -> None:
    d = design(files, args, part)
    f = tmp_path / "design.json"
    f.write_text(json.dumps(d))
    res = runner.invoke(app, ["simulate", "--json", "--trials", "100", str(f)])
    assert res.exit_code == 0, (res.exit_code, res.stderr)
    rep = json.loads(res.stdout)
    assert rep["schema"] == "partfeeder/simulation@1"
    assert rep["design_schema"] == d["schema"]
    assert rep["verified"] is True and rep["success_rate"] == 1.0
    check_radians(rep)


@pytest.mark.parametrize(("args", "part", "message"), INFEASIBLE)
def test_infeasible_request_is_one_line_exit_2(
    files: dict[str, Path], args: tuple[str, ...], part: str, message: str
) -> None:
    assert message in one_line_error([*args, "--json", str(files[part])])


# -------------------------------------------------------------- bad input
PLANAR_BAD = {
    "missing": None,
    "empty": "",
    "bad-json": '{"name": "x", "vertices": [[0, 0], [1, 0], ',
    "nan-vertex": '{"name": "x", "vertices": [[0, 0], [1, 0], [NaN, 1]]}',
    "self-intersecting": '{"name": "x", "vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}',
    "zero-area": '{"name": "x", "vertices": [[0, 0], [1, 0], [2, 0]]}',
    "com-outside": '{"name": "x", "vertices": [[0, 0], [1, 0], [1, 1], [0, 1]], '
                   '"center_of_mass": [5, 5]}',
    "huge-coordinate": '{"name": "x", "vertices": [[0, 0], [4e160, 0], [1e160, 2e160]]}',
}
PLANAR_MESSAGES = {
    "missing": "no such file", "empty": "is an empty file", "bad-json": "not valid JSON",
    "nan-vertex": "NaN", "self-intersecting": "self-intersecting", "zero-area": "zero area",
    "com-outside": "not inside", "huge-coordinate": "too large",
}
TET = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
MESH_BAD = {
    "missing": None,
    "bad-json": '{"name": "x", "vertices": [[0, 0, 0], ',
    "nan-vertex": json.dumps({"vertices": TET[:3] + [[0, 0, 1e999]]}).replace("Infinity", "NaN"),
    "open-mesh": json.dumps({"vertices": TET, "faces": [[0, 2, 1], [0, 1, 3], [0, 3, 2]]}),
    "open-stl": "open-stl",
    "zero-volume": json.dumps({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]}),
    "com-outside": json.dumps({"vertices": TET, "center_of_mass": [5, 5, 5]}),
    "planar-file": PLANAR_BAD["com-outside"],
    "huge-coordinate": json.dumps({"vertices": [[c * 1e80 for c in p] for p in TET]}),
}
MESH_MESSAGES = {
    "missing": "no such file", "bad-json": "not valid JSON", "nan-vertex": "NaN",
    "open-mesh": "not watertight", "open-stl": "not watertight", "zero-volume": "degenerate",
    "com-outside": "not strictly inside", "planar-file": "is a planar part",
    "huge-coordinate": "too large",
}
PLANAR_COMMANDS = [("push",), ("squeeze",), ("squeeze", "--grasp", "push-grasp"), ("fences",),
                   ("fences", "--friction", "0.3"), ("pull",), *(("trap", "--kind", k)
                                                               for k in TRAP_KINDS)]
MESH_COMMANDS = [("jaw3d",), ("plates",)]


def _bad_file(d: Path, name: str, text: str | None, ext: str = ".json") -> Path:
    f = d / f"bad-{name}{ext}"
    if text == "open-stl":
        import trimesh

        box = trimesh.creation.box()
        box.faces = box.faces[:-2]
        f = d / f"bad-{name}.stl"
        box.export(f)
    elif text is not None:
        f.write_text(text)
    return f


@pytest.mark.parametrize("bad", list(PLANAR_BAD))
@pytest.mark.parametrize("args", PLANAR_COMMANDS, ids=" ".join)
def test_planar_commands_refuse_bad_parts(tmp_path: Path, args: tuple[str, ...], bad: str) -> None:
    f = _bad_file(tmp_path, bad, PLANAR_BAD[bad])
    assert PLANAR_MESSAGES[bad] in one_line_error([*args, "--json", str(f)])


@pytest.mark.parametrize("bad", list(MESH_BAD))
@pytest.mark.parametrize("args", MESH_COMMANDS, ids=" ".join)
def test_mesh_commands_refuse_bad_meshes(tmp_path: Path, args: tuple[str, ...], bad: str) -> None:
    f = _bad_file(tmp_path, bad, MESH_BAD[bad])
    assert MESH_MESSAGES[bad] in one_line_error([*args, "--json", str(f)])


DESIGN_COMMANDS = [("simulate",), ("simulate", "--json"), ("validate", "--trials", "5")]


def _tampered(files: dict[str, Path], how: str) -> str | None:
    push = design(files, ("push",), "bracket")
    if how == "missing":
        return None
    if how == "bad-json":
        return json.dumps(push)[:-20]
    if how == "part-file":
        return PLANAR_BAD["com-outside"]
    if how == "unknown-schema":
        return json.dumps({**push, "schema": "partfeeder/push-plan@99"})
    part = dict(push["part"])
    if how == "nan-vertex":
        part["vertices"] = [[0, 0], [1, float("nan")], [0, 1]]
    elif how == "self-intersecting":
        part["vertices"] = [[0, 0], [1, 1], [1, 0], [0, 1]]
    elif how == "com-outside":
        part["center_of_mass"] = [1e6, 1e6]
    elif how == "bad-field":
        return json.dumps({**push, "reorientations": "quarter turn"})
    return json.dumps({**push, "part": part})


DESIGN_BAD = {
    "missing": "no such file", "bad-json": "not valid JSON", "part-file": "is a planar part",
    "unknown-schema": "unknown design schema", "nan-vertex": "NaN",
    "self-intersecting": "self-intersecting", "com-outside": "not inside",
    "bad-field": "reorientations",
}


@pytest.mark.parametrize("bad", list(DESIGN_BAD))
@pytest.mark.parametrize("args", DESIGN_COMMANDS, ids=" ".join)
def test_design_commands_refuse_bad_designs(
    files: dict[str, Path], tmp_path: Path, args: tuple[str, ...], bad: str
) -> None:
    f = _bad_file(tmp_path, bad, _tampered(files, bad))
    line = one_line_error([*args, str(f)])
    if bad != "bad-field":
        assert DESIGN_BAD[bad] in line


@pytest.mark.parametrize(("name", "text", "message"), [
    ("missing", None, "no such file"),
    ("bad-json", '{"kind": "balcony", ', "cannot read trap file"),
    ("not-object", "[1, 2]", "must hold a JSON object"),
])
def test_trap_analyse_refuses_bad_trap_files(
    files: dict[str, Path], tmp_path: Path, name: str, text: str | None, message: str
) -> None:
    f = _bad_file(tmp_path, name, text)
    line = one_line_error(["trap", "--analyse", str(f), "--json", str(files["bracket"])])
    assert message in line


@pytest.mark.parametrize(
    ("args", "part"), [c for c in UNMARKED if c.values[1] in ("bracket", "wedge")]
)
def test_simulate_refuses_design_with_com_outside(
    files: dict[str, Path], tmp_path: Path, args: tuple[str, ...], part: str
) -> None:
    """Every schema's re-simulation validates the part it reads back."""
    d = design(files, args, part)
    part_d = dict(d["part"])
    part_d["center_of_mass"] = [1e6] * len(part_d["center_of_mass"])
    f = tmp_path / "design.json"
    f.write_text(json.dumps({**d, "part": part_d}))
    assert "inside" in one_line_error(["simulate", str(f)])


@pytest.mark.parametrize(("args", "bad"), [
    (("simulate", "--trials", "-3"), "at least 1"),
    (("simulate", "--trials", "0"), "at least 1"),
])
def test_simulate_refuses_bad_trials(files: dict[str, Path], tmp_path: Path,
                                     args: tuple[str, ...], bad: str) -> None:
    f = tmp_path / "design.json"
    f.write_text(json.dumps(design(files, ("push",), "bracket")))
    assert bad in one_line_error([*args, str(f)])


# ---------------------------------------------------- the real entry point
def _entry_point(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    """``partfeeder ARGS`` in a fresh interpreter running this test's source tree."""
    env = dict(os.environ, PYTHONPATH=str(Path(partfeeder.__file__).parents[1]))
    return subprocess.run([sys.executable, "-m", "partfeeder.cli.main", *args], cwd=cwd,
                          env=env, capture_output=True, text=True, timeout=60, check=False)


@pytest.mark.slow  # one fresh interpreter per command
@pytest.mark.parametrize("args", [*PLANAR_COMMANDS[:1], ("fences",), ("pull",),
                                  ("trap", "--kind", "gap"), *MESH_COMMANDS, ("simulate",),
                                  ("validate",)], ids=" ".join)
def test_entry_point_one_line_errors(tmp_path: Path, args: tuple[str, ...]) -> None:
    p = _entry_point([*args, "--json", "no-such-file.json"], tmp_path)
    assert p.returncode == 2 and p.stdout == "", (p.returncode, p.stdout, p.stderr)
    assert p.stderr.count("\n") == 1 and p.stderr.startswith("partfeeder: ")
    assert "Traceback" not in p.stderr


def test_entry_point_prints_exactly_one_json_object(files: dict[str, Path]) -> None:
    p = _entry_point(["push", "--json", str(files["bracket"])], files["dir"])
    assert p.returncode == 0 and p.stderr == "", p.stderr
    d = json.loads(p.stdout)
    assert d == design(files, ("push",), "bracket")


# ------------------------------------------- the checker itself can fail
def _mutations() -> list[Any]:
    def deg(d: dict[str, Any]) -> None:
        d["stable_orientations"] = [math.degrees(x) for x in d["stable_orientations"]]

    def cw(d: dict[str, Any]) -> None:
        d["part"]["hull"] = d["part"]["hull"][::-1]

    def period(d: dict[str, Any]) -> None:
        d["period"] = 2.0

    def final(d: dict[str, Any]) -> None:
        d["final_orientation"] = (d["final_orientation"] + 0.1) % TWO_PI

    def unsorted(d: dict[str, Any]) -> None:
        d["stable_orientations"] = d["stable_orientations"][::-1]

    def extra(d: dict[str, Any]) -> None:
        d["reorientations"] = [*d["reorientations"], 0.5]

    def schema(d: dict[str, Any]) -> None:
        d["schema"] = "push-plan"

    return [pytest.param(m, id=m.__name__)
            for m in (deg, cw, period, final, unsorted, extra, schema)]


@pytest.mark.parametrize("mutate", _mutations())
def test_checker_rejects_mutated_push_plan(files: dict[str, Path], mutate: Any) -> None:
    d = json.loads(json.dumps(design(files, ("push",), "bracket")))
    mutate(d)
    with pytest.raises(AssertionError):
        check_common(d, "push", polyhedral=False)
        check_action_plan(d, "pushes")


def test_independent_model_catches_a_wrong_sign(files: dict[str, Path]) -> None:
    """Negated push or squeeze reorientations, or the opposite fence rule
    (angle -+ pi/2), do not orient the bracket in the independent models: the
    cross-checks have teeth."""
    push = design(files, ("push",), "bracket")
    model = RadiusPush(np.asarray(push["part"]["hull"]), np.asarray(push["part"]["center_of_mass"]))
    assert len(_run_pushes(model, push["reorientations"])) == 1
    assert len(_run_pushes(model, [-a for a in push["reorientations"]])) > 1
    fences = design(files, ("fences",), "bracket")["fences"]
    wrong = [f["angle"] - (math.pi / 2 if p["side"] == "left" else -math.pi / 2)
             for p, f in zip(fences, fences[1:], strict=False)]
    assert len(_run_pushes(model, _reorientations_from_angles(fences))) == 1
    assert len(_run_pushes(model, wrong)) > 1
    sq = design(files, ("squeeze",), "bracket")
    grid = GridSqueeze(np.asarray(sq["part"]["hull"]))
    ends = {round(f % sq["period"], 3) for f in _run_pushes(grid, sq["reorientations"], 360)}
    assert len(ends) == 1
    ends = {round(f % sq["period"], 3)
            for f in _run_pushes(grid, [-a for a in sq["reorientations"]], 360)}
    assert len(ends) > 1
