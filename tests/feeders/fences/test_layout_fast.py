"""The fence placement builds a plate only where a decision needs it
(``layout._place``: certificates from the faces' distances); it must give
the layout of the former placement, which built every plate, to the bit.
The former placement is kept here verbatim as the reference."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from tests.parts import bracket, pocket, random_convex, random_star

from partfeeder.errors import InvalidInput, NoDesignExists
from partfeeder.feeders.fences import layout as LA
from partfeeder.feeders.fences import tradeoff as T
from partfeeder.feeders.fences.layout import (
    EXACT_BAND,
    BeltLayout,
    LayoutWidths,
    PlacedFence,
    _below,
    _below_is_zero,
    _face_polyline,
    _ro,
    contact_ranges,
    layout_widths,
    part_widths,
    tip_curve,
)
from partfeeder.feeders.fences.model import MEASURED_EXIT_ANGLES
from partfeeder.geometry import Part
from partfeeder.geometry.random import random_convex_part
from partfeeder.io.parts import example_part

PI = math.pi


def _former_outline(poly: NDArray[np.float64], side: str, thickness: float,
                    width: float) -> object:
    """The former plate polygon, verbatim: rebuilt from the outline's points."""
    f = PlacedFence(side, -0.5 if side == "left" else 0.5, 0.0, 0.0, 0.0, 0.0, "", 0.0, poly)
    return shapely.Polygon(f.outline(thickness, width))


def _former_separate(local: NDArray[np.float64], pos: float, side: str, outlines: list[object],
              thickness: float, gap: float, width: float) -> tuple[float, object | None]:
    """The former plate separation, verbatim: every earlier plate built."""
    import shapely

    arr = np.asarray(outlines, dtype=object)
    boxes = shapely.bounds(arr) if len(outlines) else np.zeros((0, 4))
    seen: dict[float, object] = {}
    first: list[tuple[float, NDArray[np.float64]]] = []
    band = EXACT_BAND * gap

    def exact(p: float) -> object:
        o = _former_outline(local + np.array([0.0, p]), side, thickness, width)
        seen[p] = o
        if not first:
            first.append((p, shapely.get_coordinates(o)))
        return o

    def check(o: object, slack: float) -> tuple[bool, bool]:
        """(keeps the gap, a distance within ``slack`` of it)"""
        # plates whose bounding boxes are gap apart keep the gap: only the
        # others need the exact distance
        b = shapely.bounds(o)
        dx = np.maximum(0.0, np.maximum(boxes[:, 0] - b[2], b[0] - boxes[:, 2]))
        dy = np.maximum(0.0, np.maximum(boxes[:, 1] - b[3], b[1] - boxes[:, 3]))
        box = np.hypot(dx, dy)
        d = shapely.distance(o, arr[box < gap + slack])
        close = bool(np.any(np.abs(box - gap) <= slack) or np.any(np.abs(d - gap) <= slack))
        return bool(np.all(d >= gap)), close

    def ok(p: float) -> bool:
        if not first:
            return check(exact(p), 0.0)[0]
        p0, xy = first[0]
        moved = shapely.polygons(xy + np.array([0.0, p - p0]))
        good, close = check(moved, band)
        return check(exact(p), 0.0)[0] if close else good

    if not outlines:
        return pos, None
    if ok(pos):
        return pos, seen[pos]
    step = max(gap, thickness)
    bad = pos
    good = pos - step
    while not ok(good):
        bad, step = good, 2 * step
        good = bad - step
    while bad - good > 0.01 * max(gap, thickness):
        mid = 0.5 * (bad + good)
        if ok(mid):
            good = mid
        else:
            bad = mid
    return good, seen.get(good)


def _former_place(lw: LayoutWidths) -> BeltLayout:
    """The former placement, verbatim: every fence's plate built."""
    sides, angles, exits, tips, widths, X = (lw.sides, lw.angles, lw.exits, lw.tips,
                                             lw.widths, lw.X)
    w_min, W, rho, w_hi, diam = lw.min_belt_width, lw.belt_width, lw.rho, lw.w_hi, lw.diam
    c, entry, th, K, P, face_reserve, tip = (lw.c, lw.entry, lw.th, lw.K, lw.P,
                                             lw.face_reserve, lw.tip)

    placed: list[list[object]] = []
    polys: list[NDArray[np.float64]] = []
    outlines: list[object] = []
    boxes: list[tuple[float, float, float, float]] = []  # (min x, min y, max x, max y) of polys
    y_exit_prev = 0.0
    band_prev: tuple[float, float] = (0.0, entry) if sides[0] == "left" else (W - entry, W)
    for k, (s, a) in enumerate(zip(sides, angles, strict=True)):
        rmin = tips[k][1]
        # polyline with mount at y = 0, then shifted to its position
        local, sgn, L = _face_polyline(s, a, tips[k][0], X[k], W)
        ca, sa = math.cos(a), abs(math.sin(a))
        outline = None
        if k == 0:
            pos = 0.0
        else:
            lo_b, hi_b = band_prev
            near = lo_b if s == "left" else W - hi_b  # band side nearest this rail
            pos = y_exit_prev - diam - c + max(near, 0.0) * sa / ca
            cand = local + np.array([0.0, pos])
            # only plates not already above it and sharing abscissae can
            # push it down (_below is 0 for the others)
            bb = np.asarray(boxes)
            near = np.flatnonzero((bb[:, 1] < cand[:, 1].max()) & (bb[:, 2] >= cand[:, 0].min())  # type: ignore[assignment]
                                  & (bb[:, 0] <= cand[:, 0].max()))
            drop = max((_below(polys[i], cand) for i in near), default=0.0)  # type: ignore[attr-defined]
            if drop > 0:
                pos -= drop + c
            pos, outline = _former_separate(local, pos, s, outlines, th, c, W)
        poly = local + np.array([0.0, pos])
        # the outline the last check built at this mount is the plate's
        outlines.append(_former_outline(poly, s, th, W) if outline is None else outline)
        polys.append(poly)
        boxes.append((*poly.min(axis=0), *poly.max(axis=0)))
        placed.append([s, a, pos, L, rmin, poly])
        y_exit_prev = float(poly[-1, 1])
        xe = float(poly[-1, 0])
        band_prev = (xe, xe + widths[k]) if s == "left" else (xe - widths[k], xe)

    entry_y = float(placed[0][2]) + c  # type: ignore[arg-type]  # entry zone above the first mount
    # the belt ends upstream at the end of the entry zone or behind the
    # highest fence plate, whichever is higher: a steep fence on the far rail
    # can be mounted upstream of the first fence (found on the bracket's most
    # robust design, whose 78.7° right fence stood beyond the belt's end)
    top = max(entry_y + diam, max(float(np.asarray(o.bounds)[3])  # type: ignore[attr-defined]
                                  for o in outlines) + c)
    bottom = y_exit_prev - diam - c
    shift = -bottom
    out = []
    for s, a, pos, L, rmin, poly in placed:  # type: ignore[assignment]
        pp = np.asarray(poly) + np.array([0.0, shift])
        out.append(PlacedFence(side=str(s), angle=float(a), position=float(pos) + shift,  # type: ignore[arg-type]
                               length=float(L), tip_radius=float(rmin),  # type: ignore[arg-type]
                               exit_angle=exits[str(s)], tip=tip, tip_scale=float(K),
                               points=_ro(pp)))
    return BeltLayout(
        belt_width=float(W),
        belt_length=float(top + shift),
        min_belt_width=float(w_min),
        fences=tuple(out),
        entry_width=float(entry),
        entry_y=float(entry_y + shift),
        part_radius=float(rho),
        part_width=float(w_hi),
        clearance=float(c),
        settle_push=float(P),
        thickness=float(th),
        face_reserve=float(face_reserve),
    )



def _same(a: BeltLayout, b: BeltLayout) -> None:
    """The two layouts are equal to the bit (every JSON field and polyline)."""
    assert a.to_dict() == b.to_dict()
    assert (a.belt_length, a.entry_y) == (b.belt_length, b.entry_y)
    for f, g in zip(a.fences, b.fences, strict=True):
        assert np.array_equal(f.points, g.points)


def _compare(lw: LayoutWidths, counts: dict[str, int]) -> None:
    built: list[int] = []
    real = LA._outline

    def counting(*args: Any) -> Any:
        built.append(1)
        return real(*args)

    LA._outline = counting  # type: ignore[assignment]
    try:
        new = lw.place()
    finally:
        LA._outline = real  # type: ignore[assignment]
    _same(new, _former_place(lw))
    counts["layouts"] += 1
    counts["fences"] += len(lw.sides)
    counts["plates"] += len(built)


def _candidates(part: Part, model: Any, counts: dict[str, int],
                belt_width: float | None = None) -> None:
    try:
        cands = T.candidate_designs(part, model, belt_width=belt_width)
    except NoDesignExists:
        return
    for c in cands:
        if c.fits:
            _compare(c.widths, counts)
            # the widths found with the caches of the whole trade-off warm
            # (transitions, rotated hulls, tips) are those of cold caches
            LA._TRANSITIONS.clear()
            LA._ROTATED.clear()
            LA._tip.cache_clear()
            cold = T._widths(c.design, belt_width)
            assert (cold.widths, cold.X.tolist(), cold.min_belt_width, cold.belt_width) == (
                c.widths.widths, c.widths.X.tolist(), c.widths.min_belt_width,
                c.widths.belt_width)
            assert all(np.array_equal(a[0], b[0]) and a[1] == b[1]
                       for a, b in zip(cold.tips, c.widths.tips, strict=True))


def test_placement_is_the_former_one_on_the_tradeoff_candidates() -> None:
    counts = {"layouts": 0, "fences": 0, "plates": 0}
    models = [T.practical_model(), T.practical_model(0.3),
              T.practical_model(exit_angle=MEASURED_EXIT_ANGLES, tip_exit_angle=0.0)]
    for seed in range(20261217, 20261217 + 5):
        for model in models:
            _candidates(random_convex_part(20, seed), model, counts)
    for part in (example_part(), bracket(), pocket()):
        _candidates(part, models[0], counts)
        # a wider belt than the narrowest design needs (spare width shared out)
        w = T.candidate_designs(part, models[0])[0].widths.min_belt_width
        _candidates(part, models[0], counts, belt_width=1.4 * w)
    assert counts["layouts"] >= 40
    # most plates are never built, and some are (the certificates are used
    # and also refused)
    assert 0 < counts["plates"] < counts["fences"] / 2, counts


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), k=st.integers(1, 6), convex=st.booleans(),
       wide=st.sampled_from([None, 1.0, 1.3, 2.5]), steep=st.booleans())
def test_placement_is_the_former_one_on_random_designs(seed: int, k: int, convex: bool,
                                                       wide: float | None,
                                                       steep: bool) -> None:
    """Random parts and designs (steep fences on the far rail, which reach
    upstream of the first mount, and exit angles on both sides of the belt
    direction), at the smallest and wider belt widths."""
    rng = np.random.default_rng(seed)
    part = (random_convex if convex else random_star)(rng, int(rng.integers(4, 10)))
    design = []
    for _ in range(k):
        s = "left" if rng.random() < 0.5 else "right"
        a = float(rng.uniform(0.03, 0.49 if steep else 0.4)) * PI
        design.append((s, -a if s == "left" else a))
    e = float(rng.uniform(-0.02, 0.02))
    try:
        lw = layout_widths(part, design, exit_angle=e)
        if wide is not None:
            lw = layout_widths(part, design, exit_angle=e, belt_width=wide * lw.min_belt_width)
    except InvalidInput:
        return
    counts = {"layouts": 0, "fences": 0, "plates": 0}
    _compare(lw, counts)


def _monotone(rng: np.random.Generator, n: int) -> np.ndarray:
    x = np.cumsum(rng.uniform(0.05, 1.0, n)) + rng.uniform(-3.0, 3.0)
    y = np.cumsum(rng.normal(0.0, 1.0, n)) + rng.uniform(-2.0, 2.0)
    return np.stack([x, y], axis=1)


def test_below_certificate_never_hides_a_drop() -> None:
    """Random monotone polylines, one moved along y: where the certificate
    says ``_below`` is 0, it is; and it says so for most pairs that do not
    cross, while pairs apart that need a drop occur (so a certificate that
    ignored which one is above would fail here)."""
    rng = np.random.default_rng(7)
    said = zero_apart = drop_apart = 0
    for _ in range(600):
        up = _monotone(rng, int(rng.integers(2, 12)))
        lo = _monotone(rng, int(rng.integers(2, 12))) + np.array([0.0, rng.uniform(-9, 9)])
        box = (float(up[:, 0].min()), float(up[:, 1].min()),
               float(up[:, 0].max()), float(up[:, 1].max()))
        d = float(shapely.distance(shapely.linestrings(up), shapely.linestrings(lo)))
        need = _below(up, lo)
        shared = min(up[-1, 0], lo[-1, 0]) > max(up[0, 0], lo[0, 0])
        if _below_is_zero(up, box, lo, d, 1e-9):
            assert need == 0.0
            said += 1
        if d > 1e-6 and shared:
            zero_apart += need == 0.0
            drop_apart += need > 0.0
    assert said == zero_apart > 50 and drop_apart > 50, (said, zero_apart, drop_apart)


def _former_tip_curve(
    gamma0: float,
    gamma_exit: float,
    scale: float,
    *,
    kind: str = "tractrix",
    tip_end: float = LA.TIP_END,
    n: int = 48,
) -> tuple[NDArray[np.float64], float]:
    """The former tip polyline, verbatim (pieces stacked and concatenated)."""
    if not gamma0 > gamma_exit:
        raise InvalidInput("a fence tip must turn towards the belt direction (gamma0 > exit)")
    if scale <= 0:
        raise InvalidInput("the tip scale must be positive")
    if kind == "circular":
        g = np.linspace(gamma0, gamma_exit, n)
        g[-2] = gamma_exit + 0.01 * (gamma0 - gamma_exit) / n
        u = scale * (np.cos(g) - math.cos(gamma0))
        w = scale * (math.sin(gamma0) - np.sin(g))
        return np.stack([u, w], axis=1), float(scale)
    if kind != "tractrix":
        raise InvalidInput(f"unknown tip kind {kind!r} (tractrix or circular)")
    gm = min(max(tip_end, gamma_exit), gamma0)
    pts = [np.zeros((1, 2))]
    if gm < gamma0:
        # parametrise by s = ln tan(g/2) (uniform in downstream distance)
        s0, s1 = math.log(math.tan(gamma0 / 2)), math.log(math.tan(gm / 2))
        s = np.linspace(s0, s1, max(2, (2 * n) // 3))
        # a short last chord, so the polyline ends along the end tangent
        s = np.insert(s, len(s) - 1, s1 - 0.01 * (s1 - s0) / len(s))
        g = 2 * np.arctan(np.exp(s))
        u = scale * (math.sin(gamma0) - np.sin(g))
        w = scale * (s[0] - s + math.cos(gamma0) - np.cos(g))
        pts.append(np.stack([u, w], axis=1)[1:])
    end = pts[-1][-1]
    radius = scale / math.tan(gm) if gm < LA.HALF_PI else scale
    if gamma_exit < gm:
        R = radius
        g = np.linspace(gm, gamma_exit, max(2, n - len(np.concatenate(pts))))[1:]
        g = np.insert(g, len(g) - 1, gamma_exit + 0.005 * (gm - gamma_exit))
        u = end[0] + R * (np.cos(g) - math.cos(gm))
        w = end[1] + R * (math.sin(gm) - np.sin(g))
        pts.append(np.stack([u, w], axis=1))
    min_r = scale / math.tan(gamma0) if gamma0 < LA.HALF_PI else scale
    return np.concatenate(pts), float(min(min_r, radius))



@settings(max_examples=300, deadline=None)
@given(g0=st.floats(0.01, LA.HALF_PI), frac=st.floats(0.0, 1.0), scale=st.floats(0.1, 50.0),
       tip_end=st.sampled_from([LA.TIP_END, 0.05, 1.0]), n=st.sampled_from([48, 48, 10, 3, 100]),
       kind=st.sampled_from(["tractrix", "tractrix", "circular"]),
       exit_=st.sampled_from([None, 0.0, 0.004, -0.004, 0.03]))
def test_tip_curve_is_the_former_one(g0: float, frac: float, scale: float, tip_end: float,
                                     n: int, kind: str, exit_: float | None) -> None:
    """The tip written into one array is the former stacked one, to the bit."""
    ge = exit_ if exit_ is not None else -0.5 + frac * (g0 + 0.5)
    if not g0 > ge:
        return
    a, ra = _former_tip_curve(g0, ge, scale, kind=kind, tip_end=tip_end, n=n)
    b, rb = tip_curve(g0, ge, scale, kind=kind, tip_end=tip_end, n=n)
    assert a.shape == b.shape and a.tobytes() == b.tobytes() and ra == rb


_FORMER_ROTATED: dict[tuple[bytes, float], Any] = {}


def _former_contact_ranges(
    part: Part,
    sides: Sequence[str],
    angles: Sequence[float],
    possible: Sequence[Sequence[float]],
    period: float,
    exits: dict[str, float],
) -> tuple[list[float], list[tuple[float, float] | None]]:
    """The former contact ranges, verbatim (one orientation at a time)."""
    h = np.asarray(part.hull, dtype=np.float64) - np.asarray(part.center_of_mass)
    diam = part_widths(part)[2]
    hkey = h.tobytes()
    if len(_FORMER_ROTATED) > 4096:
        _FORMER_ROTATED.clear()
    q = max(1, int(round(2 * math.pi / period)))
    widths: list[float] = []
    contact: list[tuple[float, float] | None] = [None]
    for i, side in enumerate(sides):
        N = (0.0 if side == "left" else math.pi) + exits[side]
        nxt = i + 1 < len(sides)
        if nxt:
            a = angles[i + 1]
            n = np.array([-math.sin(a), math.cos(a)])
        w = 0.0
        lo, hi = math.inf, -math.inf
        for s0 in possible[i]:
            for j in range(q):
                psi = N - (float(s0) + j * period)
                rot = _FORMER_ROTATED.get((hkey, psi))
                if rot is None:
                    c, sn = math.cos(psi), math.sin(psi)
                    P = h @ np.array([[c, sn], [-sn, c]])
                    x = P[:, 0]
                    rot = _FORMER_ROTATED[(hkey, psi)] = (P, x, float(x.min()), float(x.max()))
                P, x, x_lo, x_hi = rot
                w = max(w, x_hi - x_lo)
                if nxt:
                    d = P @ n
                    near = x[d <= d.min() + LA.CONTACT_SLACK * diam]
                    t = near - x_lo if side == "left" else x_hi - near
                    lo, hi = min(lo, float(t.min())), max(hi, float(t.max()))
        widths.append(w if possible[i] else part_widths(part)[1])
        if nxt:
            contact.append((lo, hi) if lo <= hi else None)
    return widths, contact


#: the part's hull rotated to an exit orientation (contact_ranges), by hull and angle


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 10_000), k=st.integers(1, 6), convex=st.booleans(),
       q=st.sampled_from([1, 1, 2, 3, 4]), e=st.sampled_from([0.0, 0.004, -0.02]))
def test_contact_ranges_are_the_former_ones(seed: int, k: int, convex: bool, q: int,
                                            e: float) -> None:
    """All exit orientations of a transition at once (stacked hulls) give the
    former one-at-a-time widths and contact ranges, to the bit, with warm
    and cold caches."""
    rng = np.random.default_rng(seed)
    part = (random_convex if convex else random_star)(rng, int(rng.integers(3, 14)))
    sides, angles = [], []
    for _ in range(k):
        s = "left" if rng.random() < 0.5 else "right"
        a = float(rng.uniform(0.03, 0.47)) * PI
        sides.append(s)
        angles.append(-a if s == "left" else a)
    period = 2 * PI / q
    pool = [float(x) for x in rng.uniform(0, period, 6)]
    possible = [[pool[j] for j in rng.choice(6, int(rng.integers(0, 5)), replace=False)]
                for _ in range(k)]
    exits = {"left": e, "right": -e}
    for _ in range(2):
        assert contact_ranges(part, sides, angles, possible, period, exits) == \
            _former_contact_ranges(part, sides, angles, possible, period, exits)
        LA._TRANSITIONS.clear()
        LA._EXIT_HULLS.clear()


@settings(max_examples=400, deadline=None)
@given(g0=st.floats(0.005, LA.HALF_PI), frac=st.floats(0.0, 1.0), scale=st.floats(0.01, 500.0),
       tip_end=st.sampled_from([LA.TIP_END, 0.05, 1.0, 0.0, 2.0, 1e-6]),
       kind=st.sampled_from(["tractrix", "tractrix", "circular"]),
       exit_=st.sampled_from([None, 0.0, 0.004, -0.004, 0.03, -0.3]))
def test_tip_end_is_the_tip_curves_last_point(g0: float, frac: float, scale: float,
                                              tip_end: float, kind: str,
                                              exit_: float | None) -> None:
    """The widths take a tip's reach from ``_tip_end`` (one-element arrays)
    instead of building the tip: the last point of :func:`tip_curve`, to the
    bit, and the same errors."""
    ge = exit_ if exit_ is not None else -0.5 + frac * (g0 + 0.5)
    try:
        pts, _ = tip_curve(g0, ge, scale, kind=kind, tip_end=tip_end)
    except InvalidInput as exc:
        with pytest.raises(InvalidInput, match=re.escape(str(exc))):
            LA._tip_end(g0, ge, scale, kind, tip_end)
        return
    u = LA._tip_end(g0, ge, scale, kind, tip_end)
    assert type(u) is float and u == float(pts[-1, 0])
    assert np.float64(u).tobytes() == pts[-1, 0].tobytes()


def test_widths_place_their_tips_and_ends_when_asked() -> None:
    """Tips and tip ends, built when first asked for, are those of building
    them at once: the former ``_solve_exits`` stages in one call and
    :func:`tip_curve` of each fence."""
    for seed in range(30):
        part = random_convex_part(20, 20261217 + seed)
        try:
            cands = T.candidate_designs(part, T.practical_model())
        except NoDesignExists:
            continue
        for c in cands:
            if not c.fits:
                continue
            lw = c.widths
            d = c.design
            X, w_min = LA._solve_exits(
                lw.sides, [lw.P * abs(math.sin(a))
                           + lw.face_reserve * lw.diam * math.cos(a) + float(t[0][-1, 0])
                           for a, t in zip(lw.angles, lw.tips, strict=True)],
                lw.widths, lw.c, lw.entry, None,
                LA.contact_ranges(d.part, lw.sides, lw.angles, [f.possible for f in d.fences],
                                  d.period, lw.exits)[1])
            assert X.tobytes() == lw.X.tobytes() and w_min == lw.min_belt_width
            for a, (pts, r) in zip(lw.tip_args, lw.tips, strict=True):
                p2, r2 = tip_curve(*a[:3], kind=a[3], tip_end=a[4])
                assert pts.tobytes() == p2.tobytes() and r == r2
