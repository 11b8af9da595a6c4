"""STEP test parts made with Open CASCADE itself: a prism, a wedge (the
embedded example hull) and a bracket with a hole and fillets."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest


def require() -> None:
    pytest.importorskip("OCP", reason="Open CASCADE (the cad extra) is not installed")


def prism_solid(polygon: Any, height: float) -> Any:
    from partfeeder.cad.occ import prism

    return prism(np.asarray(polygon, dtype=np.float64), 0.0, height)


def hull_solid(points: Any) -> Any:
    """The convex hull of ``points`` as an Open CASCADE solid (sewn triangles)."""
    from OCP.BRepBuilderAPI import (
        BRepBuilderAPI_MakeFace,
        BRepBuilderAPI_MakePolygon,
        BRepBuilderAPI_MakeSolid,
        BRepBuilderAPI_Sewing,
    )
    from OCP.gp import gp_Pnt
    from OCP.TopoDS import TopoDS
    from scipy.spatial import ConvexHull

    p = np.asarray(points, dtype=np.float64)
    h = ConvexHull(p)

    sew = BRepBuilderAPI_Sewing(1e-6)
    for simplex, eq in zip(h.simplices, h.equations, strict=True):
        a, b, d = p[simplex]
        if np.dot(np.cross(b - a, d - a), eq[:3]) < 0:  # outward winding
            b, d = d, b
        poly = BRepBuilderAPI_MakePolygon(gp_Pnt(*a), gp_Pnt(*b), gp_Pnt(*d), True)
        sew.Add(BRepBuilderAPI_MakeFace(poly.Wire()).Face())
    sew.Perform()
    shell = TopoDS.Shell(sew.SewedShape())
    return BRepBuilderAPI_MakeSolid(shell).Solid()


def bracket_solid() -> Any:
    """A 50 x 30 x 8 L-bracket with a 6 mm hole and two 2 mm vertical fillets."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.BRepFilletAPI import BRepFilletAPI_MakeFillet
    from OCP.TopAbs import TopAbs_EDGE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    from partfeeder.cad.occ import cut, cylinder, prism

    body = prism(np.array([[0, 0], [50, 0], [50, 10], [10, 10], [10, 30], [0, 30]], float),
                 0.0, 8.0)
    fil = BRepFilletAPI_MakeFillet(body)
    ex = TopExp_Explorer(body, TopAbs_EDGE)
    while ex.More():
        e = TopoDS.Edge(ex.Current())
        c = BRepAdaptor_Curve(e)
        p0, p1 = c.Value(c.FirstParameter()), c.Value(c.LastParameter())
        vertical = abs(p0.X() - p1.X()) < 1e-9 and abs(p0.Y() - p1.Y()) < 1e-9
        if vertical and (p0.X(), p0.Y()) in ((50.0, 0.0), (50.0, 10.0)):
            fil.Add(2.0, e)
        ex.Next()
    return cut(fil.Shape(), cylinder((30.0, 5.0), 3.0, -1.0, 9.0))


def write(path: Path, *named: tuple[str, Any]) -> Path:
    from partfeeder.io.step import write_step

    return write_step(list(named), path)
