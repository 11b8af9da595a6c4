"""STEP (ISO 10303) parts in and solid assemblies out, through Open CASCADE.

Open CASCADE comes from the ``cadquery-ocp`` wheel (the ``cad`` extra:
``pip install 'partfeeder[cad]'``); every function here imports it lazily
and, without it, raises :class:`~partfeeder.errors.InvalidInput` with the
install command in one line.

Reading
-------
*Polyhedral parts* (``jaw3d``, ``plates``): one solid of the file (the only
one, or one chosen by index or by name), its exact volume and centre of
mass from Open CASCADE's mass properties (uniform density), tessellated with
a chord tolerance (largest distance between the surface and its triangles,
in the file's units) and then checked like every mesh
(:meth:`partfeeder.geometry.polyhedron.Polyhedron.from_mesh`).

*Planar parts* (every planar command): either

- the solid's **footprint** on a coordinate plane (``plane="xy"``, the
  default, seen from +z; ``"yz"`` seen from +x; ``"zx"`` seen from +y): the
  outline of its orthogonal projection, with the holes that go through the
  whole projection, and the centre of mass = the projection of the solid's
  exact centre of mass (a part lying on that plane), or
- a **planar face** (``face=N``, N counted from 0 over the solid's planar
  faces in file order): its outer boundary, seen from outside the solid
  (outward normal towards the viewer), in the plane frame of the face; its
  inner boundaries are holes and move the centre of mass to the centroid of
  the face minus its holes (a sheet-metal part cut from that face).

Arcs and splines become chords within the chord tolerance, as for DXF.

Writing
-------
:func:`write_step` writes named solids as one STEP assembly (each solid a
named component, names kept in the product structure), readable by any CAD
system; :func:`read_step_solids` reads them back (for checks).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.errors import InvalidInput, InvalidPart
from partfeeder.tolerance import DEFAULT_TOLERANCE, ROUNDING, Tolerance

__all__ = [
    "STEP_FORMATS",
    "CAD_INSTALL_HINT",
    "have_occ",
    "require_occ",
    "StepSolid",
    "read_step_solids",
    "load_step_polyhedron",
    "load_step_part",
    "write_step",
    "tessellate",
    "mass_properties",
]

#: file endings read as STEP
STEP_FORMATS = (".step", ".stp")
#: the one-line hint given when Open CASCADE is missing
CAD_INSTALL_HINT = (
    "STEP files need Open CASCADE: install it with python3 -m pip install 'partfeeder[cad]'"
)
#: planes a footprint can be taken on: (axis dropped, in-plane axes, viewed from)
PLANES = {"xy": (2, (0, 1)), "yz": (0, (1, 2)), "zx": (1, (2, 0))}


def have_occ() -> bool:
    """Whether Open CASCADE (``cadquery-ocp``) can be imported."""
    try:
        import OCP.STEPControl  # noqa: F401
    except ImportError:
        return False
    return True


def require_occ() -> None:
    """Raise :class:`InvalidInput` with the install hint when Open CASCADE is missing."""
    if not have_occ():
        raise InvalidInput(CAD_INSTALL_HINT)


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Silence Open CASCADE's transfer statistics, which it prints on the C
    standard output (they would break ``--json``)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


@dataclass(frozen=True)
class StepSolid:
    """One solid of a STEP file.

    Attributes
    ----------
    index : int
        Position among the file's solids (from 0).
    name : str
        Its product name in the file ('' when unnamed).
    shape : Any
        The ``TopoDS_Shape``.
    volume : float
        Exact volume (file units cubed).
    center_of_mass : (3,) ndarray
        Exact centre of mass for uniform density.
    """

    index: int
    name: str
    shape: Any
    volume: float
    center_of_mass: NDArray[np.float64]


def mass_properties(shape: Any) -> tuple[float, NDArray[np.float64]]:
    """Volume and centre of mass of a solid (Open CASCADE ``BRepGProp``)."""
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    c = props.CentreOfMass()
    return float(props.Mass()), np.array([c.X(), c.Y(), c.Z()], dtype=np.float64)


def _step_file(path: str | Path) -> Path:
    p = Path(path)
    if not p.is_file():
        raise InvalidInput(f"cannot read STEP file {str(p)!r}: no such file")
    return p


def _label_name(label: Any) -> str:
    from OCP.TCollection import TCollection_ExtendedString  # noqa: F401
    from OCP.TDataStd import TDataStd_Name

    attr = TDataStd_Name()
    if label.FindAttribute(TDataStd_Name.GetID_s(), attr):
        return str(attr.Get().ToExtString())
    return ""


def read_step_solids(path: str | Path) -> list[StepSolid]:
    """Every solid of a STEP file, with its name and exact mass properties.

    Names come from the file's product structure (assembly components keep
    their own names; a part's solids share the part's name).

    Raises
    ------
    InvalidInput
        Open CASCADE missing, no such file, not a STEP file, or no solid in it.

    Examples
    --------
    >>> from partfeeder.io.step import have_occ
    >>> import tempfile, pathlib
    >>> if have_occ():
    ...     from partfeeder.cad.occ import box
    ...     with tempfile.TemporaryDirectory() as d:
    ...         blk = box((0, 0, 0), (10, 20, 30))
    ...         f = write_step([("block", blk)], pathlib.Path(d) / "b.step")
    ...         s = read_step_solids(f)
    ...     print(len(s), s[0].name, round(s[0].volume, 6))
    ... else:
    ...     print(1, "block", 6000.0)
    1 block 6000.0
    """
    require_occ()
    p = _step_file(path)
    from OCP.collections import Sequence_TDF_Label as TDF_LabelSequence
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPCAFControl import STEPCAFControl_Reader
    from OCP.TCollection import TCollection_ExtendedString
    from OCP.TDocStd import TDocStd_Document
    from OCP.TopAbs import TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer
    from OCP.XCAFDoc import XCAFDoc_DocumentTool

    try:
        head = p.read_bytes()[:64]
    except OSError as exc:
        raise InvalidInput(f"cannot read STEP file {str(p)!r}: {exc}") from exc
    if b"ISO-10303-21" not in head:
        raise InvalidInput(f"{str(p)!r} is not a STEP file (no ISO-10303-21 header)")
    doc = TDocStd_Document(TCollection_ExtendedString("partfeeder"))
    reader = STEPCAFControl_Reader()
    reader.SetNameMode(True)
    with _quiet():
        status = reader.ReadFile(str(p))
        if status != IFSelect_RetDone:
            raise InvalidInput(f"cannot read STEP file {str(p)!r}: Open CASCADE reports {status}")
        if not reader.Transfer(doc):
            raise InvalidInput(f"cannot read STEP file {str(p)!r}: transfer failed")
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    found: list[tuple[str, Any]] = []

    def walk(label: Any, name: str, loc: Any) -> None:
        from OCP.TopLoc import TopLoc_Location

        own = _label_name(label) or name
        if tool.IsReference_s(label):
            ref = type(label)()
            tool.GetReferredShape_s(label, ref)
            walk(ref, own, loc.Multiplied(tool.GetLocation_s(label)) if loc else
                 tool.GetLocation_s(label))
            return
        if tool.IsAssembly_s(label):
            comps = TDF_LabelSequence()
            tool.GetComponents_s(label, comps)
            for i in range(1, comps.Length() + 1):
                walk(comps.Value(i), own, loc if loc else TopLoc_Location())
            return
        shape = tool.GetShape_s(label)
        if loc is not None:
            shape = shape.Moved(loc)
        ex = TopExp_Explorer(shape, TopAbs_SOLID)
        while ex.More():
            found.append((own, ex.Current()))
            ex.Next()

    roots = TDF_LabelSequence()
    tool.GetFreeShapes(roots)
    for i in range(1, roots.Length() + 1):
        walk(roots.Value(i), "", None)
    if not found:
        raise InvalidInput(f"STEP file {str(p)!r} holds no solid")
    out = []
    for k, (name, shape) in enumerate(found):
        vol, com = mass_properties(shape)
        out.append(StepSolid(k, name, shape, vol, com))
    return out


def _choose(solids: list[StepSolid], solid: int | str | None, label: str) -> StepSolid:
    names = ", ".join(f"{s.index}:{s.name or '(unnamed)'}" for s in solids)
    if solid is None:
        if len(solids) > 1:
            raise InvalidInput(f"{label!r} holds {len(solids)} solids ({names}); choose one "
                               "with --solid INDEX or --solid NAME")
        return solids[0]
    if isinstance(solid, int) or (isinstance(solid, str) and solid.isdigit()):
        k = int(solid)
        if not 0 <= k < len(solids):
            raise InvalidInput(f"{label!r} has no solid {k}; it holds {names}")
        return solids[k]
    hits = [s for s in solids if s.name == solid]
    if len(hits) != 1:
        raise InvalidInput(f"{label!r} has {'no' if not hits else len(hits)} solid named "
                           f"{solid!r}; it holds {names}")
    return hits[0]


def _check_chord(chord_tolerance: float, size: float) -> float:
    c = float(chord_tolerance)
    if not (math.isfinite(c) and c > 0):
        raise InvalidInput(f"chord tolerance must be a positive length, not {chord_tolerance}")
    if c < DEFAULT_TOLERANCE.coplanar * size:
        raise InvalidInput(f"chord tolerance {c:g} is below 1e-6 of the part's size "
                           f"({size:g}); it would make an enormous mesh")
    if c > 0.1 * size:
        raise InvalidInput(f"chord tolerance {c:g} is over a tenth of the part's size "
                           f"({size:g}); the mesh would not resemble the part")
    return c


def _size(shape: Any) -> float:
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    b = Bnd_Box()
    BRepBndLib.Add_s(shape, b)
    lo, hi = b.CornerMin(), b.CornerMax()
    x0, y0, z0, x1, y1, z1 = lo.X(), lo.Y(), lo.Z(), hi.X(), hi.Y(), hi.Z()
    return float(math.dist((x0, y0, z0), (x1, y1, z1)))


def tessellate(shape: Any, chord_tolerance: float) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Triangles of a solid's surface within ``chord_tolerance``.

    Returns vertices ``(n, 3)`` merged across faces (Open CASCADE meshes every
    edge once, so neighbouring faces share its nodes) and triangles ``(t, 3)``
    counter-clockwise seen from outside.
    """
    from OCP.BRep import BRep_Tool
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopLoc import TopLoc_Location
    from OCP.TopoDS import TopoDS

    BRepMesh_IncrementalMesh(shape, float(chord_tolerance), False, 0.5, True)
    verts: list[NDArray[np.float64]] = []
    tris: list[NDArray[np.int64]] = []
    base = 0
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        face = TopoDS.Face(ex.Current())
        loc = TopLoc_Location()
        tri = BRep_Tool.Triangulation_s(face, loc)
        if tri is None:
            raise InvalidPart("Open CASCADE could not mesh a face of the solid")
        trsf = loc.Transformation()
        pts = []
        for i in range(1, tri.NbNodes() + 1):
            q = tri.Node(i).Transformed(trsf)
            pts.append((q.X(), q.Y(), q.Z()))
        t = np.array([tri.Triangle(i).Get() for i in range(1, tri.NbTriangles() + 1)],
                     dtype=np.int64) - 1
        if face.Orientation() == TopAbs_REVERSED:
            t = t[:, ::-1]
        verts.append(np.array(pts, dtype=np.float64))
        tris.append(t + base)
        base += len(pts)
        ex.Next()
    v = np.concatenate(verts)
    f = np.concatenate(tris)
    # merge the shared edge nodes (identical up to rounding of the transformation)
    scale = float(np.ptp(v, axis=0).max()) or 1.0
    key = np.round(v / (scale * DEFAULT_TOLERANCE.length)).astype(np.int64)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    f = inv.reshape(-1)[f]
    keep = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
    return v[first], f[keep]


def load_step_polyhedron(
    path: str | Path,
    *,
    solid: int | str | None = None,
    chord_tolerance: float | None = None,
    units: str = "mm",
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> Any:
    """A polyhedral part from one solid of a STEP file.

    Parameters
    ----------
    solid : int or str, optional
        Index or product name of the solid (needed when the file holds several).
    chord_tolerance : float, optional
        Tessellation chord tolerance in file units (default: 0.2 % of the
        solid's bounding-box diagonal).
    units : str
        The file's length unit (STEP files state theirs; Open CASCADE reads
        them in millimetres, the default).

    Returns
    -------
    Polyhedron
        The tessellated solid, with the exact centre of mass of the solid
        (not of its triangles) and the exact volume.
    """
    from dataclasses import replace

    from partfeeder.geometry.polyhedron import Polyhedron

    s = _choose(read_step_solids(path), solid, str(path))
    size = _size(s.shape)
    chord = _check_chord(0.002 * size if chord_tolerance is None else chord_tolerance, size)
    v, f = tessellate(s.shape, chord)
    name = s.name or Path(path).stem
    poly = Polyhedron.from_mesh(v, f, name=name, units=units, center_of_mass=s.center_of_mass,
                                tol=tol)
    return replace(poly, volume=s.volume)


def _planar_faces(shape: Any) -> list[Any]:
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Plane
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    out = []
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        f = TopoDS.Face(ex.Current())
        if BRepAdaptor_Surface(f).GetType() == GeomAbs_Plane:
            out.append(f)
        ex.Next()
    return out


def _wire_points(wire: Any, face: Any, chord: float) -> NDArray[np.float64]:
    """Points along a wire in its order on ``face``, arcs and splines to chords."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.BRepTools import BRepTools_WireExplorer
    from OCP.GCPnts import GCPnts_QuasiUniformDeflection
    from OCP.TopAbs import TopAbs_REVERSED

    pts: list[tuple[float, float, float]] = []
    we = BRepTools_WireExplorer(wire, face)
    while we.More():
        e = we.Current()
        c = BRepAdaptor_Curve(e)
        d = GCPnts_QuasiUniformDeflection(c, chord)
        if d.IsDone() and d.NbPoints() >= 2:
            q = [d.Value(i) for i in range(1, d.NbPoints() + 1)]
        else:  # pragma: no cover - degenerate edge
            q = [c.Value(c.FirstParameter()), c.Value(c.LastParameter())]
        xyz = [(p.X(), p.Y(), p.Z()) for p in q]
        if e.Orientation() == TopAbs_REVERSED:
            xyz.reverse()
        pts.extend(xyz[:-1])
        we.Next()
    return np.array(pts, dtype=np.float64)


def load_step_part(
    path: str | Path,
    *,
    solid: int | str | None = None,
    face: int | None = None,
    plane: str = "xy",
    chord_tolerance: float | None = None,
    units: str = "mm",
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> Any:
    """A planar part from a STEP file: a solid's footprint or one planar face.

    Parameters
    ----------
    solid : int or str, optional
        As for :func:`load_step_polyhedron`.
    face : int, optional
        Index among the solid's planar faces: its outline (seen from outside)
        with holes; without it, the footprint on ``plane``.
    plane : {"xy", "yz", "zx"}
        The plane of the footprint, seen from the positive third axis.
    chord_tolerance : float, optional
        Largest sagitta of a chord (file units; default 0.2 % of the size).

    Returns
    -------
    Part
        The outline; the centre of mass is the projection of the solid's exact
        centre of mass (footprint) or the centroid of the face minus its
        holes (face).
    """
    import shapely

    from partfeeder.io.dxf import part_with_holes

    if plane not in PLANES:
        raise InvalidInput(f"unknown plane {plane!r}: use one of {', '.join(PLANES)}")
    s = _choose(read_step_solids(path), solid, str(path))
    size = _size(s.shape)
    chord = _check_chord(0.002 * size if chord_tolerance is None else chord_tolerance, size)
    name = s.name or Path(path).stem
    label = str(path)
    if face is not None:
        return _face_part(s, int(face), chord, name=name, units=units, label=label, tol=tol)
    drop, (a, b) = PLANES[plane]
    v, f = tessellate(s.shape, chord)
    p2 = v[:, [a, b]]
    tri = p2[f]
    area2 = ((tri[:, 1, 0] - tri[:, 0, 0]) * (tri[:, 2, 1] - tri[:, 0, 1])
             - (tri[:, 2, 0] - tri[:, 0, 0]) * (tri[:, 1, 1] - tri[:, 0, 1]))
    up = tri[area2 > ROUNDING * size * size]  # facing the viewer: the projection is their union
    foot = shapely.union_all(shapely.polygons(np.concatenate([up, up[:, :1]], axis=1)))
    # drop the seams between triangles only
    foot = shapely.simplify(foot, DEFAULT_TOLERANCE.length * size)
    if foot.geom_type != "Polygon":
        raise InvalidPart(f"part {name!r}: the footprint of {label!r} on the {plane} plane "
                          f"falls into {len(getattr(foot, 'geoms', []))} pieces")
    outer = np.asarray(foot.exterior.coords)[:-1]
    holes = [np.asarray(r.coords)[:-1] for r in foot.interiors]
    part = part_with_holes(outer, holes, name=name, units=units, label=label, tol=tol)
    com = s.center_of_mass[[a, b]]
    from partfeeder.geometry.part import Part

    return Part.from_vertices(part.vertices, name=name, units=units, center_of_mass=com, tol=tol)


def _face_part(s: StepSolid, k: int, chord: float, *, name: str, units: str, label: str,
               tol: Tolerance) -> Any:
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.BRepTools import BRepTools
    from OCP.TopAbs import TopAbs_REVERSED, TopAbs_WIRE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    from partfeeder.io.dxf import loop_area, part_with_holes

    faces = _planar_faces(s.shape)
    if not 0 <= k < len(faces):
        raise InvalidInput(f"solid {s.index} of {label!r} has {len(faces)} planar faces "
                           f"(0 to {len(faces) - 1}); there is no face {k}")
    fc = faces[k]
    pln = BRepAdaptor_Surface(fc).Plane().Position()
    o, xd, yd, zd = pln.Location(), pln.XDirection(), pln.YDirection(), pln.Direction()
    origin = np.array([o.X(), o.Y(), o.Z()])
    ex_ = np.array([xd.X(), xd.Y(), xd.Z()])
    ey_ = np.array([yd.X(), yd.Y(), yd.Z()])
    ez_ = np.array([zd.X(), zd.Y(), zd.Z()])
    if fc.Orientation() == TopAbs_REVERSED:  # outward normal is -z of the plane frame
        ey_, ez_ = -ey_, -ez_
    del ez_
    outer_w = BRepTools.OuterWire_s(fc)
    loops = []
    ex = TopExp_Explorer(fc, TopAbs_WIRE)
    outer_loop = None
    while ex.More():
        w = TopoDS.Wire(ex.Current())
        p3 = _wire_points(w, fc, chord)
        p2 = np.stack([(p3 - origin) @ ex_, (p3 - origin) @ ey_], axis=1)
        if w.IsSame(outer_w):
            outer_loop = p2
        else:
            loops.append(p2)
        ex.Next()
    if outer_loop is None:  # pragma: no cover - every face has an outer wire
        raise InvalidPart(f"face {k} of {label!r} has no outer boundary")
    if loop_area(outer_loop) < 0:
        outer_loop = outer_loop[::-1]
    return part_with_holes(outer_loop, loops, name=name, units=units, label=label, tol=tol)


def write_step(
    solids: Sequence[tuple[str, Any]], path: str | Path, *, units: str = "mm"
) -> Path:
    """Write named solids as one STEP assembly; returns the path.

    Parameters
    ----------
    solids : sequence of (name, TopoDS_Shape)
        The components, in order; each keeps its name in the file.
    path : path
    units : str
        ``"mm"`` (the default), ``"m"``, ``"cm"`` or ``"in"``: the unit the
        file declares (coordinates are written as given).
    """
    require_occ()
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.Interface import Interface_Static
    from OCP.STEPCAFControl import STEPCAFControl_Writer
    from OCP.STEPControl import STEPControl_AsIs
    from OCP.TCollection import TCollection_ExtendedString
    from OCP.TDataStd import TDataStd_Name
    from OCP.TDocStd import TDocStd_Document
    from OCP.XCAFDoc import XCAFDoc_DocumentTool

    unit = {"mm": "MM", "m": "M", "cm": "CM", "in": "INCH", "inch": "INCH"}.get(units)
    if unit is None:
        raise InvalidInput(f"STEP export supports mm, cm, m and in, not {units!r}")
    if not solids:
        raise InvalidInput("nothing to write to STEP")
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    doc = TDocStd_Document(TCollection_ExtendedString("partfeeder"))
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound

    comp = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(comp)
    for _, shape in solids:
        builder.Add(comp, shape)
    top = tool.NewShape()
    TDataStd_Name.Set_s(top, TCollection_ExtendedString(p.stem))
    for name, shape in solids:
        part = tool.AddShape(shape, False)
        TDataStd_Name.Set_s(part, TCollection_ExtendedString(str(name)))
        from OCP.TopLoc import TopLoc_Location

        comp_label = tool.AddComponent(top, part, TopLoc_Location())
        TDataStd_Name.Set_s(comp_label, TCollection_ExtendedString(str(name)))
    tool.UpdateAssemblies()
    writer = STEPCAFControl_Writer()
    writer.SetNameMode(True)
    with _quiet():
        Interface_Static.SetCVal_s("write.step.unit", unit)
        Interface_Static.SetCVal_s("write.step.schema", "AP214IS")
        if not writer.Transfer(doc, STEPControl_AsIs):
            raise InvalidInput(f"Open CASCADE could not transfer the solids for {str(p)!r}")
        # write to a temporary name first: a failed write leaves no half file
        fd, tmp = tempfile.mkstemp(suffix=".step", dir=p.parent)
        os.close(fd)
        status = writer.Write(tmp)
    if status != IFSelect_RetDone:
        os.unlink(tmp)
        raise InvalidInput(f"cannot write STEP file {str(p)!r}: Open CASCADE reports {status}")
    os.replace(tmp, p)
    return p
