"""Design of rectilinear traps with the feeding property (spec 6.3.1-6.3.4).

All rectilinear designs rest on one characterisation, a restatement of
Lemmas 6.2/6.3: a part is unsafe at a placement iff some closed half-plane
``K`` whose boundary passes through the centre of mass ``c`` has
``P ∩ K`` inside the open cut-out.  (``c`` is outside ``CH(S)`` iff an open
half-plane through ``c`` holds all of ``S``, i.e. its complement ``K`` meets
no supported point.)  For a cut-out that is a box in ``y`` and free to slide
along ``x`` only the bounding box of ``P ∩ K`` matters: with ``K`` bounded by
the line through ``c`` with normal angle ``theta``,

* ``Ymin(theta)``, ``Ymax(theta)``: lowest and highest point of ``P ∩ K``;
* ``Xw(theta)``: its extent along the track.

Then, for a part in one stable orientation:

* balcony (removed ``y > mu``): fed iff ``mu >= max Ymin`` -- the critical
  balcony width, ``c_y = delta(sigma)`` for convex parts (Theorem 6.11);
* reverse balcony (removed ``y < nu``): fed iff ``nu <= min Ymax``;
* gap of length ``gamma``: fed iff ``gamma <= min Xw`` (the critical gap
  length of Theorem 6.13; both unsafe types of Fig. 6.7 are half-planes);
* canyon ``(mu, nu)``: rejected iff some ``theta`` has ``mu < Ymin`` and
  ``nu > Ymax`` -- the region above the *border* of Fig. 6.11;
* slot ``(mu, nu, gamma)``: rejected iff some ``theta`` has ``mu < Ymin``,
  ``nu > Ymax`` and ``gamma > Xw``.

The three functions are piecewise smooth in ``theta`` with breakpoints where
the line through ``c`` meets a vertex; the one-parameter critical values are
found per piece (dense samples, then bounded Brent refinement), and the
two- and three-parameter regions are the staircases of the sampled curve
(``SAMPLES_PER_PIECE`` samples per piece plus every breakpoint).  Every design
is then re-verified by the exact analysis of :mod:`partfeeder.traps.analysis`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.errors import InternalCheckFailed, InvalidInput, NoDesignExists
from partfeeder.geometry.part import Part
from partfeeder.tolerance import DEFAULT_TOLERANCE, ROUNDING, Tolerance
from partfeeder.traps.analysis import TrapVerdict, analyse
from partfeeder.traps.model import (
    PlacedPart,
    Trap,
    check_track_width,
    default_track_width,
    stable_placements,
)

__all__ = [
    "KINDS",
    "HalfPlaneCurve",
    "halfplane_curve",
    "critical_balcony_width",
    "critical_reverse_width",
    "critical_gap_length",
    "trap_from_parameters",
    "TrapDesign",
    "design_trap",
    "evaluate",
    "SAMPLES_PER_PIECE",
    "predicted_fed",
    "split_interval",
]

KINDS = ("balcony", "reverse-balcony", "balcony-pair", "gap", "canyon", "slot", "polygon")

#: samples of the half-plane curve per piece between breakpoints
SAMPLES_PER_PIECE = 24

TWO_PI = 2 * math.pi


# ------------------------------------------------------------ half-planes
def bbox_of_cap(pp: PlacedPart, theta: NDArray[np.float64]) -> NDArray[np.float64]:
    """Bounding boxes ``(xmin, xmax, ymin, ymax)`` of ``P ∩ K(theta)``, where
    ``K(theta) = {p : u . (p - c) <= 0}``, ``u = (cos theta, sin theta)``;
    shape ``(len(theta), 4)``, in track coordinates at placement 0."""
    th = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    P = np.asarray(pp.vertices) - pp.com
    u = np.stack([np.cos(th), np.sin(th)], axis=1)
    s = u @ P.T  # (U, n)
    inK = s <= 0
    big = np.inf
    xs = np.where(inK, P[None, :, 0], np.nan)
    ys = np.where(inK, P[None, :, 1], np.nan)
    s2 = np.roll(s, -1, axis=1)
    cross = (s * s2) < 0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(cross, s / (s - s2), np.nan)
    P2 = np.roll(P, -1, axis=0)
    cx = P[None, :, 0] + t * (P2 - P)[None, :, 0]
    cy = P[None, :, 1] + t * (P2 - P)[None, :, 1]
    X = np.concatenate([xs, cx], axis=1)
    Y = np.concatenate([ys, cy], axis=1)
    with np.errstate(all="ignore"):
        out = np.stack([np.nanmin(np.where(np.isnan(X), big, X), axis=1),
                        np.nanmax(np.where(np.isnan(X), -big, X), axis=1),
                        np.nanmin(np.where(np.isnan(Y), big, Y), axis=1),
                        np.nanmax(np.where(np.isnan(Y), -big, Y), axis=1)], axis=1)
    out[:, 2:] += pp.com[1]
    return out


def breakpoints(pp: PlacedPart) -> NDArray[np.float64]:
    """Normal angles of the lines through ``c`` that meet a vertex, plus the
    axis directions, sorted in ``[0, 2*pi)``."""
    P = np.asarray(pp.vertices) - pp.com
    a = np.arctan2(P[:, 1], P[:, 0])
    b = np.concatenate([a + math.pi / 2, a - math.pi / 2, np.arange(4) * math.pi / 2])
    return np.unique(np.mod(b, TWO_PI))


@dataclass(frozen=True)
class HalfPlaneCurve:
    """Samples of ``theta -> (Xw, Ymin, Ymax)`` for one orientation."""

    theta: NDArray[np.float64]
    xw: NDArray[np.float64]
    ymin: NDArray[np.float64]
    ymax: NDArray[np.float64]


def halfplane_curve(pp: PlacedPart, per_piece: int = SAMPLES_PER_PIECE) -> HalfPlaneCurve:
    """Sample the half-plane curve at every breakpoint and ``per_piece``
    interior points of every piece."""
    b = breakpoints(pp)
    nxt = np.append(b[1:], b[0] + TWO_PI)
    f = (np.arange(1, per_piece + 1) / (per_piece + 1))[None, :]
    inner = (b[:, None] + f * (nxt - b)[:, None]).ravel()
    th = np.concatenate([b, inner])
    bb = bbox_of_cap(pp, th)
    return HalfPlaneCurve(th, bb[:, 1] - bb[:, 0], bb[:, 2], bb[:, 3])


def _refine(pp: PlacedPart, fn: Any, tol: Tolerance) -> float:
    """Minimum over theta of ``fn(bbox)`` (piecewise smooth): samples, then
    bounded Brent refinement in the pieces around the best sample."""
    from scipy.optimize import minimize_scalar

    b = breakpoints(pp)
    nxt = np.append(b[1:], b[0] + TWO_PI)
    c = halfplane_curve(pp)
    vals = fn(bbox_of_cap(pp, c.theta))
    best = float(np.min(vals))
    k0 = int(np.argmin(vals))
    t0 = float(c.theta[k0])
    for lo, hi in zip(b, nxt, strict=True):
        lo_, hi_ = float(lo), float(hi)
        d = min((t0 - lo_) % TWO_PI, (lo_ - t0) % TWO_PI, (t0 - hi_) % TWO_PI,
                (hi_ - t0) % TWO_PI)
        if d > (hi_ - lo_) + ROUNDING and not (lo_ <= t0 <= hi_):
            continue
        r = minimize_scalar(lambda t: float(fn(bbox_of_cap(pp, np.array([t])))[0]),
                            bounds=(lo_, hi_), method="bounded",
                            options={"xatol": tol.angle})
        best = min(best, float(r.fun))
    return best


def critical_balcony_width(pp: PlacedPart, tol: Tolerance = DEFAULT_TOLERANCE) -> float:
    """Smallest balcony width that feeds ``pp`` (spec 6.3.1): ``max Ymin``;
    equals ``c_y`` (the radius) for convex parts.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> pp = PlacedPart.of(Part.from_vertices([[0, 0], [4, 0], [4, 2], [0, 2]]), math.pi / 2)
    >>> round(critical_balcony_width(pp), 9)
    1.0
    """
    return -_refine(pp, lambda bb: -bb[:, 2], tol)


def critical_reverse_width(pp: PlacedPart, tol: Tolerance = DEFAULT_TOLERANCE) -> float:
    """Largest reverse-balcony width that feeds ``pp`` (spec 6.3.1): ``min Ymax``."""
    return _refine(pp, lambda bb: bb[:, 3], tol)


def critical_gap_length(pp: PlacedPart, tol: Tolerance = DEFAULT_TOLERANCE) -> float:
    """Critical gap length (spec 6.3.2, Lemma 6.12): the longest gap that feeds
    ``pp``, ``min Xw``.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> pp = PlacedPart.of(Part.from_vertices([[0, 0], [4, 0], [4, 2], [0, 2]]), math.pi / 2)
    >>> round(critical_gap_length(pp), 9)
    2.0
    """
    return _refine(pp, lambda bb: bb[:, 1] - bb[:, 0], tol)


def predicted_fed(curve: HalfPlaneCurve, kind: str, parameters: dict[str, Any]) -> bool:
    """Fed or rejected as predicted by the half-plane curve (module docstring)
    for a balcony, reverse balcony, gap, canyon or slot."""
    p = parameters
    if kind == "balcony":
        return not bool(np.any(curve.ymin > p["width"]))
    if kind == "reverse-balcony":
        return not bool(np.any(curve.ymax < p["width"]))
    if kind == "gap":
        return not bool(np.any(curve.xw < p["length"]))
    rej = (curve.ymin > p["lower"]) & (curve.ymax < p["upper"])
    if kind == "slot":
        rej &= curve.xw < p["length"]
    elif kind != "canyon":
        raise InvalidInput(f"no half-plane prediction for trap kind {kind!r}")
    return not bool(np.any(rej))


# ------------------------------------------------------------ trap shapes
def _long(placements: list[PlacedPart]) -> float:
    """A cut-out length that exceeds every orientation's extent along x."""
    return 2.0 * max(p.x_range[1] - p.x_range[0] for p in placements) + 1.0


def trap_from_parameters(kind: str, parameters: dict[str, Any], track_width: float,
                         length: float) -> Trap:
    """The cut-out of a rectilinear trap (docs/formats.md parameter names), starting
    at ``x = 0``; ``length`` is the length of balconies and canyons.

    Examples
    --------
    >>> t = trap_from_parameters("gap", {"length": 2.0}, 10.0, 50.0)
    >>> t.polygons[0][:, 0].tolist()
    [0.0, 2.0, 2.0, 0.0]
    """
    W, L = float(track_width), float(length)

    def box(x0: float, x1: float, y0: float, y1: float) -> list[list[float]]:
        return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]

    try:
        if kind == "balcony":
            polys = [box(0, L, float(parameters["width"]), W)]
        elif kind == "reverse-balcony":
            polys = [box(0, L, 0.0, float(parameters["width"]))]
        elif kind == "balcony-pair":
            mu = float(parameters["balcony"]["width"])
            nu = float(parameters["reverse_balcony"]["width"])
            polys = [box(0, L, mu, W), box(1.5 * L, 2.5 * L, 0.0, nu)]
        elif kind == "gap":
            polys = [box(0, float(parameters["length"]), 0.0, W)]
        elif kind == "canyon":
            polys = [box(0, L, float(parameters["lower"]), float(parameters["upper"]))]
        elif kind == "slot":
            polys = [box(0, float(parameters["length"]), float(parameters["lower"]),
                         float(parameters["upper"]))]
        elif kind == "polygon":
            polys = [parameters["vertices"]]
        else:
            raise InvalidInput(f"unknown trap kind {kind!r}; use one of {', '.join(KINDS)}")
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidInput(f"{kind} trap parameters are missing or malformed: {exc}") from exc
    return Trap.from_polygons(polys, kind=kind, parameters=parameters, track_width=W)


# ------------------------------------------------------------ regions
def _boxes_union(boxes: list[tuple[float, float, float, float]]) -> Any:
    import shapely

    if not boxes:
        return shapely.Polygon()
    return shapely.union_all(shapely.box(*zip(*boxes, strict=True)))


def _quadrants(curve: HalfPlaneCurve, lo: float, hi: float,
               mask: NDArray[np.bool_] | None = None) -> Any:
    """Union of rejected quadrants ``{mu < Ymin, nu > Ymax}`` (clipped)."""
    m = np.isfinite(curve.ymin) & np.isfinite(curve.ymax)
    if mask is not None:
        m &= mask
    a, b = curve.ymin[m], curve.ymax[m]
    # keep the Pareto staircase: quadrant (a, b) is covered by (a', b') when
    # a' >= a and b' <= b
    order = np.lexsort((b, -a))
    keep: list[tuple[float, float, float, float]] = []
    run = math.inf
    for k in order:
        if b[k] < run and lo < a[k] and b[k] < hi:
            keep.append((lo, float(b[k]), float(a[k]), hi))
            run = float(b[k])
    return _boxes_union(keep)


def _polygonal(g: Any) -> Any:
    """Only the 2-D parts of a shapely result (drops stray points and lines)."""
    import shapely

    if g.is_empty:
        return shapely.Polygon()
    if g.geom_type in ("Polygon", "MultiPolygon"):
        return g
    parts = [x for x in getattr(g, "geoms", []) if x.geom_type in ("Polygon", "MultiPolygon")]
    return shapely.union_all(parts) if parts else shapely.Polygon()


def _op(a: Any, b: Any, how: str) -> Any:
    """Robust polygon boolean (retries on a snapped grid if GEOS fails)."""
    import shapely

    f = shapely.intersection if how == "and" else shapely.difference
    try:
        return _polygonal(f(a, b))
    except shapely.errors.GEOSException:
        rel = DEFAULT_TOLERANCE.length
        g = rel * max(1.0, *a.bounds[2:], *b.bounds[2:]) if not (a.is_empty or b.is_empty) \
            else rel
        return _polygonal(f(shapely.set_precision(a, g), shapely.set_precision(b, g),
                            grid_size=g))


def _best_point(region: Any) -> tuple[tuple[float, float], float]:
    """Point of the region farthest from its boundary, and that distance."""
    from shapely.ops import polylabel

    best, r = (math.nan, math.nan), -1.0
    for g in getattr(region, "geoms", [region]):
        if g.is_empty or g.geom_type != "Polygon" or g.area <= 0:
            continue
        p = polylabel(g, tolerance=max(DEFAULT_TOLERANCE.length, math.sqrt(g.area) * 1e-4))
        d = float(g.exterior.distance(p))
        for h in g.interiors:
            d = min(d, float(h.distance(p)))
        if d > r:
            best, r = (float(p.x), float(p.y)), d
    return best, r


def _polys_json(region: Any) -> list[list[list[float]]]:
    out = []
    for g in getattr(region, "geoms", [region]):
        if g.geom_type == "Polygon" and not g.is_empty and g.area > 0:
            g = g.simplify(0)
            out.append([[float(x), float(y)] for x, y in list(g.exterior.coords)[:-1]])
    return out


# ------------------------------------------------------------ designs
@dataclass(frozen=True)
class TrapDesign:
    """A designed (or given) trap and its exact verdicts for every orientation.

    Attributes
    ----------
    part : Part
    kind : str
    trap : Trap
    parameters : dict
        docs/formats.md names (``width``, ``length``, ``lower``, ``upper``, ...).
    placements : list of PlacedPart
        The stable orientations in ``[0, period)``.
    period : float
    verdicts : list of TrapVerdict
        The exact analysis of every orientation (spec 6.2).
    fed_orientation : float or None
        The one orientation fed (``None`` when not exactly one is fed).
    region : dict
        The feasible parameter region of the kind for ``fed_orientation``.
    margin : float
        Distance of the chosen parameters to the region's boundary.
    critical : dict
        Per orientation critical parameters (balcony/gap), when defined.
    physical : dict
        One-parameter kinds designed with ``physical=True``: the margins on
        the fed and the reject side of the feasible interval, the margins the
        vibrating track needs there
        (:func:`partfeeder.physics.track.trap_margin_needs`) and whether both
        are met (``satisfied``).
    """

    part: Part
    kind: str
    trap: Trap
    parameters: dict[str, Any]
    placements: list[PlacedPart]
    period: float
    verdicts: list[TrapVerdict]
    fed_orientation: float | None
    region: dict[str, Any] = field(default_factory=dict)
    margin: float = math.nan
    critical: dict[str, Any] = field(default_factory=dict)
    physical: dict[str, Any] = field(default_factory=dict)

    @property
    def track_width(self) -> float:
        return self.trap.track_width

    @property
    def fed(self) -> list[float]:
        return [v.orientation for v in self.verdicts if v.fed]

    @property
    def verified(self) -> bool:
        """Exactly one orientation is fed, by the exact analysis."""
        return len(self.fed) == 1 and self.fed_orientation is not None and \
            DEFAULT_TOLERANCE.same_angle(self.fed[0], self.fed_orientation)


def evaluate(part: Part, trap: Trap, tol: Tolerance = DEFAULT_TOLERANCE,
             kind: str | None = None, parameters: dict[str, Any] | None = None,
             **extra: Any) -> TrapDesign:
    """Analyse a trap for every stable orientation of ``part`` (spec 6.2)."""
    pl, period = stable_placements(part, tol)
    check_track_width(pl, trap.track_width)
    verdicts = [analyse(p, trap, tol) for p in pl]
    fed = [v.orientation for v in verdicts if v.fed]
    return TrapDesign(part, kind or trap.kind, trap, dict(parameters or trap.parameters), pl,
                      period, verdicts, fed[0] if len(fed) == 1 else None, **extra)


def _no(kind: str, why: str) -> NoDesignExists:
    return NoDesignExists(f"no {kind} feeds exactly one stable orientation of this part: {why}")


def design_trap(part: Part, kind: str, track_width: float | None = None,
                tol: Tolerance = DEFAULT_TOLERANCE, *, seed: int = 0,
                vertices: int = 4, feed: float | None = None,
                physical: bool = True) -> TrapDesign:
    """Design a trap of ``kind`` with the feeding property (spec 6.3).

    Chooses the fed orientation (or uses ``feed``, a stable orientation in
    radians) and the parameters with the largest margin to the boundary of the
    feasible region, then re-verifies the design with the exact analysis.

    For balconies, reverse balconies and gaps with ``physical=True`` (the
    default: the design to build) the parameter is not the interval's
    midpoint but placed so that each side keeps the margin the vibrating
    track needs there (:func:`partfeeder.physics.track.trap_margin_needs`:
    the fed orientation must not fall while hopping; a rejected one must not
    be held by the railing or cross a gap before it falls), the surplus
    split evenly; when the interval is too short for both, it is split in
    proportion to the two needs and ``physical["satisfied"]`` is false
    (docs/traps.md, "Design rules on the track").  ``physical=False`` gives
    the midpoint of spec 6.3.

    Raises
    ------
    NoDesignExists
        No trap of that kind feeds exactly one orientation.
    InvalidInput
        Unknown kind or bad track width.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> r = Part.from_vertices([[0, 0], [4, 0], [4, 2], [0, 2]])
    >>> d = design_trap(r, "balcony", physical=False)
    >>> round(d.parameters["width"], 6), round(d.fed_orientation, 6), d.verified
    (1.5, 1.570796, True)
    >>> d = design_trap(r, "balcony")  # fed side keeps 0.2 x thickness 0.6 and half the rest
    >>> round(d.parameters["width"], 6), d.physical["satisfied"]
    (1.541657, True)
    """
    if kind not in KINDS:
        raise InvalidInput(f"unknown trap kind {kind!r}; use one of {', '.join(KINDS)}")
    W = default_track_width(part, tol) if track_width is None else float(track_width)
    pl, _ = stable_placements(part, tol)
    check_track_width(pl, W)
    if len(pl) < 2:
        raise _no(kind, "it has only one stable orientation up to symmetry, so any "
                  "trap that does not reject it feeds it")
    only = None if feed is None else _orientation_index(pl, float(feed))
    if kind == "polygon":
        from partfeeder.traps.polygonal import search_polygon_trap

        return search_polygon_trap(part, W, k=vertices, seed=seed, tol=tol, only=only)
    L = _long(pl)
    if kind in ("balcony", "reverse-balcony", "gap"):
        needs = None
        if physical:
            from partfeeder.physics.track import trap_margin_needs

            needs = trap_margin_needs(part, kind)
        return _design_1d(part, kind, pl, W, L, tol, only, needs)
    if kind in ("canyon", "balcony-pair"):
        return _design_2d(part, kind, pl, W, L, tol, only)
    return _design_slot(part, pl, W, L, tol, only=only)


def _orientation_index(pl: list[PlacedPart], feed: float) -> int:
    """Index of the stable orientation ``feed`` (radians), matched to within
    0.01 degrees (orientations printed with two decimals are found)."""
    for i, p in enumerate(pl):
        if abs(math.remainder(p.orientation - feed, TWO_PI)) <= math.radians(0.01):
            return i
    have = ", ".join(f"{math.degrees(p.orientation):.2f}°" for p in pl)
    raise InvalidInput(f"{math.degrees(feed):.2f}° is not a stable orientation of the part "
                       f"(stable orientations: {have})")


def _finish(part: Part, kind: str, params: dict[str, Any], W: float, L: float,
            want: float, region: dict[str, Any], margin: float, critical: dict[str, Any],
            tol: Tolerance, physical: dict[str, Any] | None = None) -> TrapDesign:
    trap = trap_from_parameters(kind, params, W, L)
    d = evaluate(part, trap, tol, kind=kind, parameters=params, region=region, margin=margin,
                 critical=critical, physical=dict(physical or {}))
    if not d.verified or not tol.same_angle(d.fed_orientation or 0.0, want):
        raise InternalCheckFailed(
            f"internal check failed: the {kind} design does not verify in the exact analysis "
            f"(fed: {[round(math.degrees(a), 2) for a in d.fed]}°) — please report this part")
    return d


def _design_1d(part: Part, kind: str, pl: list[PlacedPart], W: float, L: float,
               tol: Tolerance, only: int | None = None,
               needs: dict[str, float] | None = None) -> TrapDesign:
    eps = tol.length * max(1.0, W)
    if kind == "balcony":
        crit = np.array([critical_balcony_width(p, tol) for p in pl])
        order = np.argsort(crit)
        i, j = int(order[0]), int(order[1])
        lo, hi = float(crit[i]), float(crit[j])  # fed for mu in [lo, hi)
        hi = min(hi, W)
        name, key = "critical_widths", "width"
    elif kind == "reverse-balcony":
        crit = np.array([critical_reverse_width(p, tol) for p in pl])
        order = np.argsort(-crit)
        i, j = int(order[0]), int(order[1])
        lo, hi = max(float(crit[j]), 0.0), float(crit[i])  # fed for nu in (lo, hi]
        name, key = "critical_widths", "width"
    else:
        crit = np.array([critical_gap_length(p, tol) for p in pl])
        order = np.argsort(-crit)
        i, j = int(order[0]), int(order[1])
        lo, hi = float(crit[j]), float(crit[i])  # fed for gamma in (lo, hi]
        name, key = "critical_lengths", "length"
    critical = {name: [{"orientation": p.orientation, "value": float(c)}
                       for p, c in zip(pl, crit, strict=True)]}
    if hi - lo <= eps:
        what = {"balcony": "the smallest critical balcony width (radius)",
                "reverse-balcony": "the largest critical reverse-balcony width",
                "gap": "the largest critical gap length"}[kind]
        raise _no(kind, f"{what} {crit[i]:.6g} is shared by two orientations")
    if only is not None and only != i:
        raise _no(kind, f"a {kind} can only feed the orientation with the "
                  f"{'smallest' if kind == 'balcony' else 'largest'} critical "
                  f"{'length' if kind == 'gap' else 'width'}, "
                  f"{math.degrees(pl[i].orientation):.2f}°")
    val, margin = 0.5 * (lo + hi), 0.5 * (hi - lo)
    region = {"interval": [lo, hi], "closed": "left" if kind == "balcony" else "right"}
    phys: dict[str, Any] = {}
    if needs is not None:
        a_f, a_r, ok = split_interval(hi - lo, needs["fed"], needs["reject"])
        # the fed side is lo for a balcony (fed for mu >= lo), hi for the others
        val = lo + a_f if kind == "balcony" else hi - a_f
        margin = min(a_f, a_r)
        phys = {"fed_margin": a_f, "reject_margin": a_r, "fed_need": needs["fed"],
                "reject_need": needs["reject"], "satisfied": ok,
                "rule": "each side of the feasible interval keeps the margin the vibrating "
                        "track needs there (fed: static and dynamic margin; rejected: static "
                        "margin plus railing hold or crossing length)"}
    return _finish(part, kind, {key: val}, W, L, pl[i].orientation, region, margin,
                   critical, tol, phys)


def split_interval(width: float, fed_need: float, reject_need: float
                   ) -> tuple[float, float, bool]:
    """Split a feasible interval of ``width`` into the margins on the fed and
    the reject side: each side gets its need plus half the surplus, or, when
    the interval is too short, a share proportional to its need.  Returns
    ``(fed_margin, reject_margin, both_needs_met)``.

    Examples
    --------
    >>> split_interval(6.0, 2.0, 1.0)
    (3.5, 2.5, True)
    >>> split_interval(3.0, 4.0, 2.0)
    (2.0, 1.0, False)
    """
    f, r, w = max(0.0, float(fed_need)), max(0.0, float(reject_need)), float(width)
    if f + r <= w:
        extra = 0.5 * (w - f - r)
        return f + extra, r + extra, True
    if f + r <= 0:
        return 0.5 * w, 0.5 * w, True
    return w * f / (f + r), w * r / (f + r), False


def _design_2d(part: Part, kind: str, pl: list[PlacedPart], W: float, L: float,
               tol: Tolerance, only: int | None = None) -> TrapDesign:
    import shapely

    BIG = 4.0 * W + 1.0
    if kind == "canyon":
        dom = shapely.Polygon([(0, 0), (W, W), (0, W)])  # 0 <= mu < nu <= W
        rej = [_quadrants(halfplane_curve(p), -BIG, BIG) for p in pl]
        fed = [_op(dom, r, 'minus') for r in rej]
        rejd = [_op(dom, r, 'and') for r in rej]
        names = ("lower", "upper")
    else:
        dom = shapely.box(0.0, 0.0, W, W)  # (mu, nu)
        mus = [critical_balcony_width(p, tol) for p in pl]
        nus = [critical_reverse_width(p, tol) for p in pl]
        fed = [_op(dom, shapely.box(m, -BIG, BIG, n), 'and') for m, n in zip(mus, nus, strict=True)]
        rejd = [_op(dom, f, 'minus') for f in fed]
        names = ("balcony", "reverse_balcony")
    best: tuple[float, int, tuple[float, float], Any] | None = None
    for i in range(len(pl)) if only is None else [only]:
        reg = fed[i]
        for j in range(len(pl)):
            if j != i:
                reg = _op(reg, rejd[j], 'and')
        pt, r = _best_point(reg)
        if r > 0 and (best is None or r > best[0]):
            best = (r, i, pt, reg)
    if best is None or best[0] <= tol.length * max(1.0, W):
        raise _no(kind, "for every orientation, the parameters that feed it also feed "
                  "another orientation" if only is None else
                  f"every {kind} that feeds {math.degrees(pl[only].orientation):.2f}° also "
                  "feeds another orientation")
    r, i, (a, b), reg = best
    if kind == "canyon":
        params: dict[str, Any] = {"lower": a, "upper": b}
    else:
        params = {"balcony": {"width": a}, "reverse_balcony": {"width": b}}
    region = {"axes": list(names), "polygons": _polys_json(reg)}
    return _finish(part, kind, params, W, L, pl[i].orientation, region, r, {}, tol)


def _design_slot(part: Part, pl: list[PlacedPart], W: float, L: float,
                 tol: Tolerance, n_slabs: int = 32, only: int | None = None) -> TrapDesign:
    import shapely

    BIG = 4.0 * W + 1.0
    dom = shapely.Polygon([(0, 0), (W, W), (0, W)])
    curves = [halfplane_curve(p) for p in pl]
    xw = np.concatenate([c.xw for c in curves])
    xw = np.unique(xw[np.isfinite(xw) & (xw > 0)])
    gmax = float(np.max(xw)) * 1.05
    cuts = np.unique(np.concatenate([[0.0], np.quantile(xw, np.linspace(0, 1, n_slabs)),
                                     [gmax]]))
    slabs = []  # (g_lo, g_hi, per orientation i: feasible polygon)
    for g0, g1 in zip(cuts[:-1], cuts[1:], strict=True):
        # conservative in the slab (g0, g1]: fed at g1, rejected already at g0
        fed = [_op(dom, _quadrants(c, -BIG, BIG, c.xw < g1), 'minus') for c in curves]
        rej = [_op(dom, _quadrants(c, -BIG, BIG, c.xw <= g0), 'and') for c in curves]
        regs = []
        for i in range(len(pl)):
            reg = fed[i]
            for j in range(len(pl)):
                if j != i:
                    reg = _op(reg, rej[j], 'and')
            regs.append(reg)
        slabs.append((float(g0), float(g1), regs))
    best: tuple[float, int, tuple[float, float, float]] | None = None
    for k, (_g0, _g1, regs) in enumerate(slabs):
        for i, reg in enumerate(regs):
            if only is not None and i != only:
                continue
            (a, b), r = _best_point(reg)
            if r <= 0:
                continue
            pt = shapely.Point(a, b)
            lo_k = hi_k = k
            while lo_k > 0 and slabs[lo_k - 1][2][i].contains(pt):
                lo_k -= 1
            while hi_k + 1 < len(slabs) and slabs[hi_k + 1][2][i].contains(pt):
                hi_k += 1
            glo, ghi = slabs[lo_k][0], slabs[hi_k][1]
            score = min(r, 0.5 * (ghi - glo))
            if best is None or score > best[0]:
                best = (score, i, (a, b, 0.5 * (glo + ghi)))
    if best is None or best[0] <= tol.length * max(1.0, W):
        raise _no("slot", "for every orientation, the slots that feed it also feed "
                  "another orientation" if only is None else
                  f"every slot that feeds {math.degrees(pl[only].orientation):.2f}° also "
                  "feeds another orientation")
    score, i, (a, b, g) = best
    boxes = []
    for g0, g1, regs in slabs:
        for poly in _polys_json(regs[i]):
            boxes.append({"length": [g0, g1], "polygon": poly})
    region = {"axes": ["lower", "upper", "length"], "slabs": boxes}
    params = {"lower": a, "upper": b, "length": g}
    return _finish(part, "slot", params, W, L, pl[i].orientation, region, score, {}, tol)
