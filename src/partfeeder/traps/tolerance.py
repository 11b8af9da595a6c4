"""How much a designed trap tolerates (spec 6.5).

For a trap that feeds exactly one orientation, three robustness numbers,
each found by bisection with the exact analysis (spec 6.2) as the judge:

``grow``
    The largest offset ``d`` (mitred outward offset of every cut-out edge by
    ``d``) for which the wanted orientation is still fed.  Growing a trap only
    removes support, so every other orientation stays rejected.
``shrink``
    The largest inward offset for which every other orientation is still
    rejected (shrinking only adds support, so the wanted one stays fed).
``shift_up``, ``shift_down``
    The largest shift of the trap away from / towards the railing that keeps
    the feeding property.  A part riding ``e`` off the railing (or a trap
    milled ``e`` out of place) is the same as a trap shifted by ``-e``, so
    these also bound the part's position across the track.  A shift along the
    track changes nothing (the part passes every translate).

The spec leaves the parametric-search algorithm open; bisection to
``rel_tol`` of the part's size is what is implemented.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from partfeeder.tolerance import DEFAULT_TOLERANCE, ROUNDING, Tolerance
from partfeeder.traps.analysis import analyse
from partfeeder.traps.model import PlacedPart, Trap

__all__ = ["TrapTolerance", "trap_tolerance", "offset_trap"]


@dataclass(frozen=True)
class TrapTolerance:
    """Robustness of a trap design (lengths in track units)."""

    grow: float
    shrink: float
    shift_up: float
    shift_down: float

    def to_dict(self) -> dict[str, float]:
        return {"grow": self.grow, "shrink": self.shrink, "shift_up": self.shift_up,
                "shift_down": self.shift_down}


def offset_trap(trap: Trap, d: float) -> Trap | None:
    """The trap offset outward by ``d`` (inward if negative; mitred corners),
    or ``None`` if it vanishes."""
    import shapely

    g = trap.shapely().buffer(d, join_style="mitre", mitre_limit=10.0)
    polys = [p for p in getattr(g, "geoms", [g]) if p.geom_type == "Polygon" and p.area > 0]
    if not polys:
        return None
    polys = [shapely.Polygon(p.exterior) for p in polys]
    return Trap(tuple(np.asarray(p.exterior.coords)[:-1].copy() for p in
                      (shapely.geometry.polygon.orient(q) for q in polys)),
                trap.kind, dict(trap.parameters), trap.track_width)


def _feeds_only(trap: Trap | None, want: int, pls: list[PlacedPart], check: str,
                tol: Tolerance) -> bool:
    if trap is None:
        return check == "fed" and True
    if check in ("fed", "both"):
        if not analyse(pls[want], trap, tol).fed:
            return False
    if check in ("rejected", "both"):
        for i, p in enumerate(pls):
            if i != want and analyse(p, trap, tol).fed:
                return False
    return True


def _bisect(ok: Any, hi: float, rel: float) -> float:
    """Largest x in [0, hi] with ok(x) (assuming ok is monotone), to ``rel*hi``."""
    if ok(hi):
        return hi
    lo = 0.0
    while hi - lo > rel * max(hi, 1e-300) and hi - lo > ROUNDING:
        mid = 0.5 * (lo + hi)
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return lo


def trap_tolerance(trap: Trap, placements: list[PlacedPart], want: int,
                   tol: Tolerance = DEFAULT_TOLERANCE, rel_tol: float = 1e-3) -> TrapTolerance:
    """Grow / shrink / shift tolerances of a trap feeding ``placements[want]``.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.traps.design import design_trap
    >>> d = design_trap(Part.from_vertices([[0, 0], [4, 0], [4, 2], [0, 2]]), "balcony",
    ...                 physical=False)
    >>> t = trap_tolerance(d.trap, d.placements, 1)
    >>> round(t.shift_up, 2), round(t.shift_down, 2)
    (0.5, 0.5)
    """
    size = max(p.height for p in placements) + max(p.x_range[1] - p.x_range[0]
                                                   for p in placements)
    grow = _bisect(lambda d: _feeds_only(offset_trap(trap, d), want, placements, "fed", tol),
                   size, rel_tol)
    shrink = _bisect(lambda d: (t := offset_trap(trap, -d)) is not None
                     and _feeds_only(t, want, placements, "rejected", tol), size, rel_tol)
    up = _bisect(lambda d: _feeds_only(trap.translated(0, d), want, placements, "both", tol),
                 size, rel_tol)
    down = _bisect(lambda d: _feeds_only(trap.translated(0, -d), want, placements, "both", tol),
                   size, rel_tol)
    return TrapTolerance(float(grow), float(shrink), float(up), float(down))


_ = math
