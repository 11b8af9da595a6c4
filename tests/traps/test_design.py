"""Trap design (spec 6.3): critical parameters and feasible regions against
brute-force parameter scans with the exact analysis, every design verified,
polygonal traps where no rectilinear trap exists, tolerances (spec 6.5)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import bracket, random_convex, random_star, rectangle, square, triangle

from partfeeder.errors import NoDesignExists
from partfeeder.geometry import Part, radius_function
from partfeeder.traps.analysis import analyse
from partfeeder.traps.design import (
    critical_balcony_width,
    critical_gap_length,
    critical_reverse_width,
    design_trap,
    halfplane_curve,
    predicted_fed,
    trap_from_parameters,
)
from partfeeder.traps.model import default_track_width, stable_placements
from partfeeder.traps.tolerance import offset_trap, trap_tolerance

RECTILINEAR = ("balcony", "reverse-balcony", "balcony-pair", "gap", "canyon", "slot")


def rhombus() -> Part:
    """Centrally symmetric rhombus: two stable orientations up to symmetry that
    are mirror images, so no trap symmetric under x -> -x tells them apart."""
    return Part.from_vertices([[0, 0], [2, 0], [3.2, 1.6], [1.2, 1.6]], name="rhombus")


def _fed(pp, kind, params, W, L=None):  # type: ignore[no-untyped-def]
    L = L or 2 * (pp.x_range[1] - pp.x_range[0]) + 2 * W
    return analyse(pp, trap_from_parameters(kind, params, W, L)).fed


@pytest.mark.slow
@settings(max_examples=20)
@given(st.integers(0, 2**31 - 1))
def test_critical_balcony_width_is_the_radius_for_convex_parts(seed: int) -> None:
    part = random_convex(np.random.default_rng(seed), 8)
    for pp in stable_placements(part)[0]:
        r = float(radius_function(part, pp.orientation))
        assert math.isclose(critical_balcony_width(pp), r, rel_tol=1e-9, abs_tol=1e-9)
        assert math.isclose(critical_reverse_width(pp), r, rel_tol=1e-9, abs_tol=1e-9)


def _threshold(fed_at, lo: float, hi: float, it: int = 30) -> float:  # type: ignore[no-untyped-def]
    """Bisection for the fed/rejected threshold of a monotone parameter."""
    f_lo = fed_at(lo)
    assert f_lo != fed_at(hi)
    for _ in range(it):
        mid = 0.5 * (lo + hi)
        if fed_at(mid) == f_lo:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@pytest.mark.slow
@pytest.mark.parametrize("maker", [random_convex, random_star])
def test_critical_gap_and_balcony_against_parameter_scan(maker) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(21)
    checked = 0
    for _ in range(6):
        part = maker(rng, int(rng.integers(4, 9)))
        W = default_track_width(part)
        for pp in stable_placements(part)[0][:2]:
            g = critical_gap_length(pp)
            width = pp.x_range[1] - pp.x_range[0]
            t = _threshold(lambda x, pp=pp, W=W: _fed(pp, "gap", {"length": x}, W), 1e-3, width)
            assert math.isclose(t, g, rel_tol=1e-6, abs_tol=1e-6 * width)
            # a coarse scan agrees with the prediction away from the threshold
            for x in np.linspace(0.05, 1.1, 12) * width:
                if abs(x - g) > 1e-6 * width:
                    assert _fed(pp, "gap", {"length": x}, W) == bool(x <= g)
            b = critical_balcony_width(pp)
            tb = _threshold(lambda x, pp=pp, W=W: _fed(pp, "balcony", {"width": x}, W), 1e-3,
                            pp.height)
            assert math.isclose(tb, b, rel_tol=1e-6, abs_tol=1e-6 * W)
            checked += 1
    assert checked >= 10


@pytest.mark.parametrize(("kind", "maker"), [("canyon", random_convex), ("canyon", random_star),
                                             ("slot", random_star)])
def test_region_prediction_against_parameter_scan(kind: str, maker) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(8 if kind == "canyon" else 9)
    agree = 0
    for _ in range(3):
        part = maker(rng, int(rng.integers(4, 8)))
        W = default_track_width(part)
        for pp in stable_placements(part)[0][:2]:
            cv = halfplane_curve(pp)
            width = pp.x_range[1] - pp.x_range[0]
            grid = [(a, b) for a in np.linspace(0, W, 6) for b in np.linspace(0, W, 6) if a < b]
            lengths = [None] if kind == "canyon" else [0.3 * width, 0.6 * width, 1.2 * width]
            d = 2e-3 * W
            for a, b in grid:
                for g in lengths:
                    par = {"lower": float(a), "upper": float(b)}
                    if g is not None:
                        par["length"] = float(g)
                    pred = predicted_fed(cv, kind, par)
                    near = {predicted_fed(cv, kind, {**par, "lower": par["lower"] + s * d,
                                                     "upper": par["upper"] - s * d})
                            for s in (-1, 1)}
                    if len(near) > 1:
                        continue  # within the sampling accuracy of the border
                    assert _fed(pp, kind, par, W) is pred, (par, pred)
                    agree += 1
    assert agree > 60


@pytest.mark.parametrize("part", [bracket(), triangle(), rectangle(), square(),
                                  Part.from_vertices([[0, 0], [2, 0], [2, 2], [0, 2]],
                                                     center_of_mass=[0.7, 0.9])],
                         ids=["bracket", "triangle", "rectangle", "square", "square-off"])
@pytest.mark.parametrize("kind", RECTILINEAR)
def test_every_design_is_verified_by_the_analysis(part: Part, kind: str) -> None:
    try:
        d = design_trap(part, kind)
    except NoDesignExists as exc:
        assert "no " in str(exc)
        if part.name == "square":  # one orientation up to symmetry
            assert "only one stable orientation" in str(exc)
        return
    assert d.verified
    fed = [v for v in d.verdicts if v.fed]
    assert len(fed) == 1 and math.isclose(fed[0].orientation, d.fed_orientation)
    for v in d.verdicts:
        assert (v.falls_at is None) is v.fed
        if kind not in ("balcony-pair", "polygon"):
            assert predicted_fed(halfplane_curve(d.placements[d.verdicts.index(v)]), kind,
                                 d.parameters) is v.fed
    assert d.margin > 0
    if "interval" in d.region:
        lo, hi = d.region["interval"]
        val = next(iter(d.parameters.values()))
        assert lo < val < hi and math.isclose(d.margin, min(val - lo, hi - val))
        ph = d.physical  # the track's needs on each side (physical=True, the default)
        fed_side = val - lo if kind == "balcony" else hi - val
        assert math.isclose(ph["fed_margin"], fed_side, rel_tol=1e-9, abs_tol=1e-12)
        assert math.isclose(ph["fed_margin"] + ph["reject_margin"], hi - lo, rel_tol=1e-9)
        if ph["satisfied"]:
            assert ph["fed_margin"] >= ph["fed_need"] and \
                ph["reject_margin"] >= ph["reject_need"]
        else:  # split in proportion to the needs
            assert math.isclose(ph["fed_margin"] * ph["reject_need"],
                                ph["reject_margin"] * ph["fed_need"], rel_tol=1e-9)
        mid = design_trap(part, kind, physical=False)
        assert math.isclose(next(iter(mid.parameters.values())), 0.5 * (lo + hi))
        assert math.isclose(mid.margin, 0.5 * (hi - lo)) and not mid.physical


def test_gap_design_feeds_the_orientation_with_the_longest_critical_gap() -> None:
    d = design_trap(bracket(), "gap")
    crit = {c["orientation"]: c["value"] for c in d.critical["critical_lengths"]}
    assert max(crit, key=crit.get) == d.fed_orientation
    lo, hi = d.region["interval"]
    assert hi == max(crit.values()) and lo == sorted(crit.values())[-2]


def test_balcony_pair_selects_a_middle_radius() -> None:
    part = triangle()
    pl, _ = stable_placements(part)
    radii = sorted((float(p.com[1]), i) for i, p in enumerate(pl))
    assert len(radii) == 3
    (r0, _), (r1, i1), (r2, _) = radii
    W = default_track_width(part)
    L = 4 * W
    par = {"balcony": {"width": 0.5 * (r1 + r2)}, "reverse_balcony": {"width": 0.5 * (r0 + r1)}}
    trap = trap_from_parameters("balcony-pair", par, W, L)
    assert [analyse(p, trap).fed for p in pl] == [i == i1 for i in range(3)]
    # neither balcony alone can feed the middle radius
    assert design_trap(part, "balcony").fed_orientation != pl[i1].orientation
    assert design_trap(part, "reverse-balcony").fed_orientation != pl[i1].orientation


@pytest.mark.parametrize("kind", RECTILINEAR)
def test_no_rectilinear_trap_feeds_the_rhombus(kind: str) -> None:
    with pytest.raises(NoDesignExists, match=f"no {kind}"):
        design_trap(rhombus(), kind)


def test_polygonal_search_feeds_the_rhombus() -> None:
    d = design_trap(rhombus(), "polygon", seed=0, vertices=4)
    assert d.verified and len(d.parameters["vertices"]) <= 4
    # mirror images: the trap must be asymmetric; the other orientation falls
    rejected = [v for v in d.verdicts if not v.fed]
    assert len(rejected) == 1 and rejected[0].falls_at is not None
    # a seeded search is reproducible
    assert design_trap(rhombus(), "polygon", seed=0).parameters == d.parameters


def test_polygonal_search_reports_failure() -> None:
    from partfeeder.traps.polygonal import search_polygon_trap

    with pytest.raises(NoDesignExists, match="only one stable orientation"):
        design_trap(square(), "polygon")
    with pytest.raises(NoDesignExists, match="within the search budget"):
        # a triangle trap cannot reject either orientation of the rhombus without
        # the seeds: no directions, no budget
        search_polygon_trap(rhombus(), default_track_width(rhombus()), k=3, budget=0,
                            n_directions=0)


def test_tolerances_are_tight() -> None:
    part = rectangle(4.0, 2.0)
    d = design_trap(part, "gap", physical=False)
    want = [v.fed for v in d.verdicts].index(True)
    tt = trap_tolerance(d.trap, d.placements, want, rel_tol=1e-4)
    # gap: feasible (1, 2], chosen 1.5: grows by 0.25 per side, shrinks by 0.25
    assert math.isclose(tt.grow, 0.25, rel_tol=1e-3)
    assert math.isclose(tt.shrink, 0.25, rel_tol=1e-3)
    big = offset_trap(d.trap, tt.grow * 1.05)
    assert not analyse(d.placements[want], big).fed
    small = offset_trap(d.trap, -tt.shrink * 1.05)
    assert sum(analyse(p, small).fed for p in d.placements) == 2
    b = design_trap(part, "balcony", physical=False)
    tb = trap_tolerance(b.trap, b.placements, [v.fed for v in b.verdicts].index(True))
    assert math.isclose(tb.shift_up, 0.5, rel_tol=1e-2)
    assert math.isclose(tb.shift_down, 0.5, rel_tol=1e-2)
    # the design for the track keeps more on the fed side: the gap grows (the
    # fed orientation's side) by half the fed margin per side
    p = design_trap(part, "gap")
    tp = trap_tolerance(p.trap, p.placements, want, rel_tol=1e-4)
    assert p.physical["fed_margin"] != p.physical["reject_margin"]
    assert math.isclose(tp.grow, 0.5 * p.physical["fed_margin"], rel_tol=1e-3)


def test_polygonal_optimiser_without_seed_acceptance() -> None:
    """The differential-evolution stage on its own (seed traps used only as
    starting points) finds a 4-vertex feeder for the triangle, judged by the
    exact analysis."""
    from partfeeder.traps.polygonal import search_polygon_trap

    d = search_polygon_trap(triangle(), default_track_width(triangle()), k=4, budget=300,
                            n_directions=4, seed=1, accept_seeds=False)
    assert d.verified and len(d.parameters["vertices"]) <= 4


@settings(max_examples=12)
@given(st.integers(0, 2**31 - 1), st.sampled_from(["balcony", "gap", "canyon"]),
       st.booleans())
def test_random_part_designs_verify_or_say_none_exists(seed: int, kind: str,
                                                       convex: bool) -> None:
    rng = np.random.default_rng(seed)
    part = (random_convex if convex else random_star)(rng, int(rng.integers(4, 9)))
    try:
        d = design_trap(part, kind)
    except NoDesignExists as exc:
        assert f"no {kind}" in str(exc)
        return
    assert d.verified
    for p, v in zip(d.placements, d.verdicts, strict=True):
        assert predicted_fed(halfplane_curve(p), kind, d.parameters) is v.fed


def test_design_is_invariant_under_rigid_motion_of_the_part_file() -> None:
    part = bracket()
    moved = part.transformed(0.7, (13.0, -4.0))
    moved = Part.from_vertices(moved.vertices, name="moved")
    a, b = design_trap(part, "gap"), design_trap(moved, "gap")
    assert math.isclose(a.parameters["length"], b.parameters["length"], rel_tol=1e-7)
    ra = sorted(round(float(p.com[1]), 6) for p in a.placements)
    rb = sorted(round(float(p.com[1]), 6) for p in b.placements)
    assert ra == rb
    # orientations are contact directions in the part frame: they rotate with the part
    assert math.isclose((b.fed_orientation - a.fed_orientation) % (2 * math.pi), 0.7,
                        abs_tol=1e-6)
    # shifting the cut-out along the track shifts where parts fall, nothing else
    from partfeeder.traps.design import evaluate

    c = evaluate(part, a.trap.translated(5.0, 0.0))
    for v, w in zip(a.verdicts, c.verdicts, strict=True):
        assert v.fed == w.fed
        if not v.fed:
            assert math.isclose(w.falls_at - v.falls_at, 5.0, abs_tol=1e-7)


def test_feed_a_chosen_orientation() -> None:
    part = bracket()
    pl, _ = stable_placements(part)
    degs = [round(math.degrees(p.orientation), 2) for p in pl]
    for k, p in enumerate(pl):
        try:
            d = design_trap(part, "balcony-pair", feed=math.radians(degs[k]))
        except NoDesignExists as exc:
            assert f"{degs[k]:.2f}°" in str(exc)
            continue
        assert d.verified and math.isclose(d.fed_orientation, p.orientation)
    with pytest.raises(NoDesignExists, match="can only feed"):
        design_trap(part, "gap", feed=pl[0].orientation)
    from partfeeder.errors import InvalidInput

    with pytest.raises(InvalidInput, match="not a stable orientation"):
        design_trap(part, "canyon", feed=math.radians(45.0))


@pytest.mark.parametrize("kind", ["canyon", "balcony-pair"])
def test_reported_region_against_parameter_scan(kind: str) -> None:
    """Grid points inside the reported (mu, nu) region feed exactly the fed
    orientation (exact analysis); points outside it, away from its boundary,
    do not."""
    import shapely

    part = bracket() if kind == "canyon" else triangle()
    d = design_trap(part, kind)
    region = shapely.union_all([shapely.Polygon(p) for p in d.region["polygons"]])
    W, L = d.track_width, 3 * d.track_width
    inside = outside = 0
    grid = np.linspace(0.02, 0.98, 12) * W
    for a in grid:
        for b in grid:
            if kind == "canyon" and a >= b:
                continue
            pt = shapely.Point(a, b)
            if region.exterior.distance(pt) < 5e-3 * W if region.geom_type == "Polygon" \
                    else region.boundary.distance(pt) < 5e-3 * W:
                continue
            par = ({"lower": a, "upper": b} if kind == "canyon" else
                   {"balcony": {"width": a}, "reverse_balcony": {"width": b}})
            if kind == "canyon":
                trap = trap_from_parameters(kind, par, W, L)
                fed = [analyse(p, trap).fed for p in d.placements]
            else:  # the two cut-outs are far apart: fed iff fed by each
                t1 = trap_from_parameters("balcony", par["balcony"], W, L)
                t2 = trap_from_parameters("reverse-balcony", par["reverse_balcony"], W, L)
                fed = [analyse(p, t1).fed and analyse(p, t2).fed for p in d.placements]
            exactly = sum(fed) == 1 and math.isclose(
                d.placements[fed.index(True)].orientation, d.fed_orientation)
            assert exactly is region.contains(pt), (a, b, fed)
            inside += region.contains(pt)
            outside += not region.contains(pt)
    assert inside >= 1 and outside >= 10


def test_reported_slot_slabs_feed_only_the_fed_orientation() -> None:
    """The slot region is an inner approximation by length slabs: a point well
    inside any slab polygon, at any length of its slab, feeds exactly the fed
    orientation by the exact analysis."""
    import shapely
    from shapely.ops import polylabel

    part = triangle()
    d = design_trap(part, "slot")
    W = d.track_width
    checked = 0
    for slab in d.region["slabs"][:: max(1, len(d.region["slabs"]) // 6)]:
        g = shapely.Polygon(slab["polygon"])
        if g.area <= 1e-6 * W * W:
            continue
        p = polylabel(g, tolerance=1e-6 * W)
        g0, g1 = slab["length"]
        for gamma in (g0 + 0.05 * (g1 - g0), g1 - 0.05 * (g1 - g0)):
            par = {"lower": p.x, "upper": p.y, "length": gamma}
            trap = trap_from_parameters("slot", par, W, 3 * W)
            fed = [analyse(q, trap).fed for q in d.placements]
            assert sum(fed) == 1 and math.isclose(
                d.placements[fed.index(True)].orientation, d.fed_orientation), (par, fed)
            checked += 1
    assert checked >= 4
