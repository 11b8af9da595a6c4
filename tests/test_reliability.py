"""Reliability: never a silently different part, never a false "no design",
every bad input one line (docs/reliability.md).

One regression test per failure class (A: a real vertex dropped as a closing
vertex; B: neighbouring vertices removed in one pass; K: small parts far from
the origin; C/D: near-symmetric parts and the margin guarantee; F: belt
layout of tightly curved tips; G: the meta-stable band), judged in exact
rational arithmetic on the input polygon
(:mod:`partfeeder.simulation.exact`), then the command-line refusals, then a
seeded hypothesis suite over the fuzz families.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from partfeeder.errors import InvalidDesign, InvalidInput, InvalidPart, PartfeederError
from partfeeder.feeders.fences.design import design_and_verify, design_fences, verify_design
from partfeeder.feeders.gripper import plan_squeeze, verify
from partfeeder.feeders.jaw import plan_push
from partfeeder.geometry import Part
from partfeeder.geometry.fuzz import FAMILIES, fuzz_part
from partfeeder.io.parts import part_from_json
from partfeeder.io.schemas import validate_design, validate_trap_file
from partfeeder.mechanics.push import edge_classes, push_function
from partfeeder.simulation.exact import ExactPart
from partfeeder.simulation.push import simulate_push, simulate_push_plan
from partfeeder.tolerance import DEFAULT_TOLERANCE as TOL
from tests.helpers import one_line_error

TWO_PI = 2 * math.pi


def exact_ok(data: dict, pp=None) -> bool:  # type: ignore[no-untyped-def]
    """The push plan of ``data`` (planned here unless given) orients the
    exact input polygon, also with every action moved by 0.99 margins."""
    part = part_from_json(data)
    pp = pp or plan_push(part)
    ex = ExactPart.of(data["vertices"], data.get("center_of_mass"))
    shifts = (0.0, 0.99 * TOL.margin, -0.99 * TOL.margin) if pp.plan.length > 1 else (0.0,)
    return all(ex.judge_plan(pp.reorientations, pp.period, pp.final_orientation, s).ok
               for s in shifts)


def same_part(data: dict, part: Part) -> bool:
    """Every part vertex is an input vertex and every input vertex lies
    within the length tolerance of the part's boundary."""
    vin = np.asarray(data["vertices"], dtype=np.float64)
    inputs = {tuple(p) for p in vin.tolist()}
    if any(tuple(p) not in inputs for p in np.asarray(part.vertices).tolist()):
        return False
    import shapely

    eps = TOL.length * float(np.max(np.ptp(vin, axis=0)))
    ref = vin.mean(axis=0)
    w = np.asarray(part.vertices) - ref
    segs = shapely.linestrings(np.stack([w, np.roll(w, -1, axis=0)], axis=1))
    _, dist = shapely.STRtree(segs).query_nearest(shapely.points(vin - ref),
                                                  return_distance=True, all_matches=False)
    return bool(np.max(dist) <= eps * (1 + 1e-6))


# ------------------------------------------------------------------ class A
def test_a_square_far_from_the_origin_stays_a_square() -> None:
    data = {"vertices": [[1e6, 1e6], [1000001, 1e6], [1000001, 1000001], [1e6, 1000001]]}
    part = part_from_json(data)
    assert part.n == 4 and same_part(data, part)
    pp = plan_push(part)
    assert pp.plan.length == 1 and pp.plan.system.symmetry == 4
    assert exact_ok(data, pp)


def test_a_closing_vertex_only_when_it_repeats_the_first() -> None:
    sq = [[0, 0], [1, 0], [1, 1], [0, 1]]
    assert Part.from_vertices(sq + [[0, 0]]).n == 4
    assert Part.from_vertices(sq + [[1e-12, 0]]).n == 4       # within the tolerance: a repeat
    assert Part.from_vertices(sq + [[-1e-3, -1e-3]]).n == 5   # a real vertex


# ------------------------------------------------------------------ class B
def test_b_split_corner_keeps_the_square() -> None:
    data = {"vertices": [[0, 0], [1, 0], [1.0000000004242642, 0.9999999995757359],
                         [0.9999999995757359, 1.0000000004242642], [0, 1]]}
    part = part_from_json(data)
    assert part.n == 4 and abs(part.area - 1.0) < 1e-8 and same_part(data, part)
    assert exact_ok(data)


def test_b_runs_of_nearly_collinear_vertices_never_drift() -> None:
    rng = np.random.default_rng(3)
    x = np.linspace(0, 1, 2001)
    for noise, most in ((0.4e-9, 4), (0.9e-9, 2004), (1e-6, 2004)):
        bottom = np.c_[x, noise * rng.uniform(-1, 1, len(x))]
        data = {"vertices": np.r_[bottom, [[1, 1], [0, 1]]].tolist()}
        part = part_from_json(data)
        # never farther than the tolerance from any input vertex, whatever is removed
        assert part.n <= most and same_part(data, part)


@pytest.mark.slow
def test_b_a_fine_ellipse_is_a_valid_part() -> None:
    t = np.linspace(0, TWO_PI, 100_000, endpoint=False)
    data = {"vertices": np.c_[2 * np.cos(t), np.sin(t)].tolist()}
    part = part_from_json(data)
    assert abs(part.area - 2 * math.pi) < 1e-6 and same_part(data, part)


# ------------------------------------------------------------------ class K
def test_k_small_octagon_far_from_the_origin() -> None:
    a = np.arange(8) * math.pi / 4
    data = {"vertices": (np.c_[0.01 * np.cos(a), 0.01 * np.sin(a)] + 1e6).tolist()}
    part = part_from_json(data)
    assert part.n == 8 and same_part(data, part)
    assert part.area == pytest.approx(2 * math.sqrt(2) * 1e-4, rel=1e-6)
    assert exact_ok(data)


def test_k_tiny_and_subnormal_parts_are_refused_in_one_line() -> None:
    for v in ([[0, 0], [1e-300, 0], [0, 1e-300]], [[0, 0], [5e-324, 0], [0, 5e-324]]):
        with pytest.raises(InvalidPart, match="rescale"):
            Part.from_vertices(v)


# ---------------------------------------------------------------- class C, D
@pytest.mark.parametrize("eps", [1e-9, 1e-8, 3e-8, 1e-7, 3e-7, 1e-6])
def test_c_nearly_symmetric_square_is_planned_or_symmetric(eps: float) -> None:
    data = {"vertices": [[0, 0], [1, 0], [1, 1], [eps, 1]]}
    part = part_from_json(data)
    pp = plan_push(part)                      # never "no push plan exists"
    assert exact_ok(data, pp)
    if pp.plan.length > 1:
        assert pp.plan.min_margin >= TOL.margin
    d = design_fences(part)                   # push and fences agree: both exist
    assert verify_design(d, n_random=50).verified
    gp = plan_squeeze(part)
    assert verify(gp, n_random=50).verified


@pytest.mark.parametrize("seed", [19, 3, 28, 118, 128])
def test_d_margins_never_below_the_guarantee(seed: int) -> None:
    data = fuzz_part("regular", seed)
    part = part_from_json(data)
    pp = plan_push(part)
    assert pp.plan.length == 1 or pp.plan.min_margin >= TOL.margin
    assert exact_ok(data, pp)
    d = design_fences(part)
    assert d.plan.length == 1 or d.plan.min_margin >= TOL.margin


# ------------------------------------------------------------------ class F
def test_f_belt_layout_of_a_tightly_curved_tip() -> None:
    part = part_from_json({"vertices": [[0, 1], [5, 2], [6, 3], [3, 5], [0, 3]],
                           "center_of_mass": [2.9997233273886925, 4.998221390355881]})
    design, sim, data = design_and_verify(part, n_random=50)
    assert sim.verified and data["verified"] is True


# ------------------------------------------------------------------ class G
@pytest.mark.parametrize("along", [0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9, -1e-9])
def test_g_meta_stable_band_planner_and_simulator_agree(along: float) -> None:
    """The centre of mass nearly on the normal through a vertex: the push
    function, the simulator and the exact model classify the edge alike."""
    # the normal through the obtuse corner (4, 0) runs inside the part: the
    # centre of mass on it projects onto the bottom edge at t = 1 + along
    data = {"vertices": [[0.0, 0.0], [4.0, 0.0], [5.0, 3.0], [0.0, 2.0]],
            "center_of_mass": [4.0 + 4.0 * along, 1.0]}
    part = part_from_json(data)
    f = push_function(part)
    cls = edge_classes(part)
    ex = ExactPart.of(data["vertices"], data["center_of_mass"])
    assert sorted(np.flatnonzero(cls == 0).tolist()) == ex.stable_edges()
    for s in f.stable:
        assert abs(math.remainder(simulate_push(part, float(s)) - float(s), TWO_PI)) < 1e-12
    pp = plan_push(part)
    sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                             unstable=f.unstable, n_random=200)
    assert sim.verified and exact_ok(data, pp)


@pytest.mark.parametrize("seed", range(12))
def test_g_centre_of_mass_in_the_band_verifies_exactly(seed: int) -> None:
    data = fuzz_part("com_edge", seed)
    part = part_from_json(data)
    pp = plan_push(part)
    sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                             unstable=pp.function.unstable, n_random=100)
    assert sim.verified and exact_ok(data, pp)


# ---------------------------------------------------------------- schemas
def _push_design() -> dict:
    from partfeeder.feeders.jaw import MODEL, push_plan_json

    part = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]], name="r")
    return push_plan_json(plan_push(part), True, MODEL)


@pytest.mark.parametrize("field,value", [
    ("period", -1.0), ("period", 0.0), ("period", float("nan")), ("period", 1e308),
    ("period", 1.0), ("final_orientation", float("inf")), ("reorientations", [float("nan")]),
    ("reorientations", [1.0] * 100_000), ("verified", "yes"), ("part", {"vertices": "all"}),
])
def test_design_fields_are_validated_before_use(field: str, value: object) -> None:
    d = _push_design()
    validate_design(d)
    d[field] = value
    with pytest.raises(InvalidDesign, match=field.split("_")[0]):
        validate_design(d)


@pytest.mark.parametrize("trap,what", [
    ({"kind": "gap", "parameters": {"length": -2.0}}, "length"),
    ({"kind": "canyon", "parameters": {"lower": 3.0, "upper": 2.0}}, "below"),
    ({"vertices": [[0, 0], [1, 0], [0, 1]]}, "part file"),
    ({"kind": "balcony", "parameters": {"width": float("nan")}}, "width"),
])
def test_trap_files_are_validated_before_use(trap: dict, what: str) -> None:
    with pytest.raises(InvalidDesign, match=what):
        validate_trap_file(trap)


# -------------------------------------------------------------------- CLI
@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("reliability")
    out: dict[str, Path] = {}

    def put(name: str, text: str) -> None:
        out[name] = d / name
        out[name].write_text(text)

    put("tri.json", json.dumps({"vertices": [[0, 0], [4, 0], [1, 2]]}))
    put("tiny.json", json.dumps({"vertices": [[0, 0], [1e-300, 0], [0, 1e-300]]}))
    put("deep.json", "[" * 100_000 + "]" * 100_000)
    put("faces.json", json.dumps({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                                  "faces": "all"}))
    put("rect.svg", '<svg xmlns="http://www.w3.org/2000/svg"><rect x="0" y="0" width="-10" '
                    'height="5"/></svg>')
    put("circle.svg", '<svg xmlns="http://www.w3.org/2000/svg"><circle cx="0" cy="0" r="10"/>'
                      '</svg>')
    t = np.linspace(0, TWO_PI, 1_000_000, endpoint=False)
    r = np.where(np.arange(len(t)) % 2 == 0, 1.0, 0.5)
    put("star.json", json.dumps({"vertices": np.round(np.c_[r * np.cos(t), r * np.sin(t)],
                                                      9).tolist()}))
    put("gap.json", json.dumps({"kind": "gap", "parameters": {"length": -3.0}}))
    put("canyon.json", json.dumps({"kind": "canyon", "parameters": {"lower": 5, "upper": 2}}))
    d2 = _push_design()
    put("push.json", json.dumps(d2))
    for name, field, value in [("nan-reo.json", "reorientations", [float("nan")]),
                               ("neg-period.json", "period", -1.0),
                               ("long.json", "reorientations", [0.5] * 100_000)]:
        bad = dict(d2)
        bad[field] = value
        put(name, json.dumps(bad))
    return out


@pytest.mark.slow
def test_cli_refusals_are_one_line(files: dict[str, Path]) -> None:
    tri, push = str(files["tri.json"]), str(files["push.json"])
    cases = [
        (["push", str(files["tiny.json"])], "rescale"),
        (["push", str(files["deep.json"])], "nested"),
        (["jaw3d", str(files["faces.json"])], "faces"),
        (["push", str(files["rect.svg"])], "width"),
        (["push", str(files["circle.svg"]), "--chord-tolerance", "1e-300"], "chord"),
        (["push", str(files["star.json"])], "limit"),
        (["push", tri, "--robust-extra", "1000000"], "robust"),
        (["simulate", push, "--seed", "-1"], "seed"),
        (["simulate", push, "--trials", str(10**20)], "trials"),
        (["validate", push, "--tolerance", "com=1e308", "--trials", "10"], "diameter"),
        (["fences", tri, "--belt-width", "1e300"], "belt"),
        (["simulate", str(files["nan-reo.json"])], "reorientations"),
        (["simulate", str(files["neg-period.json"])], "period"),
        (["simulate", str(files["long.json"])], "reorientations"),
        (["trap", tri, "--analyse", str(files["gap.json"])], "length"),
        (["trap", tri, "--analyse", str(files["canyon.json"])], "below"),
        (["trap", tri, "--analyse", tri], "part file"),
    ]
    for args, what in cases:
        line = one_line_error(args)
        assert what in line, (args, line)


# ----------------------------------------------------------- property suite
@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(family=st.sampled_from(sorted(FAMILIES)), seed=st.integers(0, 10**6))
def test_fuzz_families_are_read_exactly_and_planned(family: str, seed: int) -> None:
    """Every fuzz part is refused in one line or read as exactly the input
    (within the length tolerance) and gets a push plan that orients the exact
    input polygon with the documented margin."""
    data = fuzz_part(family, seed)
    try:
        part = part_from_json(data)
    except (InvalidPart, InvalidInput):
        return
    assert same_part(data, part)
    try:
        pp = plan_push(part)
    except PartfeederError as exc:  # pragma: no cover - a failure to report
        raise AssertionError(f"{family}-{seed}: {exc}") from exc
    assert pp.plan.length == 1 or pp.plan.min_margin >= TOL.margin
    assert exact_ok(data, pp), f"{family}-{seed}"
