"""DXF export of a fence layout in belt coordinates (docs/formats.md, spec 3.1).

For cutting and mounting: every fence as a closed outline (a plate of the
given thickness behind its face, straight part and curved tip, ending flush
on its rail), the fence faces as open polylines, the belt rails and the
entry zone.  Coordinates are belt coordinates (``x`` across from the left
rail, ``y`` along the belt, upstream positive) in the part's units.

Layers
------
``BELT``
    The two rails (lines ``x = 0`` and ``x = belt_width``, ``0 <= y <=
    belt_length``) and the belt outline.
``FENCES``
    One closed ``LWPOLYLINE`` per fence outline, in design order.
``FENCE_FACES``
    One open ``LWPOLYLINE`` per fence face (the surface the part slides on).
``ENTRY``
    The entry zone (a closed rectangle) where parts are put on the belt.
``LABELS``
    Fence numbers, sides and angles (degrees, for people).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from partfeeder.errors import InvalidInput

if TYPE_CHECKING:  # pragma: no cover
    from partfeeder.feeders.fences.layout import BeltLayout

__all__ = ["write_layout_dxf", "read_layout_dxf"]

_UNITS = {"mm": 4, "in": 1, "inch": 1, "cm": 5, "m": 6}


def write_layout_dxf(
    layout: BeltLayout,
    path: str | Path,
    *,
    units: str = "mm",
    thickness: float | None = None,
) -> Path:
    """Write a belt layout as DXF; returns the path.

    Parameters
    ----------
    layout : BeltLayout
    path : path
    units : str
        Written to ``$INSUNITS`` (4 = mm, 1 = inch, 5 = cm, 6 = m).
    thickness : float, optional
        Fence plate thickness in part units (default: the layout's).

    Examples
    --------
    >>> import math, tempfile
    >>> from pathlib import Path
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.feeders.fences.layout import layout_fences
    >>> part = Part.from_vertices([[0, 0], [40, 0], [40, 20], [0, 20]])
    >>> lay = layout_fences(part, [("left", -0.25 * math.pi), ("right", 0.2 * math.pi)])
    >>> with tempfile.TemporaryDirectory() as d:
    ...     back = read_layout_dxf(write_layout_dxf(lay, Path(d) / "belt.dxf"))
    >>> len(back["FENCES"]), len(back["BELT"])
    (2, 3)
    """
    import ezdxf

    th = layout.thickness if thickness is None else float(thickness)
    if not (math.isfinite(th) and th > 0):
        raise InvalidInput("fence thickness must be a positive number")
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    W, L = layout.belt_width, layout.belt_length
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = _UNITS.get(units, 0)
    for name, color in (("BELT", 8), ("FENCES", 1), ("FENCE_FACES", 5), ("ENTRY", 3),
                        ("LABELS", 7)):
        doc.layers.add(name, color=color)
    msp = doc.modelspace()
    msp.add_line((0.0, 0.0), (0.0, L), dxfattribs={"layer": "BELT"})
    msp.add_line((W, 0.0), (W, L), dxfattribs={"layer": "BELT"})
    msp.add_lwpolyline([(0.0, 0.0), (W, 0.0), (W, L), (0.0, L)], close=True,
                       dxfattribs={"layer": "BELT"})
    first = layout.fences[0]
    x0 = 0.0 if first.side == "left" else W - layout.entry_width
    msp.add_lwpolyline([(x0, layout.entry_y), (x0 + layout.entry_width, layout.entry_y),
                        (x0 + layout.entry_width, L), (x0, L)], close=True,
                       dxfattribs={"layer": "ENTRY"})
    h = 0.6 * layout.part_radius
    for k, f in enumerate(layout.fences, start=1):
        out = f.outline(thickness=th, belt_width=W)
        msp.add_lwpolyline([(float(a), float(b)) for a, b in out], close=True,
                           dxfattribs={"layer": "FENCES"})
        msp.add_lwpolyline([(float(a), float(b)) for a, b in np.asarray(f.points)],
                           dxfattribs={"layer": "FENCE_FACES"})
        mx, my = f.mount
        label = f"{k} {f.side} {math.degrees(f.angle):.2f} deg"
        msp.add_text(label, height=h, dxfattribs={"layer": "LABELS"}).set_placement(
            (mx + (h if f.side == "left" else -h * len(label) * 0.8), my + h))
    doc.saveas(p)
    return p


def read_layout_dxf(path: str | Path) -> dict[str, list[NDArray[np.float64]]]:
    """Read back a layout DXF: per layer, the vertex arrays of its polylines
    and lines (in file order).

    Raises
    ------
    InvalidInput
        If the file cannot be read as DXF.
    """
    import ezdxf

    try:
        doc = ezdxf.readfile(str(path))
    except (OSError, ezdxf.DXFError) as exc:
        raise InvalidInput(f"cannot read layout DXF {str(path)!r}: {exc}") from exc
    out: dict[str, list[NDArray[np.float64]]] = {}
    for e in doc.modelspace():
        layer = e.dxf.layer
        if e.dxftype() == "LWPOLYLINE":
            pts = np.array([(x, y) for x, y, *_ in e.get_points()], dtype=np.float64)  # type: ignore[attr-defined]
        elif e.dxftype() == "LINE":
            pts = np.array([[e.dxf.start.x, e.dxf.start.y], [e.dxf.end.x, e.dxf.end.y]])
        else:
            continue
        out.setdefault(layer, []).append(pts)
    return out
