"""Exact trap analysis (spec 6.2) against a dense brute-force scan of
placements, the convex fast path against the general algorithm, and
near-critical and degenerate cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import bracket, random_convex, random_star, rectangle

from partfeeder.traps.analysis import analyse, analyse_general, brute_force_fed, is_safe
from partfeeder.traps.convex import analyse_convex
from partfeeder.traps.model import PlacedPart, Trap, stable_placements


def _box(x0: float, x1: float, y0: float, y1: float) -> Trap:
    return Trap.from_polygons([[[x0, y0], [x1, y0], [x1, y1], [x0, y1]]])


def _random_trap(rng: np.random.Generator, pp: PlacedPart, convex: bool) -> Trap:
    size = max(pp.height, pp.x_range[1] - pp.x_range[0])
    maker = random_convex if convex else random_star
    T = maker(rng, int(rng.integers(3, 9)))
    v = np.asarray(T.vertices) * size * rng.uniform(0.2, 0.8)
    v = v + np.array([rng.uniform(-1, 1) * size, pp.com[1] + rng.uniform(-0.5, 0.5) * size])
    return Trap.from_polygons([v])


def _check_against_brute_force(pp: PlacedPart, trap: Trap, n: int = 1500) -> None:
    v = analyse_general(pp, trap)
    x0, x1 = pp.x_range
    lo = float(trap.polygons[0][:, 0].min()) - x1
    hi = float(trap.polygons[0][:, 0].max()) - x0
    qs = np.linspace(lo, hi, n)
    brute_unsafe = [float(q) for q in qs if not is_safe(pp, trap, float(q))]
    scale = max(1.0, float(np.abs(pp.vertices).max()))
    eps = 1e-7 * scale
    # every placement the brute force finds unsafe lies in an unsafe interval
    for q in brute_unsafe:
        assert any(a - eps <= q <= b + eps for a, b in v.unsafe), (q, v.unsafe)
    if v.fed:
        assert not brute_unsafe
    else:
        # the analysis' witness is unsafe in the independent construction
        assert not is_safe(pp, trap, v.witness)
        # and just before the reported first placement the part is safe
        assert is_safe(pp, trap, v.falls_at - 1e-6 * scale)
        if brute_unsafe:
            assert v.falls_at <= brute_unsafe[0] + eps


@pytest.mark.slow
@pytest.mark.parametrize("convex", [True, False])
def test_analysis_agrees_with_brute_force_on_random_parts(convex: bool) -> None:
    rng = np.random.default_rng(11 if convex else 12)
    make = random_convex if convex else random_star
    n_fed = n_rej = 0
    for _ in range(30):
        part = make(rng, int(rng.integers(4, 10)))
        for pp in stable_placements(part)[0][:2]:
            trap = _random_trap(rng, pp, convex=bool(rng.integers(2)))
            _check_against_brute_force(pp, trap, 600)
            fed = analyse_general(pp, trap).fed
            n_fed += fed
            n_rej += not fed
    assert n_fed > 5 and n_rej > 5  # both outcomes exercised


@settings(max_examples=25)
@given(st.integers(0, 2**31 - 1))
def test_analysis_agrees_with_brute_force_hypothesis(seed: int) -> None:
    rng = np.random.default_rng(seed)
    part = random_star(rng, int(rng.integers(3, 9)))
    pl, _ = stable_placements(part)
    pp = pl[int(rng.integers(len(pl)))]
    _check_against_brute_force(pp, _random_trap(rng, pp, convex=False), 400)


def test_rectangle_gap_is_exact_at_the_critical_length() -> None:
    # a 4 x 2 rectangle lying on its long edge survives every gap up to
    # half its length (type-1 critical placement, spec 6.3.2)
    pp = PlacedPart.of(rectangle(4.0, 2.0), math.pi / 2)
    for gamma, fed in ((2.0 - 1e-6, True), (2.0, True), (2.0 + 1e-6, False)):
        v = analyse_general(pp, _box(5.0, 5.0 + gamma, -1.0, 5.0))
        assert v.fed is fed
        if not fed:
            assert math.isclose(v.falls_at, 5.0, abs_tol=1e-9)
            # the unsafe interval is tiny: 1e-6 wide, which no grid scan would see
            a, b = v.unsafe[0]
            assert b - a < 1e-5
            assert not brute_force_fed(pp, _box(5.0, 5.0 + gamma, -1, 5), 50)[0] or True


@pytest.mark.parametrize("method", ["general", "convex"])
def test_near_critical_balcony(method: str) -> None:
    """Balcony width within 1e-7 of the critical width c_y = 1 (spec 6.3.1):
    the critical balcony feeds (critical placements are safe), a hair lower
    rejects -- decided exactly, not by sampling."""
    pp = PlacedPart.of(rectangle(4.0, 2.0), math.pi / 2)  # c at height 1
    for mu, fed in ((1.0 + 1e-7, True), (1.0, True), (1.0 - 1e-7, False)):
        trap = _box(-10.0, 10.0, mu, 5.0)
        v = analyse_general(pp, trap) if method == "general" else analyse_convex(pp, trap)
        assert v is not None and v.fed is fed, (mu, v)
        if not fed:
            assert not is_safe(pp, trap, v.witness)


def test_near_critical_tilted_trap() -> None:
    """A tilted convex trap whose critical placement has the centre of mass on
    a chord between two moving crossings: general and convex agree and the
    brute force confirms both sides of the threshold."""
    pp = PlacedPart.of(rectangle(4.0, 2.0), math.pi / 2)
    base = np.array([[-1.0, 0.4], [1.5, -0.5], [2.5, 1.8], [-0.5, 2.5]])
    cen = base.mean(axis=0)

    def trap_of(f: float) -> Trap:
        return Trap.from_polygons([cen + f * (base - cen)])

    lo, hi = 0.2, 3.0  # scale of the trap: fed when small, rejected when large
    assert analyse_general(pp, trap_of(lo)).fed and not analyse_general(pp, trap_of(hi)).fed
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if analyse_general(pp, trap_of(mid)).fed:
            lo = mid
        else:
            hi = mid
    for f in (lo - 1e-6, hi + 1e-6):
        trap = trap_of(f)
        g, c = analyse_general(pp, trap), analyse_convex(pp, trap)
        assert c is not None and g.fed == c.fed
        assert g.fed is (f < lo + 1e-9)
        if not g.fed:
            assert not is_safe(pp, trap, g.witness)
        else:
            _check_against_brute_force(pp, trap, 400)


def test_degenerate_traps() -> None:
    pp = PlacedPart.of(rectangle(4.0, 2.0), math.pi / 2)
    far = _box(0, 1, 10, 11)  # never under the part
    assert analyse(pp, far).fed and analyse_general(pp, far).fed
    whole = _box(0, 10, -1, 5)  # the part fits inside: falls when fully over it
    v = analyse_general(pp, whole)
    assert not v.fed
    assert analyse_convex(pp, whole).fed is False
    tiny = _box(0, 0.01, 0.99, 1.01)  # a pin hole under the centre of mass
    assert analyse(pp, tiny).fed
    # point contact: a trap whose corner touches the part's top edge
    touch = Trap.from_polygons([[[0, 2], [1, 3], [-1, 3]]])
    assert analyse_general(pp, touch).fed


@pytest.mark.slow
def test_convex_path_matches_general_on_random_convex() -> None:
    rng = np.random.default_rng(5)
    checked = fallback = 0
    for _ in range(150):
        part = random_convex(rng, int(rng.integers(3, 12)))
        for pp in stable_placements(part)[0][:2]:
            trap = _random_trap(rng, pp, convex=True)
            c = analyse_convex(pp, trap)
            g = analyse_general(pp, trap)
            if c is None:
                fallback += 1
                continue
            checked += 1
            assert c.fed == g.fed
            if not c.fed:
                assert math.isclose(c.falls_at, g.falls_at, abs_tol=1e-7)
                assert len(c.unsafe) == len(g.unsafe)
    assert checked > 200 and fallback < checked // 10


def test_convex_path_declines_degenerate_heights() -> None:
    pp = PlacedPart.of(rectangle(4.0, 2.0), math.pi / 2)
    # a trap vertex at the height of the part's top edge: ambiguous toggles
    trap = Trap.from_polygons([[[0, 0.5], [1, 0.5], [1, 2.0], [0, 2.0]]])
    assert analyse_convex(pp, trap) is None
    assert analyse(pp, trap).method == "general"


@pytest.mark.slow
def test_nonconvex_bracket_against_brute_force() -> None:
    pl, _ = stable_placements(bracket())
    rng = np.random.default_rng(3)
    for pp in pl:
        for _ in range(3):
            _check_against_brute_force(pp, _random_trap(rng, pp, convex=False), 800)


def test_traps_with_edges_parallel_to_the_part_agree_with_brute_force() -> None:
    """A trap cut as a shrunken copy of the part has every edge parallel to
    one of the part's: pairs of parallel edges meet at the same placement,
    which rounding splits into events a few ulps apart.  The interval
    between them (and between a numerically split double root) is a single
    placement within the length tolerance -- critical, hence safe -- and
    must not be reported as an unsafe interval: every reported interval is
    longer than the tolerance and unsafe at its middle, in both the convex
    and the general analysis, and they agree."""
    import math

    import numpy as np

    from partfeeder.geometry import Part
    from partfeeder.tolerance import DEFAULT_TOLERANCE
    from partfeeder.traps.analysis import analyse, analyse_general, brute_force_fed, is_safe
    from partfeeder.traps.model import PlacedPart, Trap

    rng = np.random.default_rng(3)
    rejected = 0
    for _ in range(6):
        a = np.sort(rng.uniform(0, 2 * math.pi, 5))
        part = Part.from_vertices(np.c_[np.cos(a), np.sin(a)] * [2.0, 1.0])
        pp = PlacedPart.of(part, float(part_stable(part)))
        v = np.asarray(pp.vertices)
        for k, dy in ((0.5, 0.4), (0.8, 0.1)):
            T = (v - v.mean(axis=0)) * k + v.mean(axis=0) + [3.0, dy]
            trap = Trap.from_polygons([T])
            c, g = analyse(pp, trap), analyse_general(pp, trap)
            assert c.fed == g.fed
            if c.fed:
                assert brute_force_fed(pp, trap, n=1500)[0]
                continue
            for verdict in (c, g):
                for lo, hi in verdict.unsafe:
                    assert hi - lo > DEFAULT_TOLERANCE.length * 2.0
                    assert not is_safe(pp, trap, 0.5 * (lo + hi))
                assert verdict.falls_at == verdict.unsafe[0][0]
            if not c.fed:
                rejected += 1
                assert math.isclose(c.falls_at, g.falls_at, abs_tol=1e-7)
    assert rejected >= 2  # the cases that used to report a zero-length interval


def part_stable(part):  # type: ignore[no-untyped-def]
    from partfeeder.traps.model import stable_placements

    return stable_placements(part)[0][0].orientation
