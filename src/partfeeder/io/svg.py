"""Read a planar part outline from an SVG file (svgpathtools).

The outline is the first closed subpath, in document order, of the SVG's
shapes (``<path>``, ``<polygon>``, ``<rect>``, ``<circle>``, ``<ellipse>``;
``transform`` attributes of the shapes and their groups are applied).  A
subpath is closed when it ends within the chord tolerance of its start.
Further closed subpaths of the same shape that lie inside the outline are
holes: they do not change the polygon (the jaw only touches the hull) but
move the centre of mass, which is then computed with them (as for DXF).

Segments are discretised so that the chord error (the largest distance
between a segment and its chords) is at most ``chord_tolerance``: lines are
kept, and elliptical arcs and quadratic and cubic Béziers are sampled at
``n`` equal parameter steps with ``n`` from the bound ``M h^2 / 8`` on the
chord error of a curve whose second derivative is at most ``M`` (for a
Bézier ``M`` follows from its control points, for an arc of sweep ``D`` and
largest radius ``r`` it is ``r D^2``).  Every vertex lies on the curve.

**Axes.** SVG's y axis points down; partfeeder's part frame has y up
(docs/formats.md), so every point ``(x, y)`` of the file becomes ``(x, -y)``: the
part looks as it does in an SVG viewer, seen from above.  Coordinates are
SVG user units, taken as the part's length units (``units``, default
``"mm"``); ``viewBox`` and ``width``/``height`` scaling are not applied.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.errors import InvalidInput, InvalidPart
from partfeeder.geometry.part import Part
from partfeeder.io.dxf import (
    check_chord_tolerance,
    loop_area,
    outline_and_holes,
    part_with_holes,
)
from partfeeder.io.parts import DEFAULT_CHORD_TOLERANCE
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["read_svg_part", "segment_points"]


def _c2(z: complex) -> tuple[float, float]:
    return (float(z.real), float(z.imag))


def segment_points(seg: Any, chord_tolerance: float) -> NDArray[np.float64]:
    """Points along one svgpathtools segment, start included, end excluded,
    with chord error at most ``chord_tolerance`` (module docstring), in SVG
    coordinates (y down).

    Examples
    --------
    >>> from svgpathtools import Line, CubicBezier
    >>> segment_points(Line(0j, 3 + 4j), 0.1).tolist()
    [[0.0, 0.0]]
    >>> len(segment_points(CubicBezier(0j, 10j, 10 + 10j, 10 + 0j), 0.1))
    11
    """
    from svgpathtools import Arc, CubicBezier, Line, QuadraticBezier

    if isinstance(seg, Line):
        return np.array([_c2(seg.start)])
    if isinstance(seg, CubicBezier):
        p0, p1, p2, p3 = seg.start, seg.control1, seg.control2, seg.end
        M = 6.0 * max(abs(p2 - 2 * p1 + p0), abs(p3 - 2 * p2 + p1))
    elif isinstance(seg, QuadraticBezier):
        M = 2.0 * abs(seg.end - 2 * seg.control + seg.start)
    elif isinstance(seg, Arc):
        r = max(abs(seg.radius.real), abs(seg.radius.imag))
        M = r * math.radians(float(seg.delta)) ** 2
    else:  # pragma: no cover - svgpathtools has no other segment types
        raise InvalidInput(f"unsupported SVG path segment {type(seg).__name__}")
    from partfeeder.limits import LIMITS

    count = math.sqrt(M / (8.0 * chord_tolerance)) if math.isfinite(M) else math.inf
    if not count <= LIMITS.arc_points:
        raise InvalidInput(
            f"an SVG curve needs more than {LIMITS.arc_points} points at chord tolerance "
            f"{chord_tolerance:.3g} (or has non-finite coordinates): use a larger "
            "--chord-tolerance")
    n = max(1, math.ceil(count))
    t = np.arange(n) / n
    return np.array([_c2(seg.point(float(x))) for x in t], dtype=np.float64)


def _check_shapes(root: Any, label: str) -> None:
    """Refuse basic shapes that SVG itself calls errors (a negative width,
    height or radius) or whose sizes are not finite numbers."""
    sizes = {"rect": ("width", "height", "rx", "ry"), "circle": ("r",),
             "ellipse": ("rx", "ry")}
    for el in root.iter():
        tag = str(el.tag).rsplit("}", 1)[-1]
        for attr in sizes.get(tag, ()):
            raw = el.get(attr)
            if raw is None or raw.strip() in ("", "auto"):
                continue
            try:
                v = float(raw.strip().rstrip("px"))
            except ValueError:
                continue  # units other than user units: svgpathtools decides
            if not math.isfinite(v) or v < 0:
                raise InvalidPart(f"SVG file {label!r}: <{tag}> has {attr}={raw!r} "
                                  "(must be a finite number >= 0)")


def _subpath_points(sub: Any, chord_tolerance: float) -> NDArray[np.float64]:
    pts = [segment_points(seg, chord_tolerance) for seg in sub]
    return np.vstack(pts) if pts else np.zeros((0, 2))


def read_svg_part(
    path: str | Path,
    chord_tolerance: float = DEFAULT_CHORD_TOLERANCE,
    tol: Tolerance = DEFAULT_TOLERANCE,
    *,
    name: str | None = None,
    units: str = "mm",
) -> Part:
    """Read the outline of a planar part from an SVG file (module docstring).

    Parameters
    ----------
    path : str or Path
    chord_tolerance : float
        Largest chord error when discretising curves, in user units; also the
        largest gap between a subpath's end and start for it to count as
        closed.
    tol : Tolerance
        For the validation of the polygon (:meth:`Part.from_vertices`).
    name : str, optional
        Part name (default: the file's stem).
    units : str
        Length units of the user coordinates.

    Returns
    -------
    Part
        In the part frame with y up: the file's ``(x, y)`` becomes ``(x, -y)``.

    Raises
    ------
    InvalidInput
        The file cannot be read or is not SVG, or a bad chord tolerance.
    InvalidPart
        No closed path, or the outline is not a valid polygon.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "tri.svg")
    >>> _ = open(f, "w").write('<svg xmlns="http://www.w3.org/2000/svg">'
    ...                        '<path d="M 0 0 L 4 0 L 0 3 Z"/></svg>')
    >>> p = read_svg_part(f)
    >>> p.name, p.area, sorted(p.vertices.tolist())
    ('tri', 6.0, [[0.0, -3.0], [0.0, 0.0], [4.0, 0.0]])
    """
    from xml.etree.ElementTree import ParseError

    import svgpathtools

    c_tol = check_chord_tolerance(chord_tolerance)
    p = Path(path)
    label = str(p)
    import warnings

    try:
        with warnings.catch_warnings():  # svgpathtools warns on odd input: we refuse or read
            warnings.simplefilter("ignore")
            doc = svgpathtools.Document(str(p))
            _check_shapes(doc.tree.getroot(), label)
            # Document.paths() visits groups after loose shapes: restore document order
            order = {id(el): i for i, el in enumerate(doc.tree.getroot().iter())}
            paths = sorted(doc.paths(), key=lambda q: order.get(id(getattr(q, "element", None)),
                                                                len(order)))
    except (InvalidInput, InvalidPart):
        raise
    except OSError as exc:
        raise InvalidInput(f"cannot read SVG file {label!r}: {exc.strerror or exc}") from exc
    except ParseError as exc:
        raise InvalidInput(f"{label!r} is not a valid SVG file: {exc}") from exc
    except Exception as exc:  # svgpathtools raises assorted errors on bad path data
        raise InvalidInput(
            f"{label!r} is not a valid SVG file: {type(exc).__name__}: {exc}"
        ) from exc
    for shape in paths:
        try:
            subs = shape.continuous_subpaths()
        except Exception:  # noqa: S112 - an empty or degenerate shape: skip it
            continue
        loops = []
        for sub in subs:
            if len(sub) == 0 or abs(sub.end - sub.start) > c_tol:
                continue
            pts = _subpath_points(sub, c_tol)
            if len(pts) >= 3:
                loops.append(pts * np.array([1.0, -1.0]) + 0.0)  # y down -> y up (no -0.0)
        if not loops:
            continue
        first = loops[0]
        outer, holes = outline_and_holes([first] + [v for v in loops[1:]
                                                    if abs(loop_area(v)) < abs(loop_area(first))])
        part_name = name if name is not None else p.stem
        return part_with_holes(outer, holes, name=part_name, units=units, label=label, tol=tol)
    raise InvalidPart(f"SVG file {label!r} has no closed path (a path ending where it starts, "
                      "or a polygon, rect, circle or ellipse)")

