"""Convex polyhedral parts (spec 5.1).

A :class:`Polyhedron` is an immutable, validated part: the mesh it was read
from, its uniform-density centre of mass (volume centroid of the mesh unless
given), and its convex hull with coplanar hull triangles merged into
*facets*.  The jaw and the plates only ever touch the hull (spec 5.1.1), so
everything downstream works on ``hull_vertices`` and ``facets``.

Validation happens once, in :meth:`Polyhedron.from_mesh`: non-finite values,
too few points, zero volume, a mesh that is not watertight (every edge must be
shared by exactly two triangles), inconsistently wound or inside-out, and a
centre of mass that is not strictly inside the hull all raise
:class:`~partfeeder.errors.InvalidPart` with one line saying which.

Coplanar merging (``Tolerance.coplanar``): hull triangles are grown into a
facet from a seed triangle as long as every vertex of the new triangle lies
within ``coplanar * diameter`` of the *seed's* plane, so merging cannot drift
along a finely tessellated curved surface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.arrays import readonly
from partfeeder.errors import InvalidPart
from partfeeder.geometry.hull import monotone_chain
from partfeeder.geometry.transforms import (
    matrix_from_quaternion,
    quaternion_from_matrix,
    rotation_about,
)
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "Facet",
    "Polyhedron",
    "box",
    "prism",
    "tetrahedron",
    "random_hull",
    "mesh_volume_centroid",
    "rotation_about",
    "quaternion_from_matrix",
    "matrix_from_quaternion",
]


@dataclass(frozen=True)
class Facet:
    """A facet of the convex hull (maximal set of coplanar hull triangles).

    Attributes
    ----------
    normal : (3,) array
        Outward unit normal, part frame.
    offset : float
        The plane is ``normal . x = offset``.
    vertices : (k,) int array
        Indices into :attr:`Polyhedron.hull_vertices`, counter-clockwise seen
        from outside (strictly convex: collinear points dropped).
    area : float
    """

    normal: NDArray[np.float64]
    offset: float
    vertices: NDArray[np.int64]
    area: float


def mesh_volume_centroid(
    vertices: NDArray[np.float64], faces: NDArray[np.int64]
) -> tuple[float, NDArray[np.float64]]:
    """Signed volume and volume centroid of a closed triangle mesh.

    Positive volume means outward (counter-clockwise seen from outside)
    triangles.

    Examples
    --------
    >>> v, f = box(2, 2, 2).vertices, box(2, 2, 2).faces
    >>> vol, c = mesh_volume_centroid(v, f)
    >>> round(vol, 9), [round(float(x), 9) + 0.0 for x in c]
    (8.0, [0.0, 0.0, 0.0])
    """
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    # translate to the mean point for accuracy
    o = vertices.mean(axis=0)
    a, b, c = a - o, b - o, c - o
    v6 = np.einsum("ij,ij->i", a, np.cross(b, c))
    vol = float(v6.sum()) / 6.0
    if vol == 0.0:
        return 0.0, o
    cen = (v6[:, None] * (a + b + c)).sum(axis=0) / (4.0 * 6.0 * vol)
    return vol, cen + o


def _hull2d_indices(p: NDArray[np.float64], eps: float) -> list[int]:
    """Indices of the strictly convex hull of planar points, ccw (monotone chain)."""
    order = sorted(range(len(p)), key=lambda i: (p[i, 0], p[i, 1]))

    def turns_left(o: int, a: int, b: int) -> bool:
        return float(
            (p[a, 0] - p[o, 0]) * (p[b, 1] - p[o, 1]) - (p[a, 1] - p[o, 1]) * (p[b, 0] - p[o, 0])
        ) > eps

    return monotone_chain(order, turns_left)


#: public name of the 2D hull indices (used by the 3D mechanics and simulation)
hull2d_indices = _hull2d_indices


def _plane_basis(n: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Two unit vectors ``e1, e2`` with ``e1 x e2 = n``."""
    k = int(np.argmin(np.abs(n)))
    a = np.zeros(3)
    a[k] = 1.0
    e1 = np.cross(a, n)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n, e1)


@dataclass(frozen=True)
class Polyhedron:
    """A validated polyhedral part (spec 5.1.1).

    Use :meth:`from_mesh` (or :func:`partfeeder.io.mesh.load_polyhedron`).

    Attributes
    ----------
    name : str
    vertices : (n, 3) array
        Mesh vertices, part frame (the file's frame and units); the hull's
        vertices when the part was given without faces.
    faces : (t, 3) int array
        Mesh triangles (outward); the hull's triangles when none were given.
    center_of_mass : (3,) array
    units : str
    com_given : bool
    hull_vertices : (h, 3) array
        Vertices of the convex hull (extreme points only).
    facets : tuple of Facet
        Hull facets, coplanar triangles merged.

    Examples
    --------
    >>> p = box(3, 2, 1)
    >>> p.n_facets, len(p.hull_vertices)
    (6, 8)
    >>> p.center_of_mass.tolist()
    [0.0, 0.0, 0.0]
    """

    name: str
    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    center_of_mass: NDArray[np.float64]
    hull_vertices: NDArray[np.float64]
    facets: tuple[Facet, ...]
    units: str = "mm"
    com_given: bool = False
    volume: float = 0.0
    _edges: tuple[tuple[int, int, int, int], ...] = field(default=(), repr=False, compare=False)

    # ------------------------------------------------------------------ build
    @classmethod
    def from_mesh(
        cls,
        vertices: ArrayLike,
        faces: ArrayLike | None = None,
        *,
        name: str = "part",
        units: str = "mm",
        center_of_mass: ArrayLike | None = None,
        tol: Tolerance = DEFAULT_TOLERANCE,
    ) -> Polyhedron:
        """Validate a mesh (or a point set) and make a :class:`Polyhedron`.

        Parameters
        ----------
        vertices : (n, 3) array_like
        faces : (t, 3) int array_like, optional
            Triangles, counter-clockwise seen from outside.  Without faces the
            part is the convex hull of the vertices (and so is its volume).
        center_of_mass : (3,) array_like, optional
            Default: the volume centroid of the mesh (uniform density).

        Raises
        ------
        InvalidPart
            Bad shapes or values, fewer than 4 points, zero volume
            (degenerate), a mesh that is not watertight or is inconsistently
            wound, an inside-out mesh, or a centre of mass not strictly
            inside the hull.

        Examples
        --------
        >>> Polyhedron.from_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]])
        Traceback (most recent call last):
        ...
        partfeeder.errors.InvalidPart: part 'part' is degenerate: its points are coplanar
        """
        try:
            v = np.asarray(vertices, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InvalidPart(
                f"part {name!r}: vertices are not a list of [x, y, z] numbers"
            ) from exc
        if v.ndim != 2 or v.shape[1] != 3:
            raise InvalidPart(f"part {name!r}: vertices must be a list of [x, y, z] triples")
        if not np.all(np.isfinite(v)):
            raise InvalidPart(f"part {name!r} has a NaN or infinite coordinate")
        big = float(np.max(np.abs(v))) if v.size else 0.0
        if not math.isfinite(1e3 * len(v) * big * big * big * big):  # Qhull: 4th powers
            raise InvalidPart(f"part {name!r}: coordinate {big:.3g} is too large (overflow)")
        if len(v) < 4:
            raise InvalidPart(f"part {name!r} has {len(v)} vertices; a polyhedron needs at least 4")
        from partfeeder.limits import LIMITS

        LIMITS.check_count("part", name, "vertices", len(v), LIMITS.mesh_vertices)
        scale = float(np.max(np.ptp(v, axis=0)))
        if scale == 0.0:
            raise InvalidPart(f"part {name!r} is degenerate: all vertices coincide")
        if scale < LIMITS.min_size:
            raise InvalidPart(
                f"part {name!r} is {scale:.3g} units across; parts smaller than "
                f"{LIMITS.min_size:.0e} units cannot be computed with (underflow): rescale it")
        eps = tol.coplanar * scale
        if faces is not None and not isinstance(faces, (list, tuple, np.ndarray)):
            raise InvalidPart(f"part {name!r}: faces must be a list of [i, j, k] vertex indices, "
                              f"not {type(faces).__name__}")
        if faces is not None and len(faces) > 0:
            LIMITS.check_count("part", name, "faces", len(faces), LIMITS.mesh_faces)
            try:
                f = np.asarray(faces)
                whole = f.dtype.kind == "f" and bool(np.all(np.isfinite(f)))
                if f.dtype.kind not in "iu" and not (whole and np.all(f == np.round(f))):
                    raise TypeError("not integers")
                f = f.astype(np.int64)
            except (TypeError, ValueError) as exc:
                raise InvalidPart(f"part {name!r}: faces must be lists of vertex indices") from exc
            if f.ndim != 2 or f.shape[1] != 3:
                raise InvalidPart(f"part {name!r}: faces must be triangles [i, j, k]")
            if f.min() < 0 or f.max() >= len(v):
                raise InvalidPart(f"part {name!r}: a face refers to a vertex that does not exist")
            _check_closed(f, name)
            vol, cen = mesh_volume_centroid(v, f)
            if abs(vol) <= eps * scale * scale:
                raise InvalidPart(f"part {name!r} is degenerate: the mesh encloses zero volume")
            if vol < 0:
                raise InvalidPart(
                    f"part {name!r} is inside-out: its triangles are wound clockwise "
                    "seen from outside "
                    f"(volume {vol:.6g})"
                )
        else:
            f = None
            vol, cen = 0.0, np.zeros(3)
        hull_v, facets, tri = _hull(v, eps, name)
        if f is None:  # the part is the hull: its mesh is the hull's
            v, f = hull_v, tri
            vol, cen = mesh_volume_centroid(hull_v, tri)
        if center_of_mass is None:
            c = cen
            given = False
        else:
            try:
                c = np.asarray(center_of_mass, dtype=np.float64).reshape(3)
            except (TypeError, ValueError) as exc:
                raise InvalidPart(f"part {name!r}: center_of_mass must be [x, y, z]") from exc
            if not np.all(np.isfinite(c)):
                raise InvalidPart(f"part {name!r} has a NaN or infinite center_of_mass")
            given = True
        dist = min(fa.offset - float(fa.normal @ c) for fa in facets)
        if dist <= eps:
            raise InvalidPart(
                f"part {name!r}: center_of_mass ({c[0]:.6g}, {c[1]:.6g}, {c[2]:.6g}) "
                "is not strictly "
                "inside its convex hull"
            )
        edges = _edges_of(facets)
        return cls(
            name=name,
            vertices=readonly(v),
            faces=readonly(f, np.int64),
            center_of_mass=readonly(c),
            hull_vertices=readonly(hull_v),
            facets=facets,
            units=units,
            com_given=given,
            volume=float(vol),
            _edges=edges,
        )

    # ------------------------------------------------------------- properties
    @property
    def n_facets(self) -> int:
        """Number of hull facets (after coplanar merging)."""
        return len(self.facets)

    @property
    def scale(self) -> float:
        """Diameter of the bounding box (the length scale of tolerances)."""
        return float(np.max(np.ptp(self.hull_vertices, axis=0)))

    @property
    def normals(self) -> NDArray[np.float64]:
        """(F, 3) outward unit normals of the facets."""
        return np.array([fa.normal for fa in self.facets])

    @property
    def edges(self) -> tuple[tuple[int, int, int, int], ...]:
        """Hull edges as ``(a, b, left_facet, right_facet)``: vertex indices and
        the facets on either side (``a -> b`` is ccw in ``left_facet``)."""
        return self._edges

    def neighbours(self) -> list[list[int]]:
        """Hull-vertex adjacency lists (from the hull edges)."""
        nb: list[list[int]] = [[] for _ in range(len(self.hull_vertices))]
        for a, b, _, _ in self._edges:
            nb[a].append(b)
            nb[b].append(a)
        return nb

    def to_dict(self) -> dict[str, object]:
        """The ``part`` object of the ``--json`` output (docs/formats.md, polyhedral)."""
        return {
            "name": self.name,
            "units": self.units,
            "center_of_mass": [float(x) for x in self.center_of_mass],
            "center_of_mass_given": self.com_given,
            "vertices": [[float(x) for x in p] for p in self.vertices],
            "faces": [[int(i) for i in t] for t in self.faces],
            "hull_vertices": [[float(x) for x in p] for p in self.hull_vertices],
            "n_hull_facets": self.n_facets,
            "volume": self.volume,
        }


def _check_closed(f: NDArray[np.int64], name: str) -> None:
    """Every edge in exactly two triangles, once in each direction."""
    if np.any((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])):
        raise InvalidPart(f"part {name!r} is degenerate: a triangle repeats a vertex")
    d = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    und = np.sort(d, axis=1)
    _, cnt = np.unique(und, axis=0, return_counts=True)
    if np.any(cnt != 2):
        bad = int(np.sum(cnt == 1))
        raise InvalidPart(
            f"part {name!r} is not watertight: {bad} boundary edge(s)"
            if bad
            else f"part {name!r} is not watertight: an edge is shared by more than two triangles"
        )
    _, dcnt = np.unique(d, axis=0, return_counts=True)
    if np.any(dcnt != 1):
        raise InvalidPart(
            f"part {name!r} has inconsistently wound triangles (non-orientable or flipped faces)"
        )


def _hull(
    v: NDArray[np.float64], eps: float, name: str
) -> tuple[NDArray[np.float64], tuple[Facet, ...], NDArray[np.int64]]:
    from scipy.spatial import ConvexHull, QhullError

    o = v.mean(axis=0)
    try:
        h = ConvexHull(v - o)
    except (QhullError, ValueError) as exc:
        raise InvalidPart(
            f"part {name!r} is degenerate: its points are coplanar"
        ) from exc
    if h.volume <= eps * float(np.max(np.ptp(v, axis=0))) ** 2:
        raise InvalidPart(f"part {name!r} is degenerate: its points are coplanar")
    simp = h.simplices
    eq = h.equations  # outward normal, offset (n.x + d = 0)
    nbr = h.neighbors
    p = v - o
    group = np.full(len(simp), -1, dtype=np.int64)
    groups: list[list[int]] = []
    for s0 in range(len(simp)):
        if group[s0] >= 0:
            continue
        gid = len(groups)
        n0, d0 = eq[s0, :3], eq[s0, 3]
        members = [s0]
        group[s0] = gid
        stack = [s0]
        while stack:
            s = stack.pop()
            for t in nbr[s]:
                if group[t] >= 0:
                    continue
                if np.all(np.abs(p[simp[t]] @ n0 + d0) <= eps) and float(eq[t, :3] @ n0) > 0:
                    group[t] = gid
                    members.append(int(t))
                    stack.append(int(t))
        groups.append(members)
    raw: list[tuple[NDArray[np.float64], float, list[int], float]] = []
    for members in groups:
        idx = np.unique(simp[members].ravel())
        tri = p[simp[members]]
        cr = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        # orient each triangle's normal outward
        sgn = np.sign(cr @ eq[members[0], :3])
        nvec = (cr * sgn[:, None]).sum(axis=0)
        area = 0.5 * float(np.linalg.norm(nvec))
        n = nvec / np.linalg.norm(nvec)
        e1, e2 = _plane_basis(n)
        q = np.c_[p[idx] @ e1, p[idx] @ e2]
        ring = _hull2d_indices(q, eps * eps)
        if len(ring) < 3:
            continue
        ids = [int(idx[i]) for i in ring]
        off = float(np.mean(p[ids] @ n))
        raw.append((n, off, ids, area))
    used = sorted({i for _, _, ids, _ in raw for i in ids})
    remap = {old: new for new, old in enumerate(used)}
    hv = v[used]
    facets = []
    tris = []
    for n, off, ids, area in raw:
        r = [remap[i] for i in ids]
        facets.append(Facet(readonly(n), off + float(n @ o), readonly(r, np.int64), area))
        for k in range(1, len(r) - 1):
            tris.append([r[0], r[k], r[k + 1]])
    return hv, tuple(facets), np.array(tris, dtype=np.int64)


def _edges_of(facets: tuple[Facet, ...]) -> tuple[tuple[int, int, int, int], ...]:
    half: dict[tuple[int, int], int] = {}
    for fi, fa in enumerate(facets):
        r = [int(x) for x in fa.vertices]
        for k in range(len(r)):
            half[(r[k], r[(k + 1) % len(r)])] = fi
    out = []
    for (a, b), fi in half.items():
        if a < b:
            fj = half.get((b, a), -1)
            out.append((a, b, fi, fj))
        elif (b, a) not in half:
            out.append((b, a, -1, fi))
    return tuple(sorted(out))


# ------------------------------------------------------------ canonical parts
def box(a: float = 3.0, b: float = 2.0, c: float = 1.0, *, name: str = "box") -> Polyhedron:
    """An axis-parallel box centred at the origin, as a closed mesh.

    Examples
    --------
    >>> round(box(3, 2, 1).volume, 9)
    6.0
    """
    x, y, z = a / 2, b / 2, c / 2
    v = np.array([[sx * x, sy * y, sz * z] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    # quads (outward), split into triangles
    quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    f = [[q[0], q[1], q[2]] for q in quads] + [[q[0], q[2], q[3]] for q in quads]
    return Polyhedron.from_mesh(v, f, name=name)


def prism(polygon: ArrayLike, height: float, *, name: str = "prism") -> Polyhedron:
    """The right prism over a planar polygon (ccw, convex or not), ``0 <= z <= height``.

    Examples
    --------
    >>> p = prism([[0, 0], [4, 0], [1, 2]], 1.0)
    >>> p.n_facets, round(p.volume, 9)
    (5, 4.0)
    """
    import shapely

    poly = np.asarray(polygon, dtype=np.float64)
    n = len(poly)
    if shapely.Polygon(poly).exterior.is_ccw is False:
        poly = poly[::-1]
    v = np.r_[np.c_[poly, np.zeros(n)], np.c_[poly, np.full(n, float(height))]]
    tri = (
        shapely.constrained_delaunay_triangles(shapely.Polygon(poly))
        if hasattr(shapely, "constrained_delaunay_triangles")
        else None
    )
    faces: list[list[int]] = []
    if tri is not None:
        lut = {tuple(np.round(p, 12)): i for i, p in enumerate(poly)}
        for g in shapely.get_parts(tri):
            c = np.asarray(g.exterior.coords)[:3]
            ids = [lut[tuple(np.round(p, 12))] for p in c]
            a, b, cc = poly[ids]
            if (b[0] - a[0]) * (cc[1] - a[1]) - (b[1] - a[1]) * (cc[0] - a[0]) < 0:
                ids = ids[::-1]
            faces.append([ids[0], ids[2], ids[1]])  # bottom: clockwise seen from above
            faces.append([ids[0] + n, ids[1] + n, ids[2] + n])
    else:  # fan (convex polygons only)
        for k in range(1, n - 1):
            faces.append([0, k + 1, k])
            faces.append([n, n + k, n + k + 1])
    for k in range(n):
        j = (k + 1) % n
        faces.append([k, j, j + n])
        faces.append([k, j + n, k + n])
    return Polyhedron.from_mesh(v, faces, name=name)


def tetrahedron(points: ArrayLike | None = None, *, name: str = "tetrahedron") -> Polyhedron:
    """A tetrahedron (default: an irregular one), as the hull of 4 points.

    Examples
    --------
    >>> tetrahedron().n_facets
    4
    """
    p = np.array([[0, 0, 0], [4, 0, 0], [1, 3, 0], [1.5, 1, 2.5]]) if points is None else points
    return Polyhedron.from_mesh(p, name=name)


def random_hull(rng: np.random.Generator, n: int, *, name: str = "random-hull") -> Polyhedron:
    """The convex hull of ``n`` Gaussian points with random axis scalings
    (asymmetric with probability 1).

    Examples
    --------
    >>> random_hull(np.random.default_rng(0), 12).n_facets >= 4
    True
    """
    s = rng.uniform(0.5, 1.5, 3)
    return Polyhedron.from_mesh(rng.normal(size=(max(n, 4), 3)) * s, name=name)


