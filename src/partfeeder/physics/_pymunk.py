"""The pymunk space a planar part moves in, shared by the belt
(:mod:`partfeeder.physics.conveyor`) and the table
(:mod:`partfeeder.physics.planar`) simulations.

The part is one rigid body of mass 1 whose moment of inertia is that of its
uniform-density polygon (summed over convex pieces), its shapes carry
friction 1 (pymunk multiplies the two shapes' coefficients, so the fence,
jaw or table carries the coefficient) and no restitution.  No gravity acts in
the plane (the belt and table are seen from above: support friction is
applied at the footprint points of :func:`support_points`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.geometry.part import Part
from partfeeder.tolerance import DEFAULT_TOLERANCE

__all__ = ["support_friction", "SOLVER_ITERATIONS", "COLLISION_SLOP", "RIM_RADIUS", "PartSpace",
           "part_space",
           "convex_pieces", "support_points"]

#: pymunk solver iterations per step
SOLVER_ITERATIONS = 30
#: pymunk's allowed overlap between shapes, as a fraction of the part's size
#: (``Part.scale``)
COLLISION_SLOP = 0.002
#: radius of the segments of a part modelled by its rim, as a fraction of
#: the part's size
RIM_RADIUS = 0.01


@dataclass
class PartSpace:
    """A pymunk space holding the part's body (see :func:`part_space`)."""

    space: Any
    body: Any
    mass: float
    moment: float
    pieces: list[list[tuple[float, float]]]


def part_space(part: Part, local: NDArray[np.float64], *, angle: float | None = None,
               rim: bool = False) -> PartSpace:
    """A new pymunk space with ``part`` as a dynamic body.

    Parameters
    ----------
    part : Part
    local : (n, 2) array
        The part's vertices relative to its centre of mass.
    angle : float, optional
        The body's initial angle (radians).
    rim : bool
        Model the part by segments along its boundary (radius
        :data:`RIM_RADIUS` times its size) instead of its convex pieces.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> p = Part.from_vertices([[0, 0], [4, 0], [4, 2], [0, 2]])
    >>> rig = part_space(p, np.asarray(p.vertices) - np.asarray(p.center_of_mass))
    >>> rig.mass, round(rig.moment, 6), len(rig.space.shapes)
    (1.0, 1.666667, 1)
    """
    import pymunk

    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    space.iterations = SOLVER_ITERATIONS
    space.collision_slop = COLLISION_SLOP * part.scale
    mass = 1.0
    pieces = convex_pieces(local)
    moment = 0.0
    for pc in pieces:
        moment += pymunk.moment_for_poly(mass * abs(pymunk.area_for_poly(pc)) / part.area, pc)
    body = pymunk.Body(mass, moment)
    if angle is not None:
        body.angle = float(angle)
    space.add(body)
    if rim:
        r = RIM_RADIUS * part.scale
        for a, b in zip(local, np.roll(local, -1, axis=0), strict=True):
            s = pymunk.Segment(body, tuple(a), tuple(b), r)
            s.friction = 1.0
            space.add(s)
    else:
        for pc in pieces:
            shape = pymunk.Poly(body, pc)
            shape.friction = 1.0  # pymunk multiplies: the other shape carries the coefficient
            shape.elasticity = 0.0
            space.add(shape)
    return PartSpace(space, body, mass, moment, pieces)


def convex_pieces(v: NDArray[np.float64]) -> list[list[tuple[float, float]]]:
    """Convex pieces of a simple polygon (ccw): the polygon itself if convex,
    else the triangles of a constrained Delaunay triangulation."""
    import shapely

    poly = shapely.Polygon(v)
    if abs(shapely.convex_hull(poly).area - poly.area) <= DEFAULT_TOLERANCE.length * poly.area:
        return [[(float(x), float(y)) for x, y in v]]
    tris = shapely.constrained_delaunay_triangles(poly)
    out = []
    for t in shapely.get_parts(tris):
        c = np.asarray(t.exterior.coords)[:-1]
        out.append([(float(x), float(y)) for x, y in c])
    return out


def support_points(
    v: NDArray[np.float64], n: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """About ``n`` footprint sample points and their area weights: a square
    grid clipped to the polygon, each point at the centroid of its clipped
    cell, so that the weights' first moments are exactly the polygon's (the
    friction centre is the centre of mass)."""
    import shapely

    poly = shapely.Polygon(v)
    h = math.sqrt(poly.area / max(n, 1))
    lo, hi = v.min(axis=0), v.max(axis=0)
    xs = np.arange(lo[0], hi[0], h)
    ys = np.arange(lo[1], hi[1], h)
    gx, gy = np.meshgrid(xs, ys)
    cells = shapely.box(gx.ravel(), gy.ravel(), gx.ravel() + h, gy.ravel() + h)
    parts = shapely.intersection(cells, poly)
    area = shapely.area(parts)
    keep = area > DEFAULT_TOLERANCE.length * poly.area
    cen = shapely.centroid(parts[keep])
    pts = np.stack([shapely.get_x(cen), shapely.get_y(cen)], axis=1)
    w = area[keep] / area[keep].sum()
    return pts, w


def support_friction(body: Any, ci: NDArray[np.float64], rx: NDArray[np.float64],
                     ry: NDArray[np.float64], vx: float, vy: float, w: float, *,
                     mass: float, moment: float, dt: float) -> None:
    """Set ``body``'s force and torque for one step of support friction: the
    viscous law ``c_i u_i`` of the support points (offsets ``rx, ry`` from the
    centre of mass, coefficients ``ci``) integrated implicitly,
    ``q_new = (M + dt D)^-1 M q`` with ``q = (vx, vy, w)`` the velocity
    relative to the support; ``A = [[a, 0, -bb], [0, a, cc], [-bb, cc, d]]``
    solved by elimination (unconditionally stable)."""
    c0, cx, cy = float(ci.sum()), float(ci @ rx), float(ci @ ry)
    cr = float(ci @ (rx * rx + ry * ry))
    aa = mass + dt * c0
    bb, cc, d = dt * cy, dt * cx, moment + dt * cr
    r1, r2, r3 = mass * vx, mass * vy, moment * w
    wn = (r3 + (bb * r1 - cc * r2) / aa) / (d - (bb * bb + cc * cc) / aa)
    xn = (r1 + bb * wn) / aa
    yn = (r2 - cc * wn) / aa
    body.force = (mass * (xn - vx) / dt, mass * (yn - vy) / dt)
    body.torque = moment * (wn - w) / dt
