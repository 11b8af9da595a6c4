"""Belt layout geometry: mounts, tips, non-overlap, fit, catch, width refusal,
and the minimum width against an independent linear program."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from tests.parts import bracket, random_star, rectangle, regular_polygon, triangle

from partfeeder.errors import InvalidInput
from partfeeder.feeders.fences.layout import (
    BeltLayout,
    layout_fences,
    part_widths,
    tip_curve,
)

PI = math.pi
SPEC_FIG_3_3 = [("left", -0.25 * PI), ("right", 0.20 * PI), ("right", 0.10 * PI),
                ("right", 0.18 * PI)]
DESIGNS = [
    SPEC_FIG_3_3,
    [("left", -0.25 * PI), ("right", 0.2 * PI), ("left", -0.1 * PI), ("right", 0.4 * PI)],
    [("left", -0.4 * PI), ("left", -0.1 * PI), ("left", -0.3 * PI)],
    [("right", 0.05 * PI)],
]
PARTS = [rectangle(40, 20), bracket(), regular_polygon(5, 20)]


def _check_layout(part, design, lay: BeltLayout, exit_angle=0.0):
    """Every geometric promise of layout_fences, checked directly."""
    W, L = lay.belt_width, lay.belt_length
    rho = part.scale
    _, w_hi, diam = part_widths(part)
    c = lay.clearance
    assert len(lay.fences) == len(design)
    prev = None
    for (side, angle), f in zip(design, lay.fences, strict=True):
        pts = np.asarray(f.points)
        assert f.side == side and f.angle == angle
        # mounted on its rail at (rail, position)
        rail = 0.0 if side == "left" else W
        assert pts[0] == pytest.approx([rail, f.position])
        # the straight face runs along the fence direction for `length`
        d = np.asarray(f.tip_start) - pts[0]
        assert np.hypot(*d) == pytest.approx(f.length)
        assert d / np.hypot(*d) == pytest.approx(np.asarray(f.direction))
        # the face direction is perpendicular to the docs/formats.md normal, which
        # points upstream (+y) and into the belt
        n = np.asarray(f.normal)
        assert abs(n @ f.direction) < 1e-12 and n[1] > 0
        assert (n[0] > 0) == (side == "left")
        # the tip ends along exit_angle (ccw from the downstream direction)
        t = pts[-1] - pts[-2]
        ang = math.atan2(t[0], -t[1])  # angle from (0, -1), ccw positive
        assert ang == pytest.approx(exit_angle, abs=2e-3)
        # inside the belt
        assert np.all(pts[:, 0] >= -1e-9) and np.all(pts[:, 0] <= W + 1e-9)
        assert np.all(pts[:, 1] >= 0) and np.all(pts[:, 1] <= L)
        # the part fits between the tip and the opposite rail
        xe = f.exit_point[0]
        if side == "left":
            assert xe + w_hi + c <= W + 1e-6
        else:
            assert xe - w_hi - c >= -1e-6
        # catch: the straight face spans the band the part arrives in, plus
        # the settle push and a part diameter
        if prev is None:
            far = lay.entry_width
        else:
            ps, pxe = prev.side, prev.exit_point[0]
            band = (pxe, pxe + w_hi) if ps == "left" else (pxe - w_hi, pxe)
            far = band[1] if side == "left" else W - band[0]
        face_reach = f.length * math.cos(angle)
        assert face_reach >= far + lay.settle_push * abs(math.sin(angle)) \
            + diam * math.cos(angle) - 1e-6
        if prev is not None:
            # the next fence lies below the previous tip's end by a diameter
            # wherever the part's band is
            x_near = band[0] if side == "left" else band[1]
            y_face = f.position - abs(x_near - rail) * math.tan(abs(angle))
            assert y_face <= prev.exit_point[1] - diam - c + 1e-6
        prev = f
    # no two fence plates come closer than the clearance
    outs = [shapely.Polygon(f.outline(lay.thickness, W)) for f in lay.fences]
    for i in range(len(outs)):
        assert outs[i].is_valid
        for j in range(i + 1, len(outs)):
            assert outs[i].distance(outs[j]) >= 0.999 * c, (i, j)
    # every plate lies on the belt, also upstream (a steep far-rail fence can
    # be mounted above the first one)
    for o in outs:
        assert o.bounds[1] >= -1e-9 and o.bounds[3] <= L + 1e-9
    # entry zone above the first fence, next to its rail, free of fences
    assert lay.entry_y >= lay.fences[0].position
    assert lay.belt_length >= lay.entry_y + diam - 1e-9
    x0 = 0.0 if lay.fences[0].side == "left" else W - lay.entry_width
    zone = shapely.box(x0, lay.entry_y, x0 + lay.entry_width, L)
    assert all(zone.distance(o) > 0 for o in outs[1:])
    del rho


@pytest.mark.parametrize("design", DESIGNS)
@pytest.mark.parametrize("part", PARTS, ids=lambda p: p.name)
def test_layout_geometry(part, design):
    lay = layout_fences(part, design)
    assert lay.belt_width == lay.min_belt_width
    _check_layout(part, design, lay)


@pytest.mark.parametrize("part", PARTS, ids=lambda p: p.name)
def test_wider_belt_keeps_every_promise(part):
    lay0 = layout_fences(part, SPEC_FIG_3_3)
    lay = layout_fences(part, SPEC_FIG_3_3, belt_width=1.7 * lay0.min_belt_width)
    assert lay.min_belt_width == pytest.approx(lay0.min_belt_width)
    assert lay.belt_width == pytest.approx(1.7 * lay0.min_belt_width)
    _check_layout(part, SPEC_FIG_3_3, lay)


#: the bracket's most robust 4-fence design (validation): its steep
#: right fence is mounted upstream of the first fence
ROBUST_BRACKET = [("left", math.radians(-45.0)), ("right", math.radians(78.72)),
                  ("left", math.radians(-15.37)), ("left", math.radians(-38.62))]


@pytest.mark.parametrize("factor", [1.44, 2.5])
def test_steep_far_rail_fence_stays_within_the_belt_length(factor):
    """Regression: on the 801 mm belt of the bracket's shortest design the
    78.7° right fence was mounted at y = 4384, beyond the belt length 4087."""
    part = bracket()
    lay0 = layout_fences(part, ROBUST_BRACKET)
    lay = layout_fences(part, ROBUST_BRACKET, belt_width=factor * lay0.min_belt_width)
    steep = lay.fences[1]
    assert steep.position > lay.fences[0].position  # the case of the bug
    assert steep.position <= lay.belt_length
    _check_layout(part, ROBUST_BRACKET, lay)


def test_width_refusal_is_exact():
    part = bracket()
    lay = layout_fences(part, SPEC_FIG_3_3)
    w = lay.min_belt_width
    layout_fences(part, SPEC_FIG_3_3, belt_width=w)  # exactly the minimum works
    with pytest.raises(InvalidInput, match=r"belt width .* is too small: this fence design "
                                           r"needs at least"):
        layout_fences(part, SPEC_FIG_3_3, belt_width=0.999 * w)


def test_alternating_design_is_narrower_than_a_cascade():
    """Spec 3.8: alternating sides allow narrower belts than one-side cascades."""
    part = bracket()
    alt = layout_fences(part, [("left", -0.3 * PI), ("right", 0.3 * PI), ("left", -0.3 * PI)])
    cas = layout_fences(part, [("left", -0.3 * PI), ("left", -0.3 * PI), ("left", -0.3 * PI)])
    assert alt.min_belt_width < cas.min_belt_width


def test_min_width_matches_linear_program():
    """Cross-check the Bellman-Ford placement against scipy's LP solver on the
    same constraints written from the geometry (minimise W)."""
    from scipy.optimize import linprog

    part = regular_polygon(5, 20)
    rng = np.random.default_rng(5)
    for _ in range(20):
        k = int(rng.integers(1, 7))
        design = []
        for _ in range(k):
            s = "left" if rng.random() < 0.5 else "right"
            a = float(rng.uniform(0.05, 0.45)) * PI
            design.append((s, -a if s == "left" else a))
        lay = layout_fences(part, design)
        _, w_hi, diam = part_widths(part)
        c, F, P = lay.clearance, lay.entry_width, lay.settle_push
        # delta_i = P sin + D cos + lateral extent of the tip
        deltas = []
        for _s, a in design:
            pts, _ = tip_curve(PI / 2 - abs(a), 0.0, 2.0 * part.scale)
            deltas.append(P * abs(math.sin(a)) + diam * math.cos(a) + pts[-1, 0])
        # variables X_1..X_k, W ; constraints A x <= b
        A, b = [], []
        for i, ((s, _), d) in enumerate(zip(design, deltas, strict=True)):
            row = np.zeros(k + 1)
            if i == 0:
                if s == "left":
                    row[0] = -1
                    A.append(row)
                    b.append(-(F + d))
                else:
                    row[0], row[k] = 1, -1
                    A.append(row)
                    b.append(-(F + d))
            else:
                ps = design[i - 1][0]
                row = np.zeros(k + 1)
                if s == "left":  # X_i >= X_{i-1} + [w if prev left] + d
                    row[i], row[i - 1] = -1, 1
                    b.append(-((w_hi if ps == "left" else 0) + d))
                else:  # X_i <= X_{i-1} - [w if prev right] - d
                    row[i], row[i - 1] = 1, -1
                    b.append(-((w_hi if ps == "right" else 0) + d))
                A.append(row)
            row = np.zeros(k + 1)
            if s == "left":  # X_i + w + c <= W
                row[i], row[k] = 1, -1
                b.append(-(w_hi + c))
            else:  # X_i >= w + c
                row[i] = -1
                b.append(-(w_hi + c))
            A.append(row)
        cost = np.zeros(k + 1)
        cost[k] = 1
        res = linprog(cost, A_ub=np.array(A), b_ub=np.array(b), bounds=[(None, None)] * (k + 1))
        assert res.status == 0
        assert lay.min_belt_width == pytest.approx(max(res.fun, diam + 2 * c), rel=1e-9)


@given(seed=st.integers(0, 10_000), k=st.integers(1, 5))
def test_random_parts_and_designs(seed, k):
    rng = np.random.default_rng(seed)
    part = random_star(rng, int(rng.integers(4, 9)))
    design = []
    for _ in range(k):
        s = "left" if rng.random() < 0.5 else "right"
        a = float(rng.uniform(0.03, 0.47)) * PI
        design.append((s, -a if s == "left" else a))
    e = float(rng.uniform(-0.02, 0.02))
    lay = layout_fences(part, design, exit_angle=e)
    _check_layout(part, design, lay, exit_angle=e)


def test_exit_angle_is_ccw_from_downstream():
    part = rectangle(40, 20)
    lay = layout_fences(part, [("left", -0.25 * PI), ("right", 0.25 * PI)], exit_angle=0.1)
    for f in lay.fences:
        t = np.asarray(f.points[-1]) - np.asarray(f.points[-2])
        # ccw by 0.1 from (0, -1): pointing a little towards +x
        assert t[0] > 0 and math.atan2(t[0], -t[1]) == pytest.approx(0.1, abs=2e-3)
        assert f.exit_angle == 0.1


def test_tractrix_tip_is_a_tractrix():
    """Radius of curvature K cot(g) and lateral extent K (sin g0 - sin g)."""
    K, g0 = 3.0, 0.9
    pts, rmin = tip_curve(g0, 0.0, K, tip_end=0.05, n=400)
    assert rmin == pytest.approx(K / math.tan(g0))
    d = np.diff(pts, axis=0)
    g = np.arctan2(d[:, 0], d[:, 1])  # angle of the tangent from downstream
    ds = np.hypot(d[:, 0], d[:, 1])
    dg = -np.diff(g)
    gm = 0.5 * (g[1:] + g[:-1])
    sel = (gm > 0.1) & (gm < 0.8)
    R = 0.5 * (ds[1:] + ds[:-1])[sel] / dg[sel]
    assert R == pytest.approx(K / np.tan(gm[sel]), rel=0.02)
    assert pts[-1, 0] == pytest.approx(K * (math.sin(g0) - math.sin(0.05))
                                       + K / math.tan(0.05) * (1 - math.cos(0.05)), rel=1e-3)
    # tangent direction is monotone: the tip only turns towards the belt
    assert np.all(np.diff(g) <= 1e-12)


def test_circular_tip():
    pts, r = tip_curve(PI / 3, 0.0, 2.0, kind="circular", n=50)
    c = np.array([2.0 * (0 - math.cos(PI / 3)), 2.0 * math.sin(PI / 3)])  # centre (u, w)
    assert r == 2.0
    assert np.hypot(*(pts - c).T) == pytest.approx(np.full(50, 2.0))


@pytest.mark.parametrize("bad, match", [
    ([], "at least one fence"),
    ([("middle", -0.5)], "side must be"),
    ([("left", 0.5)], "left fence needs an angle"),
    ([("right", -0.5)], "right fence needs an angle"),
    ([("left", -PI / 2)], "left fence needs an angle"),
    ([("right", 0.0)], "right fence needs an angle"),
])
def test_bad_designs_are_refused(bad, match):
    with pytest.raises(InvalidInput, match=match):
        layout_fences(triangle(), bad)


def test_bad_parameters_are_refused():
    part = triangle()
    d = [("left", -0.25 * PI)]
    with pytest.raises(InvalidInput, match="does not turn"):
        layout_fences(part, d, exit_angle=0.25 * PI)  # the face is already at 45 deg
    with pytest.raises(InvalidInput, match="finite"):
        layout_fences(part, d, exit_angle=float("nan"))
    with pytest.raises(InvalidInput, match="positive number"):
        layout_fences(part, d, belt_width=-3.0)
    with pytest.raises(InvalidInput, match="positive number"):
        layout_fences(part, d, belt_width=float("inf"))
    with pytest.raises(InvalidInput, match="tip_scale"):
        layout_fences(part, d, tip_scale=0.0)
    with pytest.raises(InvalidInput, match="unknown tip kind"):
        layout_fences(part, d, tip="zigzag")


def test_layout_json_fields():
    lay = layout_fences(bracket(), SPEC_FIG_3_3)
    d = lay.to_dict()
    assert {"belt_width", "belt_length", "min_belt_width", "fences"} <= set(d)
    for f, fd in zip(lay.fences, d["fences"], strict=True):
        assert {"side", "angle", "position", "length", "tip_radius", "exit_angle"} <= set(fd)
        assert fd["position"] == f.position and fd["angle"] == f.angle


def test_layout_is_invariant_under_rigid_motion_of_the_part():
    p = bracket()
    q = p.transformed(1.234, (100.0, -7.0))
    a = layout_fences(p, SPEC_FIG_3_3)
    b = layout_fences(q, SPEC_FIG_3_3)
    assert a.belt_width == pytest.approx(b.belt_width)
    assert a.belt_length == pytest.approx(b.belt_length)
    for f, g in zip(a.fences, b.fences, strict=True):
        assert np.asarray(f.points) == pytest.approx(np.asarray(g.points))


def test_belt_length_stays_within_its_stated_bound() -> None:
    # every design on the trade-off of a few ordinary parts, with and
    # without friction (docs/layout.md, "Belt length")
    from tests.parts import random_convex

    from partfeeder.feeders.fences.layout import belt_length_bound, part_widths
    from partfeeder.feeders.fences.tradeoff import candidate_designs, practical_model

    rng = np.random.default_rng(5)
    n = 0
    for part in (bracket(), random_convex(rng, 7), random_star(rng, 8)):
        D = part_widths(part)[2]
        for mu in (0.0, 0.3):
            for c in candidate_designs(part, practical_model(mu), max_extra=2):
                lay = c.layout
                assert lay.belt_length <= belt_length_bound(lay, D) + 1e-9
                # and the bound is not vacuous: within a factor 2 of the layout
                assert belt_length_bound(lay, D) <= 2.0 * lay.belt_length
                n += 1
    assert n >= 10


def test_tip_end_zero_is_invalid_input_unless_the_exit_is_positive() -> None:
    """A tractrix turns parallel to the belt only at infinity: ``tip_end=0``
    (or below) with an exit at or below the belt direction is bad input, one
    clear error (formerly a math domain error); with a positive exit the tip
    is a tractrix all the way, the same curve as ``tip_end`` at the exit."""
    for te, ge in ((0.0, 0.0), (0.0, -0.004), (-0.5, 0.0), (-0.01, -0.02)):
        with pytest.raises(InvalidInput, match="tip_end must be positive"):
            tip_curve(0.6, ge, 2.0, tip_end=te)
    for te in (math.nan, math.inf):
        with pytest.raises(InvalidInput, match="tip_end must be a finite"):
            tip_curve(0.6, 0.0, 2.0, tip_end=te)
    a, ra = tip_curve(0.6, 0.004, 2.0, tip_end=0.0)
    b, rb = tip_curve(0.6, 0.004, 2.0, tip_end=0.004)
    assert a.tobytes() == b.tobytes() and ra == rb
    # the last chord runs along the end tangent: 0.004 rad from downstream
    d = a[-1] - a[-2]
    assert abs(math.atan2(d[0], d[1]) - 0.004) < 1e-3
    with pytest.raises(InvalidInput, match="tip_end"):
        layout_fences(rectangle(40, 20), SPEC_FIG_3_3, tip_end=0.0)
