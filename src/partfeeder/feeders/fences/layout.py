"""A fence layout one can build: mount positions, lengths and curved tips.

A fence design (spec 3.1) is a list of ``(side, angle)``; this module places
each fence on the belt so that the part, leaving the previous fence's tip,
meets the next fence whatever its orientation and lateral position allow, has
finished rotating on that fence's straight face before it reaches the tip,
and fits between every tip and the opposite rail.  It reports the belt
length and the smallest belt width the design needs, and refuses a width
that is too small.

Belt coordinates are those of docs/formats.md: ``x`` across the belt from the
left rail (``x = 0``) to the right rail (``x = belt_width``), ``y`` along the
belt, upstream positive (the belt moves towards ``-y``).  A fence of angle
``theta`` (the angle from ``+y`` to its upstream normal, ccw positive; left
fences in ``(-pi/2, 0)``, right fences in ``(0, pi/2)``) is mounted on its
rail at ``(0, position)`` or ``(belt_width, position)``, runs downstream into
the belt along its face for ``length``, and ends in a curved tip whose end
tangent points ``exit_angle`` (radians, ccw) from the downstream direction.

The tip
-------
Spec 3.1's reorientation table holds only if the tip leaves the part's stable
edge parallel to the belt.  On a tip whose tangent makes the angle ``g`` with
the belt, the belt pushes the part into the tip at a rate proportional to
``cos(pi/2 - g) = sin g`` of the belt speed, while the edge must turn at the
rate ``sin g / R`` (``R`` the radius of curvature) per unit of belt travel.
Quasi-statically, the part rotates at least at the rate ``delta / rho**2`` per
unit of normal push (Peshkin's tip-point bound, spec 2.1.2, ``delta`` the
moment arm and ``rho`` the part's radius), so the edge keeps up with the tip
when ``R >= K cot g`` with ``K = rho**2 / delta``.  The curve with
``R = K cot g`` is the **tractrix** with its asymptote along the belt; its
lateral extent is finite (``K sin g0``) and its length grows like
``K ln(1/g)``.  A circular tip (constant ``R``) violates the condition near
its end however large it is, which is why circular tips leave the part
misaligned.  The tip here is therefore a tractrix of scale ``K = tip_scale *
rho`` from the straight face down to ``tip_end`` radians from the belt
direction, finished by a circular arc of the tractrix's end curvature that
turns the last ``tip_end`` radians to ``exit_angle`` (:func:`tip_curve`).
With friction on the tip the part rolls around the curve instead of sliding
and can roll onto its next edge, so tips are to be faced with a low-friction
surface (``TIP_FRICTION``).  ``docs/layout.md`` gives the pymunk measurements
behind the defaults (residual misalignment about 0.004 rad).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.errors import InvalidInput
from partfeeder.geometry.part import Part
from partfeeder.tolerance import CERTIFICATE, DEFAULT_TOLERANCE, ROUNDING, Tolerance

__all__ = [
    "PlacedFence",
    "BeltLayout",
    "layout_fences",
    "layout_widths",
    "LayoutWidths",
    "belt_length_bound",
    "tip_curve",
    "part_widths",
    "contact_ranges",
    "CONTACT_SLACK",
    "TIP_SCALE",
    "TIP_END",
    "SETTLE_PUSH",
    "FACE_RESERVE",
    "COMPACT_FACE_RESERVE",
    "FENCE_THICKNESS",
    "TIP_FRICTION",
]

HALF_PI = 0.5 * math.pi

#: tractrix scale ``K`` of the tip, in part radii (see module docstring)
TIP_SCALE = 2.0
#: angle (radians) from the belt direction at which the tractrix hands over to
#: the closing circular arc
TIP_END = 0.02
#: the largest part-tip friction coefficient for which the tips keep the part
#: on its edge (docs/layout.md: frictional tips roll parts over); tips are to
#: be faced with a low-friction material (PTFE, UHMW-PE) or rollers
TIP_FRICTION = 0.05
#: thickness of the fence plates behind their faces, in part radii (layout
#: spacing, DXF outlines and figures)
FENCE_THICKNESS = 0.12
#: straight face kept after the settle push, before the tip, in part diameters
#: (the default of :func:`layout_fences`)
FACE_RESERVE = 1.0
#: the face reserve of the layouts the fence designs are built with: half a
#: diameter, checked in pymunk for every printed design (docs/layout.md)
COMPACT_FACE_RESERVE = 0.5
#: normal push distance (in part radii) a fence must give the part after its
#: first contact so that it has settled on its stable edge (docs/layout.md)
SETTLE_PUSH = 2.5


def _ro(a: NDArray[np.float64]) -> NDArray[np.float64]:
    a = np.ascontiguousarray(a, dtype=np.float64)
    a.setflags(write=False)
    return a


def part_widths(part: Part) -> tuple[float, float, float]:
    """Widths of the part's hull: ``(min, max)`` over hull edge directions and
    the diameter (largest distance between two hull vertices).

    A part that has left a fence tip with a hull edge flush against it
    occupies, across the belt, the width of the hull in that edge's normal
    direction; the layout reserves the largest such width.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> part_widths(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))
    (1.0, 3.0, 3.1622776601683795)
    """
    h = np.asarray(part.hull)
    key = h.tobytes()
    hit = _WIDTHS.get(key)
    if hit is not None:
        return hit
    if len(_WIDTHS) > 256:
        _WIDTHS.clear()
    d = np.roll(h, -1, axis=0) - h
    n = np.stack([-d[:, 1], d[:, 0]], axis=1) / np.hypot(d[:, 0], d[:, 1])[:, None]
    proj = h @ n.T  # (vertices, edges)
    w = proj.max(axis=0) - proj.min(axis=0)
    diff = h[:, None, :] - h[None, :, :]
    diam = float(np.sqrt(np.max(np.einsum("ijk,ijk->ij", diff, diff))))
    out = _WIDTHS[key] = (float(w.min()), float(w.max()), diam)
    return out


def _centred(part: Part) -> tuple[NDArray[np.float64], bytes, float]:
    """The part's hull centred on its centre of mass, its bytes (the key of
    the caches below) and the part's radius ``part.scale`` (remembered per
    hull and centre of mass)."""
    key = (np.asarray(part.hull).tobytes(), np.asarray(part.center_of_mass).tobytes())
    hit = _CENTRED.get(key)
    if hit is None:
        if len(_CENTRED) > 256:
            _CENTRED.clear()
        h = np.asarray(part.hull, dtype=np.float64) - np.asarray(part.center_of_mass)
        h.setflags(write=False)
        hit = _CENTRED[key] = (h, h.tobytes(), float(part.scale))
    return hit


#: _centred by hull and centre of mass
_CENTRED: dict[tuple[bytes, bytes], tuple[NDArray[np.float64], bytes, float]] = {}


#: part_widths by hull (the layout stages and the trade-off ask for it often)
_WIDTHS: dict[bytes, tuple[float, float, float]] = {}


def tip_curve(
    gamma0: float,
    gamma_exit: float,
    scale: float,
    *,
    kind: str = "tractrix",
    tip_end: float = TIP_END,
    n: int = 48,
) -> tuple[NDArray[np.float64], float]:
    """Points of a fence tip in local coordinates, and its smallest radius of
    curvature.

    Local coordinates: ``u`` across the belt, away from the fence's rail, and
    ``w`` downstream, both 0 where the straight face ends.  The tip's tangent
    starts at ``gamma0`` radians from the downstream direction (the straight
    face: ``pi/2 - |fence angle|``) and turns towards the belt direction,
    ending at ``gamma_exit`` (positive: still pointing into the belt).

    Parameters
    ----------
    gamma0, gamma_exit : float
        Start and end angle of the tangent from the downstream direction,
        ``gamma0 > gamma_exit``.
    scale : float
        ``kind="tractrix"``: the tractrix's tangent length ``K`` (radius of
        curvature ``K cot g``); ``kind="circular"``: the arc's radius.
    kind : {"tractrix", "circular"}
    tip_end : float
        Tractrix only: below this angle a circular arc of the tractrix's
        curvature there finishes the turn to ``gamma_exit``.  It must be
        positive unless ``gamma_exit`` is (the tractrix turns parallel to the
        belt only at infinity); ``tip_end <= gamma_exit`` is a tractrix all
        the way.
    n : int
        Number of points.

    Returns
    -------
    points : (n, 2) array
        ``(u, w)`` from the start of the tip to its end.
    min_radius : float
        The smallest radius of curvature along the tip.

    Raises
    ------
    InvalidInput
        ``gamma0 <= gamma_exit``, a scale that is not positive, an unknown
        kind, or a tractrix that would have to reach the belt direction
        (``tip_end <= 0`` and ``gamma_exit <= 0``, or a ``tip_end`` that is
        not finite).

    Examples
    --------
    >>> pts, r = tip_curve(math.pi / 4, 0.0, 1.0, kind="circular")
    >>> np.round(pts[[0, -1]], 6).tolist(), r
    ([[0.0, 0.0], [0.292893, 0.707107]], 1.0)
    >>> pts, r = tip_curve(math.pi / 4, 0.0, 1.0)
    >>> round(r, 6), bool(np.all(np.diff(pts[:, 1]) > 0))
    (1.0, True)
    """
    _check_tip(gamma0, gamma_exit, scale, kind, tip_end)
    if kind == "circular":
        g = np.linspace(gamma0, gamma_exit, n)
        g[-2] = gamma_exit + 0.01 * (gamma0 - gamma_exit) / n
        u = scale * (np.cos(g) - math.cos(gamma0))
        w = scale * (math.sin(gamma0) - np.sin(g))
        return np.stack([u, w], axis=1), float(scale)
    gm = min(max(tip_end, gamma_exit), gamma0)
    # the points are written into one array (the tractrix after the start,
    # then the closing arc), each coordinate by the same numpy operations on
    # the same arrays as stacking and concatenating the pieces
    m = 0  # tractrix points after the start
    if gm < gamma0:
        # parametrise by s = ln tan(g/2) (uniform in downstream distance)
        s0, s1 = math.log(math.tan(gamma0 / 2)), math.log(math.tan(gm / 2))
        sl = np.linspace(s0, s1, max(2, (2 * n) // 3))
        # a short last chord, so the polyline ends along the end tangent
        s = np.empty(len(sl) + 1)
        s[:-2] = sl[:-1]
        s[-2] = s1 - 0.01 * (s1 - s0) / len(sl)
        s[-1] = sl[-1]
        g = 2 * np.arctan(np.exp(s))
        tu = scale * (math.sin(gamma0) - np.sin(g))
        tw = scale * (s[0] - s + math.cos(gamma0) - np.cos(g))
        m = len(s) - 1
    radius = scale / math.tan(gm) if gm < HALF_PI else scale
    k = 0  # arc points
    if gamma_exit < gm:
        R = radius
        gl = np.linspace(gm, gamma_exit, max(2, n - (1 + m)))
        g = np.empty(len(gl))
        g[:-2] = gl[1:-1]
        g[-2] = gamma_exit + 0.005 * (gm - gamma_exit)
        g[-1] = gl[-1]
        eu, ew = (tu[-1], tw[-1]) if m else (0.0, 0.0)
        au = eu + R * (np.cos(g) - math.cos(gm))
        aw = ew + R * (math.sin(gm) - np.sin(g))
        k = len(g)
    pts = np.empty((1 + m + k, 2))
    pts[0] = 0.0
    if m:
        pts[1:1 + m, 0] = tu[1:]
        pts[1:1 + m, 1] = tw[1:]
    if k:
        pts[1 + m:, 0] = au
        pts[1 + m:, 1] = aw
    min_r = scale / math.tan(gamma0) if gamma0 < HALF_PI else scale
    return pts, float(min(min_r, radius))


def _check_tip(gamma0: float, gamma_exit: float, scale: float, kind: str,
               tip_end: float) -> None:
    """The argument checks of :func:`tip_curve` (``InvalidInput``)."""
    if not gamma0 > gamma_exit:
        raise InvalidInput("a fence tip must turn towards the belt direction (gamma0 > exit)")
    if scale <= 0:
        raise InvalidInput("the tip scale must be positive")
    if kind == "circular":
        return
    if kind != "tractrix":
        raise InvalidInput(f"unknown tip kind {kind!r} (tractrix or circular)")
    if not math.isfinite(tip_end):
        raise InvalidInput(f"tip_end must be a finite angle (radians), not {tip_end!r}")
    if not max(tip_end, gamma_exit) > 0:
        # the tractrix turns parallel to the belt (g = 0) only at infinity
        # (its length grows like K ln(1/g)): the closing arc must take over
        # at a positive angle
        raise InvalidInput(
            f"tip_end must be positive (got {tip_end!r}) for a tip that ends at "
            f"{gamma_exit!r} rad from the belt direction: the tractrix turns parallel to the "
            "belt only at infinity, so the closing arc must start at a positive angle")


@functools.lru_cache(maxsize=2048)
def _tip_end(gamma0: float, gamma_exit: float, scale: float, kind: str,
             tip_end: float) -> float:
    """``u`` of the last point of :func:`tip_curve` (how far the tip reaches
    across the belt), to the bit, without the other points: the last point
    is computed by the same operations on one-element arrays (the ends of
    ``np.linspace`` are its bounds exactly, and every other operation is
    elementwise).  The widths need only this; the points are built when the
    fences are placed.  Remembered: the candidates of a trade-off share many
    fence angles."""
    _check_tip(gamma0, gamma_exit, scale, kind, tip_end)
    if kind == "circular":
        g = np.array([gamma_exit], dtype=np.float64)
        return float((scale * (np.cos(g) - math.cos(gamma0)))[0])
    gm = min(max(tip_end, gamma_exit), gamma0)
    eu: Any = 0.0  # a float, or the float64 of the tractrix's end
    if gm < gamma0:
        s1 = math.log(math.tan(gm / 2))
        g = 2 * np.arctan(np.exp(np.array([s1], dtype=np.float64)))
        eu = (scale * (math.sin(gamma0) - np.sin(g)))[-1]
    if gamma_exit < gm:
        R = scale / math.tan(gm) if gm < HALF_PI else scale
        g = np.array([gamma_exit], dtype=np.float64)
        return float((eu + R * (np.cos(g) - math.cos(gm)))[-1])
    return float(eu)


@functools.lru_cache(maxsize=512)
def _tip(gamma0: float, gamma_exit: float, scale: float, kind: str,
         tip_end: float) -> tuple[NDArray[np.float64], float]:
    """:func:`tip_curve`, remembered (read-only points): the candidates of a
    trade-off share many fence angles."""
    pts, r = tip_curve(gamma0, gamma_exit, scale, kind=kind, tip_end=tip_end)
    return _ro(pts), r


@dataclass(frozen=True)
class PlacedFence:
    """One fence of a :class:`BeltLayout`, in belt coordinates (docs/formats.md).

    Attributes
    ----------
    side : {"left", "right"}
    angle : float
        Fence angle (radians, docs/formats.md).
    position : float
        ``y`` of the mount point on the rail.
    length : float
        Length of the straight face, from the rail to the start of the tip.
    tip_radius : float
        The tip's smallest radius of curvature (where it leaves the straight
        face).
    exit_angle : float
        Direction of the tip's end tangent, radians ccw from the downstream
        direction (0: parallel to the belt).
    tip : str
        ``"tractrix"`` or ``"circular"`` (:func:`tip_curve`).
    tip_scale : float
        The tractrix's tangent length ``K`` (or the circle's radius).
    points : (n, 2) read-only array
        The fence face as a polyline from the mount point through the tip's
        end, belt coordinates.
    """

    side: str
    angle: float
    position: float
    length: float
    tip_radius: float
    exit_angle: float
    tip: str
    tip_scale: float
    points: NDArray[np.float64] = field(repr=False, compare=False)

    @property
    def mount(self) -> tuple[float, float]:
        """The mount point on the rail."""
        return float(self.points[0, 0]), float(self.points[0, 1])

    @property
    def tip_start(self) -> tuple[float, float]:
        """Where the straight face ends and the tip begins."""
        d = self.direction
        m = self.mount
        return m[0] + self.length * d[0], m[1] + self.length * d[1]

    @property
    def exit_point(self) -> tuple[float, float]:
        """The end of the tip."""
        return float(self.points[-1, 0]), float(self.points[-1, 1])

    @property
    def direction(self) -> tuple[float, float]:
        """Unit vector along the straight face, from the rail into the belt."""
        c, s = math.cos(self.angle), math.sin(self.angle)
        return (c, s) if self.side == "left" else (-c, -s)

    @property
    def normal(self) -> tuple[float, float]:
        """Unit normal of the straight face with a positive upstream component
        (the frictionless push direction)."""
        return -math.sin(self.angle), math.cos(self.angle)

    @property
    def reach(self) -> float:
        """Lateral distance from the fence's rail to the end of its tip."""
        return abs(self.exit_point[0] - self.mount[0])

    def outline(self, thickness: float, belt_width: float | None = None) -> NDArray[np.float64]:
        """Closed outline (ccw, without repeating the first point) of the fence
        as a plate of ``thickness`` behind its face, clipped to the belt
        (``0 <= x <= belt_width``) so that it ends flush on its rail.

        Examples
        --------
        >>> f = PlacedFence("left", -math.pi / 4, 10.0, 2.0, 1.0, 0.0, "tractrix", 1.0,
        ...                 np.array([[0.0, 10.0], [math.sqrt(2), 10 - math.sqrt(2)]]))
        >>> o = f.outline(0.5, belt_width=5.0)
        >>> bool(o[:, 0].min() >= 0), len(o) >= 4
        (True, True)
        """
        return np.asarray(_plate(np.asarray(self.points), self.side, thickness,
                                 belt_width).exterior.coords)[:-1]  # type: ignore[attr-defined]

    def to_dict(self) -> dict[str, object]:
        """The layout fields of this fence for ``--json`` (docs/formats.md)."""
        return {
            "side": self.side,
            "angle": self.angle,
            "position": self.position,
            "length": self.length,
            "tip_radius": self.tip_radius,
            "exit_angle": self.exit_angle,
            "tip": self.tip,
            "tip_scale": self.tip_scale,
            "reach": self.reach,
            "exit_point": list(self.exit_point),
        }


@dataclass(frozen=True)
class BeltLayout:
    """Fences placed on a belt (docs/formats.md belt coordinates).

    Attributes
    ----------
    belt_width : float
    belt_length : float
        From the downstream end of the layout (``y = 0``, one part diameter
        below the last tip) to the upstream end of the entry zone.
    min_belt_width : float
        The smallest belt width for which this design can be laid out.
    fences : tuple of PlacedFence
    entry_width : float
        Parts must enter upstream of the first fence within this distance of
        the first fence's rail (a feed guide); see ``docs/layout.md`` for why
        no layout can take parts from anywhere across the belt.
    entry_y : float
        ``y`` of the lower edge of the entry zone (parts enter above it).
    part_radius, part_width : float
        The part's radius (largest distance from the centre of mass to the
        hull) and the largest hull width the layout reserves.
    clearance : float
        Gap kept between the part and rails or other fences.
    settle_push : float
        Normal push distance each fence gives the part after its latest
        possible first contact.
    thickness : float
        Thickness of the fence plates behind their faces; outlines of this
        thickness keep ``clearance`` from each other.
    tip_friction : float
        The largest part-tip friction coefficient the tips are designed for
        (their surface must be at most this slippery-rough; ``TIP_FRICTION``).
    """

    belt_width: float
    belt_length: float
    min_belt_width: float
    fences: tuple[PlacedFence, ...]
    entry_width: float
    entry_y: float
    part_radius: float
    part_width: float
    clearance: float
    settle_push: float
    thickness: float
    tip_friction: float = TIP_FRICTION
    face_reserve: float = FACE_RESERVE

    def to_dict(self) -> dict[str, object]:
        """The layout fields for ``--json``."""
        return {
            "face_reserve": self.face_reserve,
            "belt_width": self.belt_width,
            "belt_length": self.belt_length,
            "min_belt_width": self.min_belt_width,
            "entry_width": self.entry_width,
            "clearance": self.clearance,
            "settle_push": self.settle_push,
            "thickness": self.thickness,
            "tip_friction_max": self.tip_friction,
            "fences": [f.to_dict() for f in self.fences],
        }


@dataclass(frozen=True, eq=False)
class LayoutWidths:
    """What :func:`layout_widths` computes: the smallest belt width
    (``min_belt_width``), the belt width used (``belt_width``), the tip ends
    across the belt (``X``) and what the placement needs;
    :meth:`place` finishes the layout."""

    sides: list[str]
    angles: list[float]
    exits: dict[str, float]
    #: the arguments of each fence's tip (:func:`_tip`): the tips are built
    #: when first asked for (the ranking of designs needs only their ends)
    tip_args: list[tuple[float, float, float, str, float]]
    widths: list[float]
    #: the difference constraints of the tip ends (:func:`_exit_constraints`):
    #: the ends ``X`` are solved for when first asked for
    exit_system: tuple[int, list[tuple[int, int, float]], list[tuple[int, int, float, float]]]
    min_belt_width: float
    belt_width: float
    rho: float
    w_hi: float
    diam: float
    c: float
    entry: float
    th: float
    K: float
    P: float
    face_reserve: float
    tip: str

    @functools.cached_property
    def tips(self) -> list[tuple[NDArray[np.float64], float]]:
        """Each fence's tip (:func:`tip_curve`: read-only points and the
        smallest radius)."""
        return [_tip(*a) for a in self.tip_args]

    @functools.cached_property
    def X(self) -> NDArray[np.float64]:
        """The tip ends across the belt (:func:`_solve_exits`)."""
        k, cons, base = self.exit_system
        return _exits_at(k, cons, base, self.belt_width)

    def place(self) -> BeltLayout:
        """The :class:`BeltLayout` (:func:`layout_fences`)."""
        return _place(self)

    def placed_belt_length(self) -> float:
        """``place().belt_length``, from the same placement without building
        the layout's fences (what the fence trade-off's table needs of a
        design that is not built)."""
        _, _, top, shift = self.mounts
        return float(top + shift)

    @functools.cached_property
    def mounts(self) -> tuple[list[list[object]], float, float, float]:
        """:func:`_mounts` of this layout, computed once: the trade-off asks
        for a tied design's belt length and then places it."""
        return _mounts(self)

    def belt_length_floor(self) -> float:
        """A lower bound on ``place().belt_length``, without placing the fences.

        The placement (:func:`_place`) mounts each fence after the first a
        part diameter plus the clearance below the previous tip's end (raised
        by the band's reach onto its face), then only lowers it (below the
        earlier tips' polylines, away from the earlier plates); the belt runs
        from a diameter plus the clearance below the last tip's end to at
        least the top of the entry zone.  This is that chain without the
        lowering: the same operations in the same order, each rounded
        monotonically, so every tip end it finds is at or above the placed
        one and the bound holds in floating point too (the tests check it on
        random designs).  The fence trade-off uses it to rule out designs
        that another design dominates without placing them.
        """
        sides, angles, tips, widths, X = self.sides, self.angles, self.tips, self.widths, self.X
        W, diam, c = self.belt_width, self.diam, self.c
        y_exit_prev = 0.0
        band_prev = (0.0, self.entry) if sides[0] == "left" else (W - self.entry, W)
        for k, (s, a) in enumerate(zip(sides, angles, strict=True)):
            pts = tips[k][0]
            sgn = 1.0 if s == "left" else -1.0
            rail = 0.0 if s == "left" else W
            ca, sa = math.cos(a), abs(math.sin(a))
            L = (abs(X[k] - rail) - float(pts[-1, 0])) / ca
            if k == 0:
                pos = 0.0
            else:
                lo_b, hi_b = band_prev
                near = lo_b if s == "left" else W - hi_b
                pos = y_exit_prev - diam - c + max(near, 0.0) * sa / ca
            y_exit_prev = float(pos + (-L * sa - float(pts[-1, 1])))
            xe = float(rail + sgn * L * ca + sgn * float(pts[-1, 0]))
            band_prev = (xe, xe + widths[k]) if s == "left" else (xe - widths[k], xe)
        top = 0.0 + c + diam
        bottom = y_exit_prev - diam - c
        return float(top + -bottom)


#: a hull vertex within this many part diameters of the first contact (along
#: the fence normal) may touch first: an edge within about 3° of the fence
CONTACT_SLACK = 0.05


def contact_ranges(
    part: Part,
    sides: Sequence[str],
    angles: Sequence[float],
    possible: Sequence[Sequence[float]],
    period: float,
    exits: dict[str, float],
) -> tuple[list[float], list[tuple[float, float] | None]]:
    """Band widths after each tip and first-contact ranges on each next fence.

    A part leaving fence ``i`` in stable orientation ``s`` (the contact
    direction of the tip's exit normal, spec 3.1) has its stable edge on the
    tip's end and lies on the belt side of it, rotated by ``N - s`` with
    ``N`` the exit normal's world angle.  Travelling down the belt it first
    touches fence ``i + 1`` at its hull vertex lowest along that fence's
    normal (and at the vertices within ``CONTACT_SLACK`` diameters of it).
    Returns, per fence, the across-belt width of the part after it (the
    largest over its possible orientations and their symmetric copies) and,
    for every fence after the first, the range of the distance from the
    previous tip's end to that contact point, measured into the belt.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> bar = Part.from_vertices([[0, 0], [40, 0], [40, 10], [0, 10]])
    >>> w, c = contact_ranges(bar, ["left", "left"], [-0.6, -0.6], [[math.pi / 2], [math.pi / 2]],
    ...                       math.pi, {"left": 0.0, "right": 0.0})
    >>> [round(x, 6) for x in w], c[0], [round(x, 6) for x in c[1]]
    ([10.0, 10.0], None, [0.0, 0.0])
    """
    h, hkey, _ = _centred(part)
    diam = part_widths(part)[2]
    if len(_ROTATED) > 4096:
        _ROTATED.clear()
    q = max(1, int(round(2 * math.pi / period)))
    widths: list[float] = []
    contact: list[tuple[float, float] | None] = [None]
    if len(_TRANSITIONS) > 4096:
        _TRANSITIONS.clear()
    for i, side in enumerate(sides):
        nxt = i + 1 < len(sides)
        # what one transition gives depends on this fence's side, exit and
        # orientations and on the next fence's angle only: remembered
        orient = tuple(map(float, possible[i]))
        a_next = float(angles[i + 1]) if nxt else None
        key = (hkey, period, side, exits[side], orient, a_next)
        got = _TRANSITIONS.get(key)
        if got is None:
            got = _TRANSITIONS[key] = _transition(part, h, hkey, diam, q, side, exits[side],
                                                  orient, a_next, period)
        widths.append(got[0])
        if nxt:
            contact.append(got[1])
    return widths, contact


def _transition(part: Part, h: NDArray[np.float64], hkey: bytes, diam: float, q: int, side: str,
                exit_angle: float, orientations: tuple[float, ...], a_next: float | None,
                period: float) -> tuple[float, tuple[float, float] | None]:
    """The band width after a fence (``side``, its tip's ``exit_angle``, the
    part's possible ``orientations`` after it) and the first-contact range
    on the next fence (angle ``a_next``; ``None``: no next fence, no range)
    of :func:`contact_ranges`.

    The part's hull in every exit orientation (one array, kept per fence
    side, exit and orientations: :func:`_exit_hulls`) is measured along the
    next fence's normal at once; the first contact of each orientation is
    the lowest vertex and those within ``CONTACT_SLACK`` diameters of it
    (minima and maxima are exact, and each coordinate is the product of the
    same arrays as one orientation at a time)."""
    Ps, T, w = _exit_hulls(h, hkey, q, side, exit_angle, orientations, period)
    if not orientations:
        w = part_widths(part)[1]
    if a_next is None or not len(Ps):
        return w, None
    n = np.array([-math.sin(a_next), math.cos(a_next)])
    D = Ps @ n  # (orientations, vertices): each row the product P @ n of its hull
    # (np.minimum.reduce is what ndarray.min calls, without its Python wrapper)
    near = D <= _MIN(D, axis=1, keepdims=True) + CONTACT_SLACK * diam
    # each vertex's distance from its orientation's extreme is computed
    # before the least and greatest are taken: the same as taking the
    # vertices' least and greatest first (rounding is monotone)
    t = T[near]
    lo, hi = float(_MIN(t)), float(_MAX(t))
    return w, ((lo, hi) if lo <= hi else None)


def _exit_hulls(h: NDArray[np.float64], hkey: bytes, q: int, side: str, exit_angle: float,
                orientations: tuple[float, ...], period: float) -> tuple[
                    NDArray[np.float64], NDArray[np.float64], float]:
    """The part's hull (centred on its centre of mass) rotated to each
    orientation it can leave a fence in, and each copy on the period's
    circle: the stacked hulls, each vertex's distance across the belt from
    its copy's extreme on the tip's side (into the belt), and the largest
    width (remembered)."""
    key = (hkey, period, side, exit_angle, orientations)
    got = _EXIT_HULLS.get(key)
    if got is not None:
        return got
    if len(_EXIT_HULLS) > 4096:
        _EXIT_HULLS.clear()
    N = (0.0 if side == "left" else math.pi) + exit_angle
    # the copies written into one array (the bits of np.stack of them)
    st = np.empty((len(orientations) * q, len(h), 2))
    lo: list[float] = []
    hi: list[float] = []
    w = 0.0
    r = 0
    for s0 in orientations:
        for j in range(q):
            psi = N - (s0 + j * period)
            rot = _ROTATED.get((hkey, psi))
            if rot is None:
                c, sn = math.cos(psi), math.sin(psi)
                P = h @ np.array([[c, sn], [-sn, c]])
                x = P[:, 0]
                rot = _ROTATED[(hkey, psi)] = (P, x, float(_MIN(x)), float(_MAX(x)))
            P, x, x_lo, x_hi = rot
            w = max(w, x_hi - x_lo)
            st[r] = P
            r += 1
            lo.append(x_lo)
            hi.append(x_hi)
    X = st[:, :, 0]
    # distance into the belt from the tip's end: from the part's extreme on
    # the tip's side
    T = X - np.array(lo)[:, None] if side == "left" else np.array(hi)[:, None] - X
    got = _EXIT_HULLS[key] = (st, T, w)
    return got


_MIN = np.minimum.reduce
_MAX = np.maximum.reduce

#: the hulls of _exit_hulls, by hull, period, side, exit angle and orientations
_EXIT_HULLS: dict[tuple[object, ...], tuple[NDArray[np.float64], NDArray[np.float64],
                                            float]] = {}


#: contact_ranges' band width and contact range of one transition, by hull, period,
#: side, exit angle, orientations and the next fence's angle
_TRANSITIONS: dict[tuple[object, ...], tuple[float, tuple[float, float] | None]] = {}

#: the part's hull rotated to an exit orientation (contact_ranges), by hull and angle
_ROTATED: dict[tuple[bytes, float], tuple[NDArray[np.float64], NDArray[np.float64], float,
                                          float]] = {}


def _solve_exits(
    sides: Sequence[str],
    delta: Sequence[float],
    width: float | Sequence[float],
    clearance: float,
    entry: float,
    belt_width: float | None,
    contact: Sequence[tuple[float, float] | None] | None = None,
) -> tuple[NDArray[np.float64], float]:
    """Exit abscissae ``X_i`` of the tips and the minimum belt width.

    Difference constraints ``X_a >= X_b + c`` on nodes ``0`` (left rail),
    ``1..k`` (tip ends) and ``k+1`` (right rail), solved by longest paths
    (Bellman-Ford).  With a given ``belt_width`` the returned exits are the
    midpoint of the least and the greatest solution, so spare width is shared
    out evenly; without, the minimum width is used.

    ``width`` is the part's band after each tip (one value or one per fence);
    ``contact[i]`` (for fences after the first) is the range ``(lo, hi)`` of
    the across-belt distance, from the previous tip's end into the belt, of
    the point where the part first touches fence ``i`` (``None``: anywhere in
    the band, ``(0, width)``).

    The stages (:func:`_exit_constraints`, :func:`_min_width`,
    :func:`_exits_at`) are what :func:`layout_widths` runs: the tip ends
    only when the layout is placed.
    """
    k, cons, base = _exit_constraints(sides, delta, width, clearance, entry, contact)
    w_min = _min_width(k, base, belt_width)
    W = w_min if belt_width is None else float(belt_width)
    return _exits_at(k, cons, base, W), w_min


def _exit_constraints(
    sides: Sequence[str],
    delta: Sequence[float],
    width: float | Sequence[float],
    clearance: float,
    entry: float,
    contact: Sequence[tuple[float, float] | None] | None = None,
) -> tuple[int, list[tuple[int, int, float]], list[tuple[int, int, float, float]]]:
    """The difference constraints of :func:`_solve_exits`: the number of
    fences, the constraints ``(a, b, c)`` and the same with their slack."""
    k = len(sides)
    R = k + 1
    ws = [float(width)] * k if isinstance(width, int | float) else [float(w) for w in width]
    cons: list[tuple[int, int, float]] = []
    for i, (s, d) in enumerate(zip(sides, delta, strict=True), start=1):
        prev = sides[i - 2] if i > 1 else None
        cr = None if contact is None or i == 1 else contact[i - 1]
        lo_c, hi_c = (0.0, ws[i - 2]) if (cr is None and i > 1) else (cr or (0.0, 0.0))
        if s == "left":
            if prev is None:
                cons.append((i, 0, entry + d))
            elif prev == "left":  # band [X, X + w] to the right of the tip end
                cons.append((i, i - 1, hi_c + d))
            else:  # band [X - w, X]: the first contact is at X - lo_c at most
                cons.append((i, i - 1, d - lo_c))
            cons.append((R, i, ws[i - 1] + clearance))
        else:
            if prev is None:
                cons.append((R, i, entry + d))
            elif prev == "right":
                cons.append((i - 1, i, hi_c + d))
            else:
                cons.append((i - 1, i, d - lo_c))
            cons.append((i, 0, ws[i - 1] + clearance))
    cons.append((R, 0, max(ws) + 2 * clearance))
    return k, cons, _slack(cons)


def _relax(k: int, dist: list[float], edges: list[tuple[int, int, float, float]]) -> bool:
    """Longest paths by at most ``k + 3`` passes; whether they settled.

    Bellman-Ford on Python floats (the same IEEE operations as on numpy
    scalars, without numpy's cost per element on these few nodes); each
    constraint carries its slack ROUNDING * (1 + |c|), computed once."""
    ninf = -math.inf
    for _ in range(k + 3):
        changed = False
        for a, b, c, r in edges:
            db = dist[b]
            if db > ninf:
                v = db + c
                if v > dist[a] + r:
                    dist[a] = v
                    changed = True
        if not changed:
            return True
    return False


def _slack(edges: list[tuple[int, int, float]]) -> list[tuple[int, int, float, float]]:
    return [(a, b, c, ROUNDING * (1 + abs(c))) for a, b, c in edges]


def _min_width(k: int, base: list[tuple[int, int, float, float]],
               belt_width: float | None) -> float:
    """The least belt width of the constraints; ``InvalidInput`` if
    ``belt_width`` is given and smaller."""
    low = [-math.inf] * (k + 2)
    low[0] = 0.0
    settled = _relax(k, low, base)
    assert settled  # no upper bounds: always feasible
    w_min = float(low[k + 1])
    if belt_width is not None and belt_width < w_min * (1 - ROUNDING):
        raise InvalidInput(
            f"belt width {belt_width:.6g} is too small: this fence design needs at least "
            f"{w_min:.6g} in the part's units"
        )
    return w_min


def _exits_at(k: int, cons: list[tuple[int, int, float]],
              base: list[tuple[int, int, float, float]], W: float) -> NDArray[np.float64]:
    """The tip ends on a belt ``W`` wide: the midpoint of the least and the
    greatest solution of the constraints."""
    R = k + 1
    ninf = -math.inf
    fixed = [(R, 0, W), (0, R, -W)]
    lo = [ninf] * (k + 2)
    lo[0] = 0.0
    settled = _relax(k, lo, base + _slack(fixed))
    assert settled
    # greatest solution: longest paths on the reversed constraints from R
    # (X_b <= X_a - c), measured from the right rail
    dist = [ninf] * (k + 2)
    dist[R] = 0.0
    _relax(k, dist, _slack([(b, a, c) for a, b, c in cons + fixed]))
    return np.array([0.5 * (lo[i] + (W - dist[i])) for i in range(1, k + 1)])


def _below(upper: NDArray[np.float64], lower: NDArray[np.float64]) -> float:
    """How far ``lower`` (a polyline) must move down so that it lies below
    ``upper`` at every shared abscissa (0 if it already does); every point of
    one polyline against every segment of the other in one array pass."""
    if (float(upper[:, 1].min()) >= float(lower[:, 1].max())
            or float(upper[:, 0].max()) < float(lower[:, 0].min())
            or float(lower[:, 0].max()) < float(upper[:, 0].min())):
        return 0.0  # already below, or no shared abscissa
    need = 0.0
    for a, b in ((upper, lower), (lower, upper)):
        # points of one polyline against the segments of the other
        p0, p1 = b[:-1], b[1:]
        xlo = np.minimum(p0[:, 0], p1[:, 0])
        xhi = np.maximum(p0[:, 0], p1[:, 0])
        qx = a[:, 0][:, None]
        m = (xlo <= qx) & (qx <= xhi) & (xhi > xlo)
        if not np.any(m):
            continue
        dx = np.where(xhi > xlo, p1[:, 0] - p0[:, 0], 1.0)
        t = (qx - p0[:, 0]) / dx
        y = p0[:, 1] + t * (p1[:, 1] - p0[:, 1])
        gap = (a[:, 1][:, None] - y) if a is upper else (y - a[:, 1][:, None])
        need = max(need, float(-gap[m].min()))
    return need


def _below_is_zero(upper: NDArray[np.float64], box: tuple[float, float, float, float],
                   lower: NDArray[np.float64], distance: float, apart: float) -> bool:
    """Whether ``_below(upper, lower)`` is certified to be 0 without computing
    it: both polylines run monotonically across the belt (the caller checks),
    ``distance`` (GEOS's distance of the two, 0 where they cross) exceeds
    ``apart`` and ``lower`` lies below ``upper`` at the middle of their
    shared abscissae (``box``: ``upper``'s bounding box).  Two such
    polylines are graphs over the shared abscissae that do not meet, so one
    lies below the other at every shared abscissa, by at least their
    distance (far above the rounding of :func:`_below`'s interpolation)."""
    x0 = max(box[0], float(lower[:, 0].min()))
    x1 = min(box[2], float(lower[:, 0].max()))
    if not (distance > apart and x1 - x0 > apart):
        return False
    xm = 0.5 * (x0 + x1)
    return _y_at(lower, xm) < _y_at(upper, xm)


def _y_at(poly: NDArray[np.float64], x: float) -> float:
    """``y`` of a polyline running monotonically across the belt at ``x``."""
    xs, ys = poly[:, 0], poly[:, 1]
    if xs[-1] < xs[0]:
        xs, ys = xs[::-1], ys[::-1]
    return float(np.interp(x, xs, ys))


#: plate checks of :func:`_separate` on a moved copy whose distances come
#: within this many gaps of the gap are repeated on the plate built at that
#: mount (the rounding of a move is about 1e-15 of the belt's length)
EXACT_BAND = 1e5 * ROUNDING  # 1e-7: far above the rounding, far below any gap


def _plate(points: NDArray[np.float64], side: str, thickness: float,
           belt_width: float | None) -> object:
    """The shapely polygon (ccw) of :meth:`PlacedFence.outline`: the plate of
    ``thickness`` behind the face ``points`` of a ``side`` fence, clipped to
    the belt."""
    import shapely

    face = shapely.LineString(np.asarray(points))
    # the face is on the left of the drawing direction for left fences
    off = -thickness if side == "left" else thickness
    back = shapely.offset_curve(face, off)
    if back.geom_type == "LineString" and not back.is_empty:
        b = np.asarray(back.coords)
        if np.dot(b[-1] - b[0], points[-1] - points[0]) < 0:
            b = b[::-1]
        poly = shapely.Polygon(np.concatenate([np.asarray(points), b[::-1]]))
        if not poly.is_valid:
            poly = shapely.make_valid(poly)
    else:  # a tip curved tighter than the thickness: the offset splits
        poly = shapely.buffer(face, off, single_sided=True)
        b = np.asarray(poly.exterior.coords)
    if belt_width is not None:
        y0 = float(min(points[:, 1].min(), b[:, 1].min())) - thickness
        y1 = float(max(points[:, 1].max(), b[:, 1].max())) + thickness
        poly = poly.intersection(shapely.box(0.0, y0, float(belt_width), y1))
    if poly.geom_type != "Polygon":
        poly = max(getattr(poly, "geoms", [poly]), key=lambda g: g.area)
    poly = shapely.orient_polygons(poly) if hasattr(shapely, "orient_polygons") \
        else shapely.geometry.polygon.orient(poly)
    return poly


def _outline(poly: NDArray[np.float64], side: str, thickness: float, width: float) -> object:
    """Shapely polygon of a fence plate behind the face ``poly``: the
    polygon of :meth:`PlacedFence.outline`'s points (its exterior; the
    same coordinates)."""
    import shapely

    plate = _plate(poly, side, thickness, width)
    if shapely.get_num_interior_rings(plate):
        return shapely.Polygon(np.asarray(plate.exterior.coords)[:-1])  # type: ignore[attr-defined]
    return plate


def _bounds(geom: object) -> tuple[float, float, float, float]:
    """A shapely geometry's bounding box as Python floats."""
    import shapely

    b = shapely.bounds(geom).tolist()
    return b[0], b[1], b[2], b[3]


def _separate(local: NDArray[np.float64], pos: float, side: str,
              outlines: list[object | None], faces: Sequence[tuple[float, float, float, float]],
              plate: Callable[[int], object], thickness: float, gap: float,
              width: float) -> tuple[float, object | None]:
    """Lower a fence (mount ``pos``) until its plate keeps ``gap`` from every
    earlier plate; bisection to a hundredth of the gap.  Returns the mount
    and the plate's outline there (``None`` when it was not built at that
    mount).

    The plate at another mount is the plate at ``pos`` moved along the belt
    (the offset and the clipping to the rails commute with that move), so the
    checks after the first move a copy instead of building the plate again;
    a check whose distances come within ``EXACT_BAND`` gaps of ``gap`` (where
    the rounding of the move could decide it) builds the plate at that mount
    as the first check does, so every decision, and the mount found, is the
    one of building the plate at every mount.

    The earlier plates are ``outlines`` (``None``: not built yet; ``plate(i)``
    builds plate ``i``, whose face's bounding box is ``faces[i]``).  A check
    skips the plates whose bounding boxes are farther than the gap (with its
    slack) from this plate's; an unbuilt plate lies within its thickness of
    its face, so one whose face's box, grown by the thickness (and
    ``partfeeder.tolerance.CERTIFICATE``), is that far is skipped unbuilt,
    and the others are built when first needed: every check's answer is the
    one over every plate built."""
    import shapely

    n = len(outlines)
    arr: list[object | None] = list(outlines)
    grow = thickness * (1 + 1000 * CERTIFICATE)
    # the plates' bounding boxes; an unbuilt plate's: its face's, grown
    boxes: list[tuple[float, float, float, float]] = []
    for i, o in enumerate(outlines):
        if o is None:
            f = faces[i]
            boxes.append((f[0] - grow, f[1] - grow, f[2] + grow, f[3] + grow))
        else:
            boxes.append(_bounds(o))
    seen: dict[float, object] = {}
    first: list[tuple[float, NDArray[np.float64], tuple[float, float, float, float]]] = []
    band = EXACT_BAND * gap

    def exact(p: float) -> object:
        o = _outline(local + np.array([0.0, p]), side, thickness, width)
        seen[p] = o
        if not first:
            first.append((p, shapely.get_coordinates(o), _bounds(o)))
        return o

    def check(o: object, b: tuple[float, float, float, float], slack: float) -> tuple[bool, bool]:
        """(keeps the gap, a distance within ``slack`` of it) for the plate
        ``o`` with bounding box ``b``"""
        # plates whose bounding boxes are gap apart keep the gap: only the
        # others need the exact distance (the boxes' distances on Python
        # floats: a last-bit difference could only move a box exactly at a
        # bound, where the distance itself decides)
        lim = gap + slack
        live: list[object] = []
        close = False
        for i in range(n):
            bx = boxes[i]
            box = math.hypot(max(0.0, bx[0] - b[2], b[0] - bx[2]),
                             max(0.0, bx[1] - b[3], b[1] - bx[3]))
            if arr[i] is None:
                if box > lim:
                    continue  # the plate lies within its face's grown box
                arr[i] = plate(i)
                bx = boxes[i] = _bounds(arr[i])
                box = math.hypot(max(0.0, bx[0] - b[2], b[0] - bx[2]),
                                 max(0.0, bx[1] - b[3], b[1] - bx[3]))
            if box < lim:
                live.append(arr[i])
            if abs(box - gap) <= slack:
                close = True
        if not live:
            return True, close
        d = shapely.distance(o, live)
        close = close or bool(np.any(np.abs(d - gap) <= slack))
        return bool(np.all(d >= gap)), close

    def ok(p: float) -> bool:
        if not first:
            o = exact(p)
            return check(o, first[0][2], 0.0)[0]
        p0, xy, fb = first[0]
        dy = p - p0
        moved = shapely.polygons(xy + np.array([0.0, dy]))
        # the moved plate's box is the first's moved (rounding is monotone)
        good, close = check(moved, (fb[0], fb[1] + dy, fb[2], fb[3] + dy), band)
        if not close:
            return good
        o = exact(p)
        return check(o, _bounds(o), 0.0)[0]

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


def layout_fences(
    part: Part,
    fences: Sequence[tuple[str, float]],
    *,
    belt_width: float | None = None,
    exit_angle: float | tuple[float, float] = 0.0,
    tip: str = "tractrix",
    tip_scale: float = TIP_SCALE,
    tip_end: float = TIP_END,
    settle_push: float = SETTLE_PUSH,
    clearance: float | None = None,
    entry_width: float | None = None,
    thickness: float | None = None,
    possible: Sequence[Sequence[float]] | None = None,
    period: float = 2 * math.pi,
    face_reserve: float = FACE_RESERVE,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> BeltLayout:
    """Place a fence design on a belt (spec 3.1, Fig. 3.1).

    Each fence ``i`` gets a straight face long enough that a part leaving the
    previous tip anywhere in its lateral band (or entering the belt within
    ``entry_width`` of the first rail) first touches the face, is then pushed
    ``settle_push`` part radii along the face normal (enough to settle on its
    stable edge) and still has a part diameter of face left before the tip.
    Tip ends are placed by difference constraints so that every part fits
    between each tip and the opposite rail; fences are spaced along the belt
    so that the part has left one tip before it can touch the next fence and
    no two fences cross.

    Parameters
    ----------
    part : Part
    fences : sequence of (side, angle)
        Sides ``"left"``/``"right"`` and fence angles (radians, docs/formats.md).
    belt_width : float, optional
        Lay out on this belt; default: the smallest width that works.
    exit_angle : float or (float, float)
        Direction of every tip's end tangent, radians ccw from the downstream
        direction (0: parallel to the belt); one value or ``(left, right)``
        per belt side (``FenceModel.exit_angle``).  Must turn each tip towards
        the belt direction: ``|exit_angle| < pi/2 - |angle|``.
    tip, tip_scale, tip_end
        Tip shape (:func:`tip_curve`); ``tip_scale`` in part radii.
    settle_push : float
        Normal push after the latest first contact, in part radii.
    clearance : float, optional
        Gap to rails and fences (default: a tenth of the part diameter).
    entry_width : float, optional
        Parts enter within this distance of the first fence's rail (default:
        one part diameter plus the clearance).
    thickness : float, optional
        Fence plate thickness (default ``FENCE_THICKNESS`` part radii); the
        plates keep ``clearance`` from each other.
    possible : sequence of sequences of float, optional
        Per fence, the orientations the part can have when it leaves it
        (contact directions in the part frame, on the circle of ``period``:
        ``Fence.possible`` of the design).  With them each fence reaches only
        as far across the belt as the part's first contact point in those
        orientations needs (:func:`contact_ranges`), and the band each tip
        leaves is the part's width in them; without, every orientation is
        assumed (the part's largest hull width, contact anywhere in it).
    period : float
        Period of ``possible`` (radians).
    face_reserve : float
        Straight face kept after the settle push before the tip starts, in
        part diameters (``FACE_RESERVE``; the designs use
        ``COMPACT_FACE_RESERVE``).

    Raises
    ------
    InvalidInput
        An empty design, a bad side or angle, an ``exit_angle`` a tip cannot
        turn to, or a ``belt_width`` smaller than the design needs.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> part = Part.from_vertices([[0, 0], [40, 0], [40, 20], [0, 20]])
    >>> lay = layout_fences(part, [("left", -0.25 * math.pi), ("right", 0.2 * math.pi)])
    >>> [f.side for f in lay.fences], lay.belt_width == lay.min_belt_width
    (['left', 'right'], True)
    >>> layout_fences(part, [("left", -0.5)], belt_width=10.0)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidInput: belt width 10 is too small: this fence design needs at least ...
    """
    return layout_widths(
        part, fences, belt_width=belt_width, exit_angle=exit_angle, tip=tip,
        tip_scale=tip_scale, tip_end=tip_end, settle_push=settle_push, clearance=clearance,
        entry_width=entry_width, thickness=thickness, possible=possible, period=period,
        face_reserve=face_reserve, tol=tol).place()


def layout_widths(
    part: Part,
    fences: Sequence[tuple[str, float]],
    *,
    belt_width: float | None = None,
    exit_angle: float | tuple[float, float] = 0.0,
    tip: str = "tractrix",
    tip_scale: float = TIP_SCALE,
    tip_end: float = TIP_END,
    settle_push: float = SETTLE_PUSH,
    clearance: float | None = None,
    entry_width: float | None = None,
    thickness: float | None = None,
    possible: Sequence[Sequence[float]] | None = None,
    period: float = 2 * math.pi,
    face_reserve: float = FACE_RESERVE,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> LayoutWidths:
    """The first stage of :func:`layout_fences` (same parameters, same
    checks and errors): the fences' tips, the tip ends across the belt and
    the smallest belt width, without placing the fences along the belt.
    ``layout_widths(...).place()`` is ``layout_fences(...)``; the fence
    trade-off ranks designs by their width and places only those it needs.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> part = Part.from_vertices([[0, 0], [40, 0], [40, 20], [0, 20]])
    >>> fences = [("left", -0.25 * math.pi), ("right", 0.2 * math.pi)]
    >>> w = layout_widths(part, fences)
    >>> w.min_belt_width == layout_fences(part, fences).min_belt_width
    True
    """
    if len(fences) == 0:
        raise InvalidInput("a fence layout needs at least one fence")
    if isinstance(exit_angle, tuple | list):
        if len(exit_angle) != 2:
            raise InvalidInput("exit_angle must be a number or (left, right) numbers")
        exits = {"left": float(exit_angle[0]), "right": float(exit_angle[1])}
    else:
        exits = {"left": float(exit_angle), "right": float(exit_angle)}
    for name, val in (("exit_angle", exits["left"]), ("exit_angle", exits["right"]),
                      ("tip_scale", tip_scale), ("settle_push", settle_push)):
        if not math.isfinite(val):
            raise InvalidInput(f"{name} must be a finite number")
    if not (math.isfinite(face_reserve) and face_reserve >= 0):
        raise InvalidInput("face_reserve must be a number >= 0")
    if tip_scale <= 0 or settle_push < 0:
        raise InvalidInput("tip_scale must be positive and settle_push non-negative")
    if belt_width is not None and not (math.isfinite(belt_width) and belt_width > 0):
        raise InvalidInput("belt width must be a positive number")
    sides: list[str] = []
    angles: list[float] = []
    for k, (side, angle) in enumerate(fences, start=1):
        a = float(angle)
        if side not in ("left", "right"):
            raise InvalidInput(f"fence {k}: side must be 'left' or 'right', not {side!r}")
        if side == "left" and not (-HALF_PI < a < 0) or side == "right" and not (0 < a < HALF_PI):
            raise InvalidInput(
                f"fence {k}: a {side} fence needs an angle in "
                f"{'(-90°, 0°)' if side == 'left' else '(0°, 90°)'}, got {math.degrees(a):.4g}°"
            )
        sides.append(side)
        angles.append(a)

    rho = _centred(part)[2]
    w_lo, w_hi, diam = part_widths(part)
    c = 0.1 * diam if clearance is None else float(clearance)
    entry = diam + c if entry_width is None else float(entry_width)
    th = FENCE_THICKNESS * rho if thickness is None else float(thickness)
    if not (c >= 0 and entry > 0 and th > 0):
        raise InvalidInput("clearance must be non-negative, entry_width and thickness positive")
    K = tip_scale * rho
    P = settle_push * rho

    # tips in local (u across, w downstream) coordinates
    tip_args: list[tuple[float, float, float, str, float]] = []
    delta: list[float] = []
    for k, (s, a) in enumerate(zip(sides, angles, strict=True), start=1):
        g0 = HALF_PI - abs(a)
        g_exit = exits[s] if s == "left" else -exits[s]
        if not g_exit < g0 - tol.angle:
            raise InvalidInput(
                f"fence {k}: exit angle {math.degrees(exits[s]):.4g}° does not turn a fence "
                f"at {math.degrees(a):.4g}° towards the belt direction"
            )
        if g_exit <= -HALF_PI:
            raise InvalidInput("exit_angle must lie within 90° of the downstream direction")
        tip_args.append((g0, g_exit, K, tip, tip_end))
        ca, sa = math.cos(a), abs(math.sin(a))
        # catch + settle on the face, a diameter of face left, then the tip
        # (its reach across the belt: the tip's last point, to the bit)
        delta.append(P * sa + face_reserve * diam * ca + _tip_end(g0, g_exit, K, tip, tip_end))

    widths: list[float] = [w_hi] * len(sides)
    contact: list[tuple[float, float] | None] | None = None
    if possible is not None:
        if len(possible) != len(sides):
            raise InvalidInput("possible needs one list of orientations per fence")
        widths, contact = contact_ranges(part, sides, angles, possible, period, exits)
    # the least width now; the tip ends (and the tips) when first asked for
    k, cons, base = _exit_constraints(sides, delta, widths, c, entry, contact)
    w_min = _min_width(k, base, belt_width)
    W = w_min if belt_width is None else float(belt_width)
    return LayoutWidths(sides, angles, exits, tip_args, widths, (k, cons, base), float(w_min),
                        float(W), float(rho),
                        float(w_hi), float(diam), float(c), float(entry), float(th), float(K),
                        float(P), float(face_reserve), tip)



def _face_polyline(side: str, angle: float, tip: NDArray[np.float64], x: float,
                   belt_width: float) -> tuple[NDArray[np.float64], float, float]:
    """A fence's face as a polyline with its mount on the rail at ``y = 0``:
    the mount, then the straight face's end and the tip (``tip`` in the
    local coordinates of :func:`tip_curve`), reaching ``x`` across the belt.
    Returns the polyline, the side's sign (``+1`` left, ``-1`` right) and the
    straight face's length; the placement and the certified belt length
    build the same floats from it."""
    sgn = 1.0 if side == "left" else -1.0
    rail = 0.0 if side == "left" else belt_width
    ca, sa = math.cos(angle), abs(math.sin(angle))
    L = (abs(x - rail) - float(tip[-1, 0])) / ca
    out = np.empty((len(tip) + 1, 2))
    out[0] = (rail, 0.0)
    out[1:, 0] = (rail + sgn * L * ca) + sgn * tip[:, 0]
    out[1:, 1] = (-L * sa) - tip[:, 1]
    return out, sgn, L

def _mounts(lw: LayoutWidths) -> tuple[list[list[object]], float, float, float]:
    """The fences' mounts along the belt: per fence ``[side, angle, mount,
    face length, tip radius, face polyline]`` (mounts and polylines before
    the shift that puts the layout's downstream end at ``y = 0``), the entry
    zone's lower edge, the belt's upstream end, and the shift.

    Each fence after the first is mounted a part diameter plus the clearance
    below the previous tip's end (raised by the band's reach onto its face),
    lowered below every earlier face it shares abscissae with (:func:`_below`)
    and then until its plate keeps the clearance from every earlier plate
    (:func:`_separate`).  The plates (shapely polygons) are built only where
    a decision needs them: a plate lies within its thickness of its face, so
    an earlier face farther from this one than the gap plus both thicknesses
    (GEOS's distance of the polylines, with the relative margin
    ``partfeeder.tolerance.CERTIFICATE``) cannot bring the plates closer than
    the gap, and such a fence keeps its first mount as the plate check would
    find; two faces apart that run monotonically across the belt lie one
    above the other at every shared abscissa, so one abscissa tells that
    :func:`_below` would not lower the fence.  When a certificate does not
    hold the plates are built and checked as before, so every mount and the
    belt length are those of building every plate (the tests compare the
    two placements on random designs, bit for bit).
    """
    import shapely

    sides, angles, tips, widths, X = lw.sides, lw.angles, lw.tips, lw.widths, lw.X
    W, diam, c, entry, th = lw.belt_width, lw.diam, lw.c, lw.entry, lw.th
    need = c * (1 + CERTIFICATE) + ROUNDING * diam  # what the plates' distance must exceed
    grow = th * (1 + 1000 * CERTIFICATE)  # a plate's reach from its face, with room to spare
    apart = CERTIFICATE * diam  # faces this far apart do not cross, in floating point too

    placed: list[list[object]] = []
    polys: list[NDArray[np.float64]] = []
    lines: list[object | None] = []  # the faces as shapely lines, built when needed
    mono: list[bool] = []  # whether each face runs monotonically across the belt
    outlines: list[object | None] = []  # the plates, built when needed
    boxes: list[tuple[float, float, float, float]] = []  # (min x, min y, max x, max y) of polys

    def plate(i: int) -> object:
        o = outlines[i]
        if o is None:
            o = outlines[i] = _outline(polys[i], sides[i], th, W)
        return o

    def line(i: int) -> object:
        ln = lines[i]
        if ln is None:
            ln = lines[i] = shapely.linestrings(polys[i])
        return ln

    def far(cb: tuple[float, float, float, float], ln: object) -> bool:
        """Whether the face ``ln`` (bounding box ``cb``) is certified to keep
        its plate the gap from every earlier plate."""
        close = []
        for i, b in enumerate(boxes):
            dx = max(0.0, b[0] - cb[2], cb[0] - b[2])
            dy = max(0.0, b[1] - cb[3], cb[1] - b[3])
            if not math.hypot(dx, dy) - 2 * grow > need:
                close.append(line(i))  # else the faces' boxes are farther apart
        if not close:
            return True
        d = shapely.distance(ln, close)
        return bool(np.all(d - 2 * grow > need))

    y_exit_prev = 0.0
    band_prev: tuple[float, float] = (0.0, entry) if sides[0] == "left" else (W - entry, W)
    for k, (s, a) in enumerate(zip(sides, angles, strict=True)):
        rmin = tips[k][1]
        # polyline with mount at y = 0, then shifted to its position
        local, sgn, L = _face_polyline(s, a, tips[k][0], X[k], W)
        # its bounding box; moved along the belt, the box's ends move with it
        # exactly (rounding is monotone: the least and greatest stay so)
        lx0, ly0 = (float(v) for v in local.min(axis=0))
        lx1, ly1 = (float(v) for v in local.max(axis=0))
        ca, sa = math.cos(a), abs(math.sin(a))
        mono.append(bool(np.all(sgn * np.diff(local[:, 0]) > 0)))
        outline = None
        ln: object | None = None  # this face's line at pos, when built
        if k == 0:
            pos = 0.0
        else:
            lo_b, hi_b = band_prev
            near = lo_b if s == "left" else W - hi_b  # band side nearest this rail
            pos = y_exit_prev - diam - c + max(near, 0.0) * sa / ca
            cand = local + np.array([0.0, pos])
            # only plates not already above it and sharing abscissae can
            # push it down (_below is 0 for the others)
            top_k = ly1 + pos
            low = [i for i, b in enumerate(boxes) if b[1] < top_k and b[2] >= lx0 and b[0] <= lx1]
            exact = low
            if low and mono[k]:
                # faces apart, both monotone, this one below at one shared
                # abscissa: below at every one (_below is 0)
                ln = shapely.linestrings(cand)
                d = shapely.distance(ln, [line(i) for i in low])
                exact = [i for i, di in zip(low, d, strict=True)
                         if not (mono[i] and _below_is_zero(polys[i], boxes[i], cand, float(di),
                                                            apart))]
            drop = max((_below(polys[i], cand) for i in exact), default=0.0)
            if drop > 0:
                pos -= drop + c
                cand = local + np.array([0.0, pos])
                ln = None
            if ln is None:
                ln = shapely.linestrings(cand)
            if not far((lx0, ly0 + pos, lx1, ly1 + pos), ln):
                pos, outline = _separate(local, pos, s, outlines, boxes, plate, th, c, W)
                ln = None
        poly = local + np.array([0.0, pos])
        # the outline the last check built at this mount is the plate's
        outlines.append(outline)
        polys.append(poly)
        lines.append(ln)
        boxes.append((lx0, ly0 + pos, lx1, ly1 + pos))
        placed.append([s, a, pos, L, rmin, poly])
        y_exit_prev = float(poly[-1, 1])
        xe = float(poly[-1, 0])
        band_prev = (xe, xe + widths[k]) if s == "left" else (xe - widths[k], xe)

    entry_y = float(placed[0][2]) + c  # type: ignore[arg-type]  # entry zone above the first mount
    # the belt ends upstream at the end of the entry zone or behind the
    # highest fence plate, whichever is higher: a steep fence on the far rail
    # can be mounted upstream of the first fence (found on the bracket's most
    # robust design, whose 78.7° right fence stood beyond the belt's end)
    # a plate whose face's top is below the entry zone's end by more than
    # its thickness and the clearance does not end the belt: not built
    ends = [i for i, b in enumerate(boxes)
            if not b[3] + grow + c < entry_y + diam - CERTIFICATE * diam]
    top = max(entry_y + diam, max((float(np.asarray(plate(i).bounds)[3])  # type: ignore[attr-defined]
                                   for i in ends), default=-math.inf) + c)
    bottom = y_exit_prev - diam - c
    shift = -bottom
    return placed, float(entry_y), float(top), float(shift)


def _place(lw: LayoutWidths) -> BeltLayout:
    """The second stage of :func:`layout_fences`: the fences placed along the
    belt (:func:`_mounts`)."""
    exits, K, tip = lw.exits, lw.K, lw.tip
    placed, entry_y, top, shift = lw.mounts
    out = []
    for s, a, pos, L, rmin, poly in placed:  # type: ignore[assignment]
        pp = np.asarray(poly) + np.array([0.0, shift])
        out.append(PlacedFence(side=str(s), angle=float(a), position=float(pos) + shift,  # type: ignore[arg-type]
                               length=float(L), tip_radius=float(rmin),  # type: ignore[arg-type]
                               exit_angle=exits[str(s)], tip=tip, tip_scale=float(K),
                               points=_ro(pp)))
    return BeltLayout(
        belt_width=float(lw.belt_width),
        belt_length=float(top + shift),
        min_belt_width=float(lw.min_belt_width),
        fences=tuple(out),
        entry_width=float(lw.entry),
        entry_y=float(entry_y + shift),
        part_radius=float(lw.rho),
        part_width=float(lw.w_hi),
        clearance=float(lw.c),
        settle_push=float(lw.P),
        thickness=float(lw.th),
        face_reserve=float(lw.face_reserve),
    )



def belt_length_bound(layout: BeltLayout, diameter: float, *, tip_end: float = TIP_END) -> float:
    """An upper bound on ``layout.belt_length`` from the placement rules
    (docs/layout.md, "Belt length").

    Each fence adds at most the gap below the previous tip (``D + c``), the
    drop of its straight face along the belt (at most ``reach tan|theta|``)
    and the length of its tip along the belt, ``K (ln(tan(g0/2) /
    tan(g_m/2)) + cos g0 - cos g_m) + K cot(g_m) (sin g_m - sin g_exit)``
    (tractrix from ``g0 = pi/2 - |theta|`` to ``g_m``, then the closing arc;
    about ``4.4 K`` at 45°, at most ``4.6 K``); the belt adds the entry zone
    and a diameter plus the clearance at each end.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> part = Part.from_vertices([[0, 0], [40, 0], [40, 20], [0, 20]])
    >>> lay = layout_fences(part, [("left", -0.7), ("right", 0.7)])
    >>> lay.belt_length <= belt_length_bound(lay, part_widths(part)[2])
    True
    """
    D = float(diameter)
    c = layout.clearance
    total = 3.0 * D + 2.0 * c
    for f in layout.fences:
        K = f.tip_scale
        g0 = HALF_PI - abs(f.angle)
        g_exit = f.exit_angle if f.side == "left" else -f.exit_angle
        gm = min(max(tip_end, g_exit), g0)
        tip = K * (math.log(math.tan(g0 / 2) / math.tan(gm / 2)) + math.cos(g0) - math.cos(gm))
        if gm > g_exit:
            tip += K / math.tan(gm) * (math.sin(gm) - math.sin(g_exit))
        total += D + c + f.reach * abs(math.tan(f.angle)) + tip
    return total
