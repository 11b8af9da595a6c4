"""Solid models of feeders, ready to write as one STEP assembly.

Each builder returns a list of ``(name, TopoDS_Shape)`` pairs in the frame
and units of the design it comes from, for :func:`partfeeder.io.step.write_step`.

*Fences over a belt* (R.-P. Berretty, *Geometric design of part feeders*,
PhD thesis, Utrecht University, 2000, §3.1): belt coordinates (``x`` across
from the left rail, ``y`` along the belt, upstream positive, ``z`` up from
the belt surface).  The belt is a slab below ``z = 0``; each rail is a bar
beside it whose top is at the fence clearance ``z = c``; each fence is a
plate of the layout's thickness behind its face (straight part and curved
tip, exactly the DXF outline) standing from ``z = c`` to ``z = c + h`` and a
mounting tab over its rail with two vertical holes for screws into the rail.

*Trap inserts* (§6.1): track coordinates (``x`` along the track, ``y``
across from the railing at ``y = 0``, ``z`` up from the track surface): the
insert is the track strip around the trap, ``track_thickness`` deep, with
the cut-out through it, and the railing a wall along ``y < 0``.

*Plates with fences* (§5.4): the world frame of the plate design (``z`` up):
each plate is a slab of the plate thickness under its plate frame's ``x-y``
plane with its curved tip, carrying its fences as plates normal to it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.cad import occ
from partfeeder.errors import InvalidInput
from partfeeder.tolerance import DEFAULT_TOLERANCE

if TYPE_CHECKING:  # pragma: no cover
    from partfeeder.feeders.fences.layout import BeltLayout, PlacedFence
    from partfeeder.traps.model import Trap

__all__ = [
    "FenceHardware",
    "fence_hardware",
    "fence_solids",
    "trap_solids",
    "plate_solids",
]

Named = list[tuple[str, Any]]


class FenceHardware:
    """Dimensions of the built belt section (part units).

    Attributes
    ----------
    height : float
        Fence height above its clearance (default: one part radius, so the
        part's centre of mass height is well covered for flat parts).
    clearance : float
        Gap between the belt surface and the fence's lower edge (default 2 %
        of the part radius), so the fence never rubs on the belt.
    belt_thickness : float
        Thickness of the belt slab.
    rail_width : float
        Width of each rail bar beside the belt.
    hole_diameter : float
        Diameter of the mounting holes in each fence's tab.
    """

    def __init__(self, height: float, clearance: float, belt_thickness: float,
                 rail_width: float, hole_diameter: float) -> None:
        for k, v in (("height", height), ("clearance", clearance),
                     ("belt_thickness", belt_thickness), ("rail_width", rail_width),
                     ("hole_diameter", hole_diameter)):
            if not (math.isfinite(v) and v > 0):
                raise InvalidInput(f"fence hardware {k} must be a positive length, not {v}")
        if hole_diameter >= rail_width:
            raise InvalidInput("mounting holes must be narrower than the rail")
        self.height = float(height)
        self.clearance = float(clearance)
        self.belt_thickness = float(belt_thickness)
        self.rail_width = float(rail_width)
        self.hole_diameter = float(hole_diameter)

    def to_dict(self) -> dict[str, float]:
        """The dimensions as a JSON object."""
        return {"height": self.height, "clearance": self.clearance,
                "belt_thickness": self.belt_thickness, "rail_width": self.rail_width,
                "hole_diameter": self.hole_diameter}


def fence_hardware(layout: BeltLayout, height: float | None = None) -> FenceHardware:
    """Default hardware dimensions for ``layout``, in proportion to the part."""
    r = float(layout.part_radius)
    th = float(layout.thickness)
    rail = max(3.0 * th, 0.3 * r)
    return FenceHardware(
        height=r if height is None else float(height),
        clearance=0.02 * r,
        belt_thickness=max(th, 0.1 * r),
        rail_width=rail,
        hole_diameter=0.4 * rail,
    )


def _fence_plate(f: PlacedFence, thickness: float, belt_width: float, z0: float, z1: float,
                 rail_width: float, hole: float) -> Any:
    outline = f.outline(thickness=thickness, belt_width=belt_width)
    at_rail = outline[np.abs(outline[:, 0] - (0.0 if f.side == "left" else belt_width))
                      <= DEFAULT_TOLERANCE.length * max(belt_width, 1.0)]
    y0, y1 = (float(at_rail[:, 1].min()), float(at_rail[:, 1].max())) if len(at_rail) >= 2 \
        else (f.position - thickness, f.position + thickness)
    half = max(0.5 * (y1 - y0), 1.5 * hole)
    yc = 0.5 * (y0 + y1)
    xa, xb = ((-rail_width, 0.0) if f.side == "left"
              else (belt_width, belt_width + rail_width))
    tab = np.array([[xa, yc - half], [xb, yc - half], [xb, yc + half], [xa, yc + half]])
    import shapely

    shape2d = shapely.union_all([shapely.Polygon(outline), shapely.Polygon(tab)])
    body = occ.prism(np.asarray(shape2d.exterior.coords)[:-1], z0, z1)
    xc = 0.5 * (xa + xb)
    holes = [occ.cylinder((xc, yc + s * 0.5 * half), 0.5 * hole, z0 - 1.0, z1 + 1.0)
             for s in (-1.0, 1.0)]
    return occ.cut(body, *holes)


def fence_solids(layout: BeltLayout, hardware: FenceHardware | None = None) -> Named:
    """The belt section of a fence layout as named solids (belt, rails, fences).

    Each fence solid is exactly the DXF outline
    (:meth:`~partfeeder.feeders.fences.layout.PlacedFence.outline`) extruded,
    plus its mounting tab.
    """
    hw = fence_hardware(layout) if hardware is None else hardware
    W, L = float(layout.belt_width), float(layout.belt_length)
    t, c, h, rw = hw.belt_thickness, hw.clearance, hw.height, hw.rail_width
    out: Named = [
        ("belt", occ.box((0.0, 0.0, -t), (W, L, 0.0))),
        ("rail left", occ.box((-rw, 0.0, -t), (0.0, L, c))),
        ("rail right", occ.box((W, 0.0, -t), (W + rw, L, c))),
    ]
    for k, f in enumerate(layout.fences, start=1):
        solid = _fence_plate(f, float(layout.thickness), W, c, c + h, rw, hw.hole_diameter)
        out.append((f"fence {k} {f.side} {math.degrees(f.angle):.2f} deg", solid))
    return out


def trap_solids(
    trap: Trap,
    *,
    track_thickness: float,
    railing_height: float,
    railing_thickness: float | None = None,
    margin: float | None = None,
) -> Named:
    """The track insert with the trap cut out, and the railing beside it.

    Parameters
    ----------
    trap : Trap
        With a finite ``track_width``.
    track_thickness : float
        Depth of the insert below the track surface.
    railing_height : float
        Height of the railing above the track surface.
    margin : float, optional
        Track length kept on each side of the cut-out (default: half the track
        width, as in the DXF).
    """
    import shapely

    W = float(trap.track_width)
    if not math.isfinite(W) or W <= 0:
        raise InvalidInput("a trap insert needs a finite track width")
    xs = np.concatenate([T[:, 0] for T in trap.polygons])
    m = 0.5 * W if margin is None else float(margin)
    x0, x1 = float(xs.min()) - m, float(xs.max()) + m
    rt = 0.1 * W if railing_thickness is None else float(railing_thickness)
    strip = shapely.box(x0, 0.0, x1, W)
    holes = []
    for T in trap.polygons:
        g = shapely.Polygon(T).intersection(strip)
        for piece in getattr(g, "geoms", [g]):
            if piece.geom_type == "Polygon" and not piece.is_empty:
                # the cut-out goes through the strip edge where the trap does
                grown = piece
                coords = np.asarray(grown.exterior.coords)[:-1]
                holes.append(occ.prism(_open_edges(coords, W), -track_thickness - 1.0, 1.0))
    insert = occ.cut(occ.box((x0, 0.0, -track_thickness), (x1, W, 0.0)), *holes)
    railing = occ.box((x0, -rt, -track_thickness), (x1, 0.0, railing_height))
    pieces = occ.solids_of(insert)  # a gap across the whole track leaves two pieces
    named: Named = [("track insert", pieces[0])] if len(pieces) == 1 else [
        (f"track insert {k}", p) for k, p in enumerate(pieces, start=1)]
    return [*named, ("railing", railing)]


def _open_edges(coords: NDArray[np.float64], W: float) -> NDArray[np.float64]:
    """Push vertices that lie on the strip's far edge ``y = W`` slightly out, so
    the boolean cut opens that edge cleanly instead of leaving a film."""
    c = coords.copy()
    eps = DEFAULT_TOLERANCE.coplanar * max(W, 1.0)
    c[np.abs(c[:, 1] - W) <= eps, 1] = W * (1.0 + 1e-3)
    return c


_YZX = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def _plate_profile(length: float, thickness: float, tip_radius: float, slope: float,
                   n: int = 24) -> NDArray[np.float64]:
    """Profile of a plate in its ``(y, z)`` plane: the slab ``0 <= y <= L``,
    ``-t <= z <= 0`` and the curved tip at ``y = 0`` turning down through
    ``pi/2 - slope`` with radius ``R`` (centre at ``(0, -R)``)."""
    R, t = float(tip_radius), float(thickness)
    gam = 0.5 * math.pi - float(slope)
    phi = np.linspace(0.0, gam, n)
    top = np.stack([-R * np.sin(phi), -R * (1.0 - np.cos(phi))], axis=1)
    r2 = max(R - t, 0.0)
    bot = np.stack([-r2 * np.sin(phi[::-1]), -R + r2 * np.cos(phi[::-1])], axis=1)
    return np.concatenate([[[length, 0.0]], top, bot, [[length, -t]]])


def plate_solids(
    plates: Sequence[dict[str, Any]],
    *,
    thickness: float,
    fence_height: float,
    fence_thickness: float | None = None,
) -> Named:
    """The cascade of plates with their fences, from the ``plates`` list of a
    plate design's JSON (world frame, part units).

    Parameters
    ----------
    plates : sequence of dict
        Each with ``frame_matrix``, ``origin``, ``width``, ``length``,
        ``tip_radius``, ``slope`` and ``fences`` (each with ``points`` and the
        other :class:`~partfeeder.feeders.fences.layout.PlacedFence` fields).
    thickness : float
        Plate thickness.
    fence_height : float
        Height of the fences above the plate.
    """
    from partfeeder.feeders.fences.layout import PlacedFence

    if thickness <= 0 or fence_height <= 0:
        raise InvalidInput("plate thickness and fence height must be positive")
    ft = thickness if fence_thickness is None else float(fence_thickness)
    out: Named = []
    for i, p in enumerate(plates, start=1):
        F = np.asarray(p["frame_matrix"], dtype=np.float64)
        o = np.asarray(p["origin"], dtype=np.float64)
        W, L = float(p["width"]), float(p["length"])
        R = max(float(p["tip_radius"]), 2.0 * thickness)
        prof = _plate_profile(L, thickness, R, float(p["slope"]))
        slab = occ.prism(prof, 0.0, W)  # (y, z) profile extruded along x
        out.append((f"plate {i}", occ.placed(slab, F @ _YZX, o)))
        for k, fd in enumerate(p["fences"], start=1):
            pf = PlacedFence(fd["side"], float(fd["angle"]), float(fd["position"]),
                             float(fd["length"]), float(fd["tip_radius"]),
                             float(fd["exit_angle"]), str(fd["tip"]), float(fd["tip_scale"]),
                             np.asarray(fd["points"], dtype=np.float64))
            body = occ.prism(pf.outline(thickness=ft, belt_width=W), 0.0, fence_height)
            out.append((f"plate {i} fence {k} {pf.side} {math.degrees(pf.angle):.2f} deg",
                        occ.placed(body, F, o)))
    return out
