"""Array-level helpers over Open CASCADE: solids from polygons and boxes,
boolean cuts, rigid placement, and their measures.

Every function takes plain numbers or ``(n, 2)``/``(n, 3)`` arrays and returns
``TopoDS_Shape`` objects; Open CASCADE (``cadquery-ocp``, the ``cad`` extra)
is imported lazily, so importing this module never needs it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.errors import InvalidInput

__all__ = [
    "box",
    "prism",
    "cylinder",
    "cut",
    "fuse",
    "placed",
    "volume",
    "solids_of",
    "bounding_box",
]


def _pnt(p: Sequence[float]) -> Any:
    from OCP.gp import gp_Pnt

    return gp_Pnt(float(p[0]), float(p[1]), float(p[2]) if len(p) > 2 else 0.0)


def box(lo: ArrayLike, hi: ArrayLike) -> Any:
    """The axis-aligned box with corners ``lo`` and ``hi`` (3-vectors)."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox

    a = np.asarray(lo, dtype=np.float64)
    b = np.asarray(hi, dtype=np.float64)
    if not np.all(b > a):
        raise InvalidInput(f"box corners {a.tolist()} and {b.tolist()} make no solid")
    return BRepPrimAPI_MakeBox(_pnt(a), _pnt(b)).Shape()  # type: ignore[arg-type]


def _wire(points: NDArray[np.float64], z: float) -> Any:
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakePolygon

    poly = BRepBuilderAPI_MakePolygon()
    for x, y in points:
        poly.Add(_pnt((x, y, z)))
    poly.Close()
    return poly.Wire()


def prism(
    outline: ArrayLike,
    z0: float,
    z1: float,
    holes: Sequence[ArrayLike] = (),
) -> Any:
    """The polygon ``outline`` (with ``holes``) in the plane ``z = z0``,
    extruded up to ``z = z1``."""
    import shapely
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Vec

    poly = shapely.Polygon(np.asarray(outline, dtype=np.float64),
                           [np.asarray(h, dtype=np.float64) for h in holes])
    poly = shapely.geometry.polygon.orient(shapely.make_valid(poly).buffer(0), 1.0)
    if poly.is_empty or poly.geom_type != "Polygon" or z1 <= z0:
        raise InvalidInput("cannot extrude an empty, split or flat outline")
    mk = BRepBuilderAPI_MakeFace(_wire(np.asarray(poly.exterior.coords)[:-1], z0))
    for r in poly.interiors:
        w = _wire(np.asarray(r.coords)[:-1], z0)
        mk.Add(w)
    face = mk.Face()
    if poly.interiors:
        from OCP.ShapeFix import ShapeFix_Face

        fix = ShapeFix_Face(face)
        fix.FixOrientation()
        fix.Perform()
        face = fix.Face()
    return BRepPrimAPI_MakePrism(face, gp_Vec(0.0, 0.0, float(z1 - z0))).Shape()


def cylinder(center: ArrayLike, radius: float, z0: float, z1: float) -> Any:
    """A vertical cylinder of ``radius`` over ``center`` from ``z0`` to ``z1``."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeCylinder
    from OCP.gp import gp_Ax2, gp_Dir

    c = np.asarray(center, dtype=np.float64)
    ax = gp_Ax2(_pnt((c[0], c[1], z0)), gp_Dir(0.0, 0.0, 1.0))
    return BRepPrimAPI_MakeCylinder(ax, float(radius), float(z1 - z0)).Shape()


def cut(shape: Any, *tools: Any) -> Any:
    """``shape`` minus every tool."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut

    for t in tools:
        shape = BRepAlgoAPI_Cut(shape, t).Shape()
    return shape


def fuse(shape: Any, *others: Any) -> Any:
    """The union of the shapes."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Fuse

    for t in others:
        shape = BRepAlgoAPI_Fuse(shape, t).Shape()
    return shape


def placed(shape: Any, rotation: ArrayLike, translation: ArrayLike) -> Any:
    """``shape`` moved by ``x -> R x + t`` (a rigid motion; ``R`` is 3x3)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
    from OCP.gp import gp_Trsf

    R = np.asarray(rotation, dtype=np.float64)
    t = np.asarray(translation, dtype=np.float64)
    tr = gp_Trsf()
    tr.SetValues(*R[0], t[0], *R[1], t[1], *R[2], t[2])
    return BRepBuilderAPI_Transform(shape, tr, True).Shape()


def volume(shape: Any) -> float:
    """The volume of a solid (or the sum over a compound's solids)."""
    from partfeeder.io.step import mass_properties

    return mass_properties(shape)[0]


def bounding_box(shape: Any) -> NDArray[np.float64]:
    """``[[xmin, ymin, zmin], [xmax, ymax, zmax]]`` of a shape (exact, no
    enlargement)."""
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    b = Bnd_Box()
    BRepBndLib.AddOptimal_s(shape, b, False, False)
    lo, hi = b.CornerMin(), b.CornerMax()
    x0, y0, z0, x1, y1, z1 = lo.X(), lo.Y(), lo.Z(), hi.X(), hi.Y(), hi.Z()
    return np.array([[x0, y0, z0], [x1, y1, z1]], dtype=np.float64)


def solids_of(shape: Any) -> list[Any]:
    """The solids of a shape (one for a solid, each piece of a compound), in
    order along ``x`` then ``y`` of their centres."""
    from OCP.TopAbs import TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer

    from partfeeder.io.step import mass_properties

    out = []
    ex = TopExp_Explorer(shape, TopAbs_SOLID)
    while ex.More():
        out.append(ex.Current())
        ex.Next()
    return sorted(out, key=lambda s: tuple(mass_properties(s)[1][:2]))
