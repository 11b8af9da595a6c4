"""DXF export of a trap cut-out in track coordinates (spec 6.1, Fig. 6.6).

Layers: ``TRACK`` (outline of the track strip ``0 <= y <= track_width``
around the cut-out), ``RAILING`` (the line ``y = 0``), ``TRAP`` (one closed
polyline per cut-out, clipped to the track).  Units from the part
(``$INSUNITS``: 4 = mm, 1 = inch, 5 = cm, 6 = m).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover - the writer reads a Trap's fields only
    from partfeeder.traps.model import Trap

__all__ = ["write_trap_dxf", "read_trap_dxf_polygons"]

_UNITS = {"mm": 4, "in": 1, "inch": 1, "cm": 5, "m": 6}


def write_trap_dxf(trap: Trap, path: str | Path, units: str = "mm",
                   margin: float | None = None) -> Path:
    """Write the cut-out(s) of ``trap`` to a DXF file; returns the path."""
    import ezdxf
    import shapely

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    W = trap.track_width
    xs = np.concatenate([T[:, 0] for T in trap.polygons])
    m = (0.5 * W if margin is None else float(margin))
    x0, x1 = float(xs.min()) - m, float(xs.max()) + m
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = _UNITS.get(units, 0)
    for name, color in (("TRACK", 8), ("RAILING", 7), ("TRAP", 1)):
        doc.layers.add(name, color=color)
    msp = doc.modelspace()
    msp.add_lwpolyline([(x0, 0), (x1, 0), (x1, W), (x0, W)], close=True,
                       dxfattribs={"layer": "TRACK"})
    msp.add_line((x0, 0), (x1, 0), dxfattribs={"layer": "RAILING"})
    strip = shapely.box(x0, 0, x1, W)
    for T in trap.polygons:
        g = shapely.Polygon(T).intersection(strip)
        for h in getattr(g, "geoms", [g]):
            if h.geom_type == "Polygon" and not h.is_empty:
                pts = [(float(a), float(b)) for a, b in list(h.exterior.coords)[:-1]]
                msp.add_lwpolyline(pts, close=True, dxfattribs={"layer": "TRAP"})
    doc.saveas(p)
    return p


def read_trap_dxf_polygons(path: str | Path) -> list[list[tuple[float, float]]]:
    """The closed polylines of layer ``TRAP`` (for checking an export)."""
    import ezdxf

    doc = ezdxf.readfile(Path(path))
    return [[(float(x), float(y)) for x, y, *_ in e.get_points()]  # type: ignore[attr-defined]
            for e in doc.modelspace().query('LWPOLYLINE[layer=="TRAP"]')]
