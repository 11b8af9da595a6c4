"""Read a planar part outline from a DXF file (ezdxf).

The outline is the largest closed loop in the drawing's model space, from:

* closed ``LWPOLYLINE`` / 2D ``POLYLINE`` entities, bulges (arc segments)
  included; a polyline whose last point repeats its first counts as closed;
* ``CIRCLE`` entities, closed ``ELLIPSE`` and ``SPLINE`` entities;
* chains of ``LINE``, ``ARC`` and open polylines, ellipse arcs and splines
  whose end points meet (within the chord tolerance) in a closed loop;
* the same inside ``INSERT`` block references (exploded).

Arcs, bulges and circles are discretised into chords whose sagitta (the chord
error, the largest distance between an arc and its chord) is at most
``chord_tolerance``, with every vertex on the arc: the polygon is inscribed
in the true outline.  Ellipses and splines use ezdxf's flattening with the
same maximum distance.  Coordinates are projected onto the drawing's x-y
plane (WCS); units come from the header variable ``$INSUNITS`` (``mm`` when
it is unset or unitless).

Closed loops that lie inside the outline are *holes*: the jaw touches only
the hull, so they do not change the polygon, but they move the centre of
mass, which is therefore computed for the outline minus its holes and stored
as the part's ``center_of_mass``.  Loops outside the outline are ignored.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.errors import InvalidInput, InvalidPart
from partfeeder.geometry.part import Part
from partfeeder.io.parts import DEFAULT_CHORD_TOLERANCE
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "read_dxf_part", "arc_points", "check_chord_tolerance", "outline_and_holes", "loop_area",
    "part_with_holes",
]

#: $INSUNITS codes (DXF reference) -> unit names
_UNITS = {1: "in", 2: "ft", 4: "mm", 5: "cm", 6: "m", 8: "microinch", 9: "mil", 10: "yd",
          13: "um", 14: "dm"}

Loop = NDArray[np.float64]


def check_chord_tolerance(chord_tolerance: float) -> float:
    """The chord tolerance as a float, or :class:`InvalidInput` if it is not
    a positive finite number."""
    try:
        c = float(chord_tolerance)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"chord tolerance must be a number, got {chord_tolerance!r}") from exc
    if not (math.isfinite(c) and c > 0):
        raise InvalidInput(f"chord tolerance must be a positive number, got {chord_tolerance!r}")
    return c


def _check_relative_chord(msp: Any, c_tol: float, label: str) -> None:
    """Refuse a chord tolerance below ``LIMITS.min_chord`` times the drawing's
    extent (curves would be flattened into millions of points)."""
    from partfeeder.limits import LIMITS

    try:
        from ezdxf import bbox

        ext = bbox.extents(msp, fast=True)
        size = float(max(ext.size.x, ext.size.y)) if ext.has_data else 0.0
    except Exception:  # noqa: BLE001 - no extent: nothing to compare with
        return
    if math.isfinite(size) and size > 0 and c_tol < LIMITS.min_chord * size:
        raise InvalidInput(
            f"chord tolerance {c_tol:.3g} is below {LIMITS.min_chord:g} of the drawing's size "
            f"({size:.6g}) in {label!r}: use a larger --chord-tolerance")


def arc_points(
    center: tuple[float, float], radius: float, start: float, sweep: float, chord_tolerance: float
) -> NDArray[np.float64]:
    """Points on a circular arc, both end points included, with chord error
    (sagitta) at most ``chord_tolerance``.

    The arc starts at angle ``start`` (radians, ccw from +x) and sweeps
    ``sweep`` radians (negative: clockwise).  A chord spanning the angle
    ``d`` has sagitta ``r (1 - cos(d/2))``, so ``d <= 2 acos(1 - tol/r)``.

    Examples
    --------
    >>> p = arc_points((0.0, 0.0), 10.0, 0.0, 2 * math.pi, 0.01)
    >>> len(p) - 1, bool(np.allclose(p[0], p[-1]))
    (71, True)
    >>> mid = (p[0] + p[1]) / 2
    >>> bool(10.0 - np.hypot(*mid) <= 0.01)
    True
    """
    r = float(radius)
    if not (math.isfinite(r) and math.isfinite(start) and math.isfinite(sweep) and r >= 0):
        raise InvalidPart(f"an arc has a NaN, infinite or negative radius or angle "
                          f"(radius {radius!r}, sweep {sweep!r})")
    if r <= chord_tolerance / 2:
        d_max = math.pi  # the whole circle lies within the tolerance of its chords
    else:
        # 1 - cos(d/2) = 2 sin(d/4)^2 = tol/r, without the cancellation of acos(1 - tol/r)
        d_max = 4.0 * math.asin(math.sqrt(chord_tolerance / (2.0 * r)))
    from partfeeder.limits import LIMITS

    count = abs(sweep) / d_max if d_max > 0 else math.inf
    if count > LIMITS.arc_points:
        raise InvalidInput(
            f"an arc of radius {r:.6g} needs more than {LIMITS.arc_points} points at chord "
            f"tolerance {chord_tolerance:.3g}: use a larger --chord-tolerance")
    n = max(1, math.ceil(count))
    t = start + sweep * np.arange(n + 1) / n
    return np.c_[center[0] + r * np.cos(t), center[1] + r * np.sin(t)]


def _bulge_points(p: NDArray[np.float64], q: NDArray[np.float64], bulge: float,
                  chord_tolerance: float) -> NDArray[np.float64]:
    """Points from ``p`` to ``q`` (``p`` included, ``q`` excluded) along the
    arc of a polyline segment with ``bulge = tan(sweep / 4)``."""
    if not math.isfinite(bulge):
        raise InvalidPart(f"a polyline segment has a bulge of {bulge!r}")
    if bulge == 0.0:
        return p[None, :]
    sweep = 4.0 * math.atan(bulge)
    chord = q - p
    L = float(np.hypot(*chord))
    if L == 0.0:
        return p[None, :]
    r = L / (2.0 * abs(math.sin(sweep / 2.0)))
    # centre: from the chord midpoint along the left normal (ccw bulge > 0)
    mid = 0.5 * (p + q)
    nrm = np.array([-chord[1], chord[0]]) / L
    h = r * math.cos(sweep / 2.0)  # signed distance of centre from the chord
    c = mid + nrm * h * (1.0 if sweep > 0 else -1.0)
    start = math.atan2(p[1] - c[1], p[0] - c[0])
    pts = arc_points((float(c[0]), float(c[1])), r, start, sweep, chord_tolerance)
    pts[0] = p
    return pts[:-1]


def _polyline_points(xyb: list[tuple[float, float, float]], closed: bool,
                     chord_tolerance: float) -> NDArray[np.float64]:
    pts = [np.array(v[:2], dtype=np.float64) for v in xyb]
    if len(pts) == 0:
        return np.zeros((0, 2))
    out = []
    n = len(pts)
    last = n if closed else n - 1
    for i in range(last):
        out.append(_bulge_points(pts[i], pts[(i + 1) % n], float(xyb[i][2]), chord_tolerance))
    if not closed:
        out.append(pts[-1][None, :])
    return np.vstack(out)


def _to_wcs(entity: Any, pts: NDArray[np.float64], elevation: float = 0.0) -> NDArray[np.float64]:
    """OCS points (x, y) of a 2D entity to WCS x-y."""
    if len(pts) == 0:
        return pts
    ocs = entity.ocs()
    w = list(ocs.points_to_wcs([(float(x), float(y), elevation) for x, y in pts]))
    return np.array([(v.x, v.y) for v in w], dtype=np.float64)


def _pieces(entities: Any, chord_tolerance: float, depth: int = 0) -> tuple[list[Loop], list[Loop]]:
    """(closed loops, open pieces) of the supported entities, in WCS x-y."""
    closed: list[Loop] = []
    open_: list[Loop] = []

    def add(pts: NDArray[np.float64], is_closed: bool) -> None:
        if len(pts) < 2:
            return
        if not is_closed and len(pts) > 2 and math.dist(pts[0], pts[-1]) <= chord_tolerance:
            is_closed = True
            pts = pts[:-1]
        (closed if is_closed else open_).append(pts)

    for e in entities:
        kind = e.dxftype()
        if kind == "LWPOLYLINE":
            xyb = [tuple(v) for v in e.get_points("xyb")]
            pts = _polyline_points(xyb, bool(e.closed), chord_tolerance)
            add(_to_wcs(e, pts, float(e.dxf.elevation)), bool(e.closed))
        elif kind == "POLYLINE":
            if e.is_2d_polyline:
                xyb = [(v.dxf.location.x, v.dxf.location.y, float(v.dxf.bulge)) for v in e.vertices]
                pts = _polyline_points(xyb, bool(e.is_closed), chord_tolerance)
                add(_to_wcs(e, pts, float(e.dxf.elevation.z)), bool(e.is_closed))
            elif e.is_3d_polyline:
                pts = np.array([(v.dxf.location.x, v.dxf.location.y) for v in e.vertices])
                add(pts.reshape(-1, 2), bool(e.is_closed))
        elif kind == "CIRCLE":
            c = e.dxf.center
            pts = arc_points((c.x, c.y), float(e.dxf.radius), 0.0, 2 * math.pi, chord_tolerance)
            add(_to_wcs(e, pts[:-1], c.z), True)
        elif kind == "ARC":
            c = e.dxf.center
            a0 = math.radians(float(e.dxf.start_angle))
            sweep = (math.radians(float(e.dxf.end_angle)) - a0) % (2 * math.pi)
            if sweep == 0.0:
                sweep = 2 * math.pi
            pts = arc_points((c.x, c.y), float(e.dxf.radius), a0, sweep, chord_tolerance)
            add(_to_wcs(e, pts, c.z), False)
        elif kind == "LINE":
            s, t = e.dxf.start, e.dxf.end
            add(np.array([[s.x, s.y], [t.x, t.y]], dtype=np.float64), False)
        elif kind in ("ELLIPSE", "SPLINE"):
            pts = np.array([(v.x, v.y) for v in e.flattening(chord_tolerance)], dtype=np.float64)
            add(pts.reshape(-1, 2), False)
        elif kind == "INSERT" and depth < 8:
            c2, o2 = _pieces(e.virtual_entities(), chord_tolerance, depth + 1)
            closed += c2
            open_ += o2
    return closed, open_


def _chain(pieces: list[Loop], join: float) -> tuple[list[Loop], list[Loop]]:
    """Join open pieces end to end (end points within ``join``) into closed
    loops; returns (loops, chains that stayed open)."""
    unused = list(range(len(pieces)))
    loops: list[Loop] = []
    stuck: list[Loop] = []
    while unused:
        cur = [pieces[unused.pop(0)]]
        start = cur[0][0]
        while True:
            end = cur[-1][-1]
            if len(cur) > 1 and math.dist(end, start) <= join:
                loops.append(np.vstack([c[:-1] for c in cur]))
                break
            best = None
            for i in unused:
                p = pieces[i]
                if math.dist(p[0], end) <= join:
                    best = (i, p)
                    break
                if math.dist(p[-1], end) <= join:
                    best = (i, p[::-1])
                    break
            if best is None:
                if len(cur) == 1 and math.dist(cur[0][-1], start) <= join and len(cur[0]) > 2:
                    loops.append(cur[0][:-1])
                else:
                    stuck.append(np.vstack(cur))
                break
            unused.remove(best[0])
            cur.append(best[1])
    return loops, stuck


def loop_area(v: Loop) -> float:
    """Signed area of a closed loop (positive when counterclockwise).

    >>> loop_area(np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 1.0]]))
    1.0
    """
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def outline_and_holes(loops: list[Loop]) -> tuple[Loop, list[Loop]]:
    """The loop of largest area, and the other loops that lie inside it."""
    import shapely

    k = int(np.argmax([abs(loop_area(v)) for v in loops]))
    outer = loops[k]
    try:
        shell = shapely.Polygon(outer)
    except (ValueError, shapely.errors.GEOSException):  # pragma: no cover - tiny loops
        return outer, []
    holes = []
    for i, v in enumerate(loops):
        if i == k or len(v) < 3:
            continue
        if shell.is_valid and shell.contains(shapely.Point(v[0])):
            holes.append(v)
    return outer, holes


def part_with_holes(
    outer: Loop,
    holes: list[Loop],
    *,
    name: str,
    units: str,
    label: str,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> Part:
    """The part bounded by ``outer``; its holes only move the centre of mass
    (to the centroid of the outline minus the holes).  ``label`` names the
    drawing in the error message.

    Raises
    ------
    InvalidPart
        The holes overlap each other or the outline, or the outline is
        malformed.

    Examples
    --------
    >>> sq = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]])
    >>> hole = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]) + 0.5
    >>> p = part_with_holes(sq, [hole], name="plate", units="mm", label="plate.dxf")
    >>> [round(float(x), 4) for x in p.center_of_mass]
    [2.1667, 2.1667]
    >>> part_with_holes(sq, [hole, hole + 0.5], name="plate", units="mm",
    ...                 label="plate.dxf")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidPart: part 'plate': the holes in 'plate.dxf' overlap each other ...
    """
    com = None
    if holes:
        import shapely

        poly = shapely.Polygon(outer, holes)
        if not poly.is_valid:
            raise InvalidPart(f"part {name!r}: the holes in {label!r} overlap each other "
                              "or the outline")
        com = np.array(poly.centroid.coords[0], dtype=np.float64)
    return Part.from_vertices(outer, name=name, units=units, center_of_mass=com, tol=tol)


def read_dxf_part(
    path: str | Path,
    chord_tolerance: float = DEFAULT_CHORD_TOLERANCE,
    tol: Tolerance = DEFAULT_TOLERANCE,
    *,
    name: str | None = None,
) -> Part:
    """Read the outline of a planar part from a DXF file (module docstring).

    Parameters
    ----------
    path : str or Path
    chord_tolerance : float
        Largest chord error (sagitta) when discretising arcs and circles, in
        the drawing's units; also the largest gap between end points that
        are joined into a chain.
    tol : Tolerance
        For the validation of the polygon (:meth:`Part.from_vertices`).
    name : str, optional
        Part name (default: the file's stem).

    Returns
    -------
    Part

    Raises
    ------
    InvalidInput
        The file cannot be read or is not a DXF file, or the chord tolerance
        is not a positive number.
    InvalidPart
        No closed outline, or the outline is not a valid polygon (too few
        vertices, self-intersecting, ...), or holes that overlap it.

    Examples
    --------
    >>> import ezdxf, tempfile, os
    >>> doc = ezdxf.new()
    >>> _ = doc.modelspace().add_lwpolyline([(0, 0), (4, 0), (4, 2), (0, 2)], close=True)
    >>> f = os.path.join(tempfile.mkdtemp(), "plate.dxf")
    >>> doc.saveas(f)
    >>> p = read_dxf_part(f)
    >>> p.name, p.n, p.area, p.units
    ('plate', 4, 8.0, 'm')
    """
    import ezdxf

    c_tol = check_chord_tolerance(chord_tolerance)
    p = Path(path)
    label = str(p)
    try:
        doc = ezdxf.readfile(p)
    except OSError as exc:
        if exc.errno is None:  # ezdxf's own "is not a DXF file" (an IOError without errno)
            raise InvalidInput(f"{label!r} is not a valid DXF file") from exc
        raise InvalidInput(f"cannot read DXF file {label!r}: {exc.strerror}") from exc
    except ezdxf.DXFStructureError as exc:
        raise InvalidInput(f"{label!r} is not a valid DXF file: {exc}") from exc
    except Exception as exc:  # ezdxf raises assorted errors on garbage input
        raise InvalidInput(f"{label!r} is not a valid DXF file: {type(exc).__name__}") from exc
    units = _UNITS.get(int(doc.header.get("$INSUNITS", 0) or 0), "mm")
    _check_relative_chord(doc.modelspace(), c_tol, label)
    closed, pieces = _pieces(doc.modelspace(), c_tol)
    loops, stuck = _chain(pieces, c_tol)
    loops = [v for v in closed + loops if len(v) >= 3]
    if not loops:
        if stuck:
            end = stuck[0][-1]
            raise InvalidPart(
                f"DXF file {label!r} has no closed outline: a chain of lines/arcs stays open "
                f"near ({end[0]:.6g}, {end[1]:.6g}) (gap larger than the chord tolerance {c_tol:g})"
            )
        raise InvalidPart(
            f"DXF file {label!r} has no closed outline (closed LWPOLYLINE/POLYLINE, CIRCLE, "
            "or a closed chain of LINE/ARC entities)"
        )
    outer, holes = outline_and_holes(loops)
    part_name = name if name is not None else p.stem
    return part_with_holes(outer, holes, name=part_name, units=units, label=label, tol=tol)
