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


# ------------------------------------------- the default centre of mass
@pytest.mark.parametrize("family,seed", [("offset", 60), ("offset", 65), ("offset", 73),
                                         ("collinear", 207), ("split", 89)])
def test_default_centre_of_mass_is_the_input_centroid(family: str, seed: int) -> None:
    """The default centre of mass is the exact centroid of the INPUT polygon
    (not of the cleaned one, which removing nearly collinear vertices moves),
    carried exactly and printed as its correctly rounded float; these parts
    (offset by up to 1e8 sizes, collinear runs) once got the cleaned
    polygon's centroid, farther than the tolerance from the input's."""
    from fractions import Fraction

    from partfeeder.simulation.exact import exact_centroid

    data = fuzz_part(family, seed)
    part = part_from_json(data)
    ce = exact_centroid([(Fraction(x), Fraction(y)) for x, y in data["vertices"]])
    assert part.exact_center_of_mass == ce
    assert part.center_of_mass.tolist() == [float(ce[0]), float(ce[1])]
    assert exact_ok(data)


def test_cleaning_never_moves_the_default_centre_of_mass() -> None:
    # a vertex 4e-10 of the size off the bottom edge: cleaning removes it,
    # the centre of mass stays the input polygon's
    from fractions import Fraction

    from partfeeder.geometry.part import exact_centroid

    v = [[0.0, 0.0], [0.25, -4e-10], [1.0, 0.0], [1.0, 1.0], [0.0, 2.0]]
    part = Part.from_vertices(v)
    assert part.n == 4
    ce = exact_centroid(np.array(v))
    assert part.exact_center_of_mass == ce != exact_centroid(np.asarray(part.vertices))
    assert isinstance(ce[0], Fraction)


# ------------------------------------- near-symmetric: planned or up to symmetry
@pytest.mark.parametrize("family,seed", [("regular", 81), ("regular", 179), ("regular", 209),
                                         ("regular", 282), ("split", 48), ("split", 445)])
def test_near_symmetric_parts_are_planned_or_oriented_up_to_symmetry(family: str,
                                                                     seed: int) -> None:
    """A near-square broken by 6e-7 rad, a square chamfered by 3e-8 of its
    size, a side split into two nearly collinear edges: differences no margin
    resolves.  Push, squeeze and fences all plan them (up to the symmetry
    found within tol.near_symmetry), verify, and the exact judge agrees."""
    data = fuzz_part(family, seed)
    part = part_from_json(data)
    pp = plan_push(part)
    assert pp.plan.length == 1 or pp.plan.min_margin >= TOL.margin
    sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                             unstable=pp.function.unstable, n_random=100)
    assert sim.verified and exact_ok(data, pp)
    gp = plan_squeeze(part)
    assert verify(gp, n_random=100).verified
    d = design_fences(part)
    assert verify_design(d, n_random=100).verified
    assert d.plan.length == 1 or d.plan.min_margin >= TOL.margin


def test_without_narrow_steps_removes_a_chamfer_and_a_split_side() -> None:
    from partfeeder.mechanics.steps import StepFunction

    q = math.pi / 2
    # a square's four steps and a chamfer step 3e-8 wide at the corner 7*pi/4
    c = 7 * q / 2
    f = StepFunction.from_steps([0, q, 2 * q, 3 * q, c],
                                [-q / 2 + 1.5e-8, q / 2, 3 * q / 2, 5 * q / 2, c - 1.5e-8])
    g, w = f.without_narrow_steps(TOL.near_symmetry)
    assert g.n_stable == 4 and g.symmetry_order() == 4 and w == pytest.approx(3e-8, rel=1e-3)
    # a side split in two: two stable orientations 2e-8 apart, a boundary between
    f = StepFunction.from_steps([0, q, 2 * q, 3 * q, 3 * q + 2e-8],
                                [-q / 2, q / 2, 3 * q / 2, 5 * q / 2, 3 * q + 1e-8])
    g, w = f.without_narrow_steps(TOL.near_symmetry)
    assert g.n_stable == 4 and g.symmetry_order() == 4 and w == pytest.approx(2e-8, rel=1e-3)
    assert f.without_narrow_steps(1e-9) == (f, 0.0)


# ------------------------------------------------- squeeze: nearly parallel edges
@pytest.mark.parametrize("family,seed", [("regular", 104), ("regular", 118), ("regular", 189),
                                         ("regular", 266), ("regular", 291),
                                         ("collinear", 29)])
def test_squeeze_function_stops_where_the_simulator_stops(family: str, seed: int) -> None:
    """Nearly parallel edges 1e-9 to 1e-8 apart: the planner's squeeze
    function once lost or split stable orientations that the simulator has
    (so a noisy octagon had no squeeze plan, and a noisy decagon's plan
    failed its own check).  Every stable orientation is a fixed point of the
    simulator and every simulated squeeze ends on one."""
    from partfeeder.mechanics.squeeze import squeeze_function
    from partfeeder.simulation.squeeze import simulate_squeeze

    part = part_from_json(fuzz_part(family, seed))
    S = squeeze_function(part)
    st = np.asarray(S.stable)
    for x in st:
        assert abs(math.remainder(simulate_squeeze(part, float(x)) - x, math.pi)) < 1e-6
    for phi in np.linspace(0, TWO_PI, 997):
        y = simulate_squeeze(part, float(phi))
        assert np.min(np.abs(np.remainder(y - st + math.pi / 2, math.pi) - math.pi / 2)) < 1e-6


@pytest.mark.parametrize("seed", [104, 118, 119, 128, 189, 266])
def test_squeeze_of_a_noisy_regular_polygon_is_oriented_up_to_symmetry(seed: int) -> None:
    """Its squeeze states differ from periodic by less than any margin
    resolves: one squeeze, oriented up to the polygon's symmetry (it was
    "no squeeze plan exists")."""
    data = fuzz_part("regular", seed)
    part = part_from_json(data)
    n = len(data["vertices"])
    gp = plan_squeeze(part)
    assert gp.plan.length == 1 and gp.plan.system.symmetry == (n // 2 if n % 2 == 0 else n)
    assert verify(gp, n_random=100).verified


@pytest.mark.parametrize("seed,states", [(539, 1), (748, 2), (1855, 2), (1906, 2)])
def test_squeeze_of_a_hair_chamfered_square(seed: int, states: int) -> None:
    """A square (or right triangle) with a corner chamfered by about 2e-9 of
    its size: the chamfer's breakpoint, flat to within tol.angle on both
    sides, is one maximum (it was taken for a minimum and a real one was
    dropped: "no strict local minimum", or a plan that failed its own
    check)."""
    from partfeeder.mechanics.squeeze import squeeze_function

    part = part_from_json(fuzz_part("split", seed))
    assert squeeze_function(part).n_stable == states
    assert verify(plan_squeeze(part), n_random=100).verified


def test_quotient_keeps_an_exactly_decided_stable_orientation() -> None:
    """A split corner gives a stable orientation with a half-step 1e-13
    wide; the quotient by the 2-fold symmetry merged it away and a one-push
    "plan" was returned."""
    from partfeeder.feeders.jaw import quotient

    data = fuzz_part("split", 1159)
    part = part_from_json(data)
    f = push_function(part)
    fq, q = quotient(f)
    assert q == 2 and fq.n_stable == f.n_stable // 2
    pp = plan_push(part)
    assert pp.plan.length > 1 and exact_ok(data, pp)
    sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                             unstable=f.unstable, n_random=100)
    assert sim.verified


# ------------------------------------ one predicate: vectorised push simulator
@pytest.mark.parametrize("family,seed", [("com_edge", 96), ("com_edge", 148),
                                         ("com_edge", 23), ("offset", 457)])
def test_vectorised_push_simulator_uses_the_exact_predicate(family: str, seed: int) -> None:
    """The centre of mass within 1e-9 of a vertex's normal: the vectorised
    simulator (plans, fences) classified edges with its own tol.angle band
    and sent the plan elsewhere than the planner and the exact model."""
    from partfeeder.simulation.push import PushSimulator

    data = fuzz_part(family, seed)
    part = part_from_json(data)
    phis = np.linspace(0, TWO_PI, 3001)
    a = PushSimulator(part)(phis)
    b = np.array([simulate_push(part, float(x)) for x in phis])
    assert np.all(np.abs(np.remainder(a - b + math.pi, TWO_PI) - math.pi) < 1e-12)
    pp = plan_push(part)
    sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                             unstable=pp.function.unstable, n_random=100)
    assert sim.verified and exact_ok(data, pp)
    d = design_fences(part)
    assert verify_design(d, n_random=100).verified


# ------------------------------------------------------ class G in 3D
HULL = [[0, 0, 0], [3, 0, 0], [0, 2, 0], [0, 0, 1], [1, 1, 1.5]]


def test_g3d_a_start_near_a_saddle_tips_on() -> None:
    """A random start of the jaw simulator comes within 1.5e-6 of the saddle
    over hull edge (1, 4): inside the coplanar band (3e-6), which the
    simulator took for an equilibrium, so the project's own check rejected
    its own jaw plan and plate design.  An edge or vertex is an equilibrium
    only within the length tolerance; the part tips on and lands on a face."""
    from partfeeder.geometry.polyhedron import Polyhedron
    from partfeeder.simulation.push3d import JawSimulator, random_rotations

    part = Polyhedron.from_mesh(HULL, name="hull")
    sim = JawSimulator(part)
    R = random_rotations(200, 0)[147]
    _, kind, face = sim.primary(R)
    assert kind == "face" and face >= 0
    kinds = {sim.primary(R)[1] for R in random_rotations(1000, 1)}
    assert kinds == {"face"}


@pytest.mark.slow
def test_g3d_jaw_plan_and_plate_design_of_the_hull_verify() -> None:
    """What ``partfeeder jaw3d`` and ``partfeeder plates --no-physics`` check
    (about 15 s of CPU: 1,000 random starts each)."""
    from partfeeder.feeders.jaw3d import plan_jaw3d, verify_plan
    from partfeeder.feeders.plates import design_plates
    from partfeeder.feeders.plates import verify_design as verify_plates
    from partfeeder.geometry.polyhedron import Polyhedron

    part = Polyhedron.from_mesh(HULL, name="hull")
    assert verify_plan(plan_jaw3d(part)).verified
    assert verify_plates(design_plates(part, search=False)).verified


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
        (["trap", tri, "--analyse", tri], "planar part, not a trap file"),
    ]
    for args, what in cases:
        line = one_line_error(args)
        assert what in line, (args, line)


def test_cli_refusals_of_the_remaining_inputs_are_one_line(
        files: dict[str, Path], tmp_path: Path) -> None:
    """The rest of the command-line list: a DXF bulge of NaN, coordinates
    whose range overflows (numpy's warning must not be printed), a mesh of
    200,000 faces, infinite reorientations, and periods of zero, NaN and
    1e308 in a design file."""
    import ezdxf

    doc = ezdxf.new()
    doc.modelspace().add_lwpolyline([(0, 0, 0, 0, 0), (10, 0, 0, 0, float("nan")),
                                     (10, 10, 0, 0, 0), (0, 10, 0, 0, 0)],
                                    format="xyseb", close=True)
    dxf = tmp_path / "nan-bulge.dxf"
    doc.saveas(dxf)
    huge = tmp_path / "huge.json"
    huge.write_text(json.dumps({"vertices": [[-1e308, 0], [1e308, 0], [0, 1e308]]}))
    k = 200_000
    mesh = tmp_path / "mesh.json"
    mesh.write_text(json.dumps({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                                "faces": [[0, 1, 2]] * k}))
    d2 = json.loads(files["push.json"].read_text())
    cases: list[tuple[list[str], str]] = [
        (["push", str(dxf)], "bulge"),
        (["push", str(huge)], "too large"),
        (["jaw3d", str(mesh)], "faces"),
    ]
    for name, field, value in [("inf-reo.json", "reorientations", [float("inf")]),
                               ("zero-period.json", "period", 0.0),
                               ("nan-period.json", "period", float("nan")),
                               ("big-period.json", "period", 1e308)]:
        bad = dict(d2)
        bad[field] = value
        path = tmp_path / name
        path.write_text(json.dumps(bad))
        cases.append((["simulate", str(path)], field))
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


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(family=st.sampled_from(sorted(FAMILIES)), seed=st.integers(0, 10**6))
def test_fuzz_families_get_squeeze_plans_and_fence_designs(family: str, seed: int) -> None:
    """Every fuzz part read gets a squeeze plan and a frictionless fence
    design that pass their own checks with the documented margin; the fence
    design, a sequence of pushes (spec 3.1), also orients the exact input
    polygon."""
    from partfeeder.feeders.fences.model import reorientation

    data = fuzz_part(family, seed)
    try:
        part = part_from_json(data)
    except (InvalidPart, InvalidInput):
        return
    gp = plan_squeeze(part)
    assert verify(gp, n_random=50).verified, f"{family}-{seed}"
    assert gp.plan.length == 1 or gp.plan.min_margin >= TOL.margin
    d = design_fences(part)
    assert verify_design(d, n_random=50).verified, f"{family}-{seed}"
    assert d.plan.length == 1 or d.plan.min_margin >= TOL.margin
    sides = d.sides
    reo = [reorientation(sides[k - 1][0], a, d.model.exit_angle)
           for k, (_s, a) in enumerate(sides) if k > 0]
    ex = ExactPart.of(data["vertices"], data.get("center_of_mass"))
    assert ex.judge_plan(reo, d.period, d.final_orientation).ok, f"{family}-{seed}"


# ------------------------------------- cleaning and the meta-stable test
def _fence_pushes(d):  # type: ignore[no-untyped-def]
    from partfeeder.feeders.fences.model import reorientation

    sides = d.sides
    return [reorientation(sides[k - 1][0], a, d.model.exit_angle)
            for k, (_s, a) in enumerate(sides) if k > 0]


def _exact_push_angles(data: dict, phis: np.ndarray) -> np.ndarray:
    """Final contact directions of pushes of the exact input polygon."""
    from fractions import Fraction

    ex = ExactPart.of(data["vertices"], data.get("center_of_mass"))
    out = []
    for p in phis:
        e = ex.push((Fraction(math.cos(p)), Fraction(math.sin(p))))
        out.append(math.nan if e is None else ex.edge_angle(e))
    return np.array(out)


def test_a_close_call_of_cleaning_is_decided_on_the_input_polygon() -> None:
    """A corner split into two points 1.2e-12 of the size apart is one vertex
    after cleaning, and the centre of mass lies within 6e-13 of the normal
    through the next vertex: Mason's rule on the cleaned hull made that edge
    stable, the input polygon rolls over it; the push plan and the fence
    design failed on the exact input (fuzz ``split-1216``)."""
    from partfeeder.simulation.push import PushSimulator

    data = fuzz_part("split", 1216)
    part = part_from_json(data)
    assert len(part.hull) == 4  # cleaned: the split corner is one vertex
    # every push of the cleaned part ends where the input polygon's does,
    # away from the basin boundaries
    f = push_function(part)
    phis = np.linspace(0.0, TWO_PI, 2001, endpoint=False)
    dist = np.min(np.abs(np.remainder(phis[:, None] - f.unstable[None, :] + math.pi, TWO_PI)
                         - math.pi), axis=1)
    phis = phis[dist > 1e-6]
    got = PushSimulator(part)(phis)
    want = _exact_push_angles(data, phis)
    assert np.all(np.abs(np.remainder(got - want + math.pi, TWO_PI) - math.pi) < 1e-9)
    assert {round(float(x), 9) for x in f.stable} == {
        round(ExactPart.of(data["vertices"]).edge_angle(e), 9)
        for e in ExactPart.of(data["vertices"]).stable_edges(2 * TOL.margin)}
    pp = plan_push(part)
    assert exact_ok(data, pp)
    d = design_fences(part)
    assert verify_design(d, n_random=100).verified
    ex = ExactPart.of(data["vertices"])
    g = 0.99 * TOL.margin
    assert all(ex.judge_plan(_fence_pushes(d), d.period, d.final_orientation, s).ok
               for s in (0.0, g, -g))


def test_basin_boundaries_of_a_part_far_from_the_origin_use_the_exact_com() -> None:
    """A part 3e7 of its size from the origin: its float centre of mass is
    rounded by 2e-9 of the size, which moved the basin boundaries by 5e-9
    rad, so a fence design reporting a margin of 1.02e-7 failed with its
    fences moved by 0.99e-7 (fuzz ``offset-2052``)."""
    from fractions import Fraction

    from partfeeder.mechanics.push import vertex_max_directions

    data = fuzz_part("offset", 2052)
    part = part_from_json(data)
    cx, cy = part.exact_center_of_mass
    want = [math.atan2(float(cy - Fraction(float(y))), float(cx - Fraction(float(x))))
            % TWO_PI for x, y in np.asarray(part.hull)]
    got = vertex_max_directions(part)
    assert np.max(np.abs(got - np.array(want))) < 1e-14
    d = design_fences(part)
    assert d.plan.min_margin >= TOL.margin
    ex = ExactPart.of(data["vertices"])
    g = 0.99 * TOL.margin
    assert all(ex.judge_plan(_fence_pushes(d), d.period, d.final_orientation, s).ok
               for s in (0.0, g, -g))
    pp = plan_push(part)
    assert exact_ok(data, pp)


@pytest.mark.parametrize("args,what", [
    (["push", "{tri}", "--face", "-1"], "--face"),
    (["squeeze", "{tri}", "--face", "99999999999999999999"], "--face"),
    (["push", "{tri}", "--plane", "qq"], "--plane"),
    (["fences", "{tri}", "--spacing", "1e308"], "--spacing"),
    (["fences", "{tri}", "--speed", "inf"], "--speed"),
    (["fences", "{tri}", "--physics-trials", "10000000000"], "--physics-trials"),
    (["trap", "{tri}", "--kind", "gap", "--jam-check", "100000000"], "--jam-check"),
    (["plates", "{tri}", "--drops", "100000000"], "--drops"),
    (["serve", "--workers", "100000"], "--workers"),
    (["batch", "{tri}", "--out", "{tmp}/b", "--retries", "-1"], "--retries"),
    (["batch", "{tri}", "--out", "{tmp}/b", "--physics", "100000000"], "--physics"),
    (["batch", "{tri}", "--out", "{tmp}/b", "--set", "fences.seed=-1"], "--seed"),
    (["batch", "{tri}", "--out", "{tmp}/b", "--set", "pull.trials=100000000000"], "--trials"),
    (["push", "{tri}", "--out", "/proc/nonexistent/x"], "/proc/nonexistent"),
])
def test_out_of_range_options_are_refused_in_one_line(
        files: dict[str, Path], tmp_path: Path, args: list[str], what: str) -> None:
    """Options beyond their stated limit (docs/reliability.md), device
    options given to ``batch --set``, and an output folder that cannot be
    made: one line and exit 2 before any work (they were accepted, ran for
    hours, or ended in an internal error)."""
    args = [a.format(tri=files["tri.json"], tmp=tmp_path) for a in args]
    assert what in one_line_error(args)
