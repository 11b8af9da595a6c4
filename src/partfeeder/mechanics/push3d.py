"""Pushing a polyhedral part with the generic two-plane jaw (spec 5.1).

Jaw frame (docs/formats.md, "Polyhedral parts"): the primary plane is ``z = 0``
and pushes along ``+z``; the secondary plane is ``x = 0`` and pushes along
``+x``.  An orientation is the rotation ``R`` taking part coordinates to jaw
coordinates.  The *contact direction* of the primary plane, in the part
frame, is ``u = R^T e_z`` (the inward normal of the supporting plane).

Primary plane (spec 5.1.2).  The radius function ``r(u) = max_v (c - v) . u``
is the height of the centre of mass over the plane.  The part aligns by
steepest descent of ``r`` on the sphere of contact directions: with the set
``S`` of hull vertices on the plane, each vertex ``v`` in ``S`` gives the
tangential gradient ``g_v`` of ``(c - v) . u``; the descent direction is
minus the minimum-norm point ``g*`` of the convex hull of the ``g_v`` (the
steepest descent of a maximum of smooth functions).  ``g* = 0`` is an
equilibrium; otherwise ``g*`` is supported by one vertex (a rotation about
that vertex) or two (a rotation about that edge): a *simple rotation*, whose
contact direction traces a great arc.  It ends exactly where another hull
vertex reaches the plane, which is found in closed form.  The roll is
tracked by composing the rotations (``R <- R Rot(k, -t)``, ``k`` the axis in
the part frame, horizontal in the jaw frame: no spin about the normal).
Lemma 5.6 bounds the number of simple rotations by the number of hull
features; the loop stops with an error beyond that bound, never endlessly.

Secondary plane (spec 5.1.2, Lemma 5.8).  On a stable facet ``f`` the part
is ``R = Rz(theta) R_f`` with the facet's reference rotation ``R_f``
(:func:`face_frame`); the secondary plane pushes the projection
(:func:`face_projection`, a planar :class:`~partfeeder.geometry.Part`) with
contact direction ``phi = -theta`` in that part's frame, and the part ends
in ``push(phi)`` of the planar push function
(:func:`partfeeder.mechanics.push.push_function`; no second implementation),
i.e. ``R = Rz(-sigma) R_f``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.errors import PartfeederError
from partfeeder.geometry.part import Part
from partfeeder.geometry.polyhedron import Polyhedron
from partfeeder.geometry.transforms import rot_z
from partfeeder.mechanics.push import push_function
from partfeeder.mechanics.steps import StepFunction
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "radius_function3d",
    "stable_faces",
    "Equilibria",
    "equilibria",
    "face_frame",
    "face_projection",
    "Alignment",
    "align_primary",
    "facet_rings",
    "rot_z",
    "roll_on_face",
    "JawModel",
    "State",
]


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def radius_function3d(part: Polyhedron, u: ArrayLike) -> NDArray[np.float64]:
    """The radius function ``r(u)`` (spec 5.1.2): distance from the centre of
    mass to the supporting plane with contact direction ``u`` (unit vectors,
    part frame, shape ``(..., 3)``).

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import box
    >>> float(radius_function3d(box(3, 2, 1), [0, 0, 1]))
    0.5
    """
    uu = np.asarray(u, dtype=np.float64)
    rel = np.asarray(part.center_of_mass) - np.asarray(part.hull_vertices)
    return np.max(uu @ rel.T, axis=-1)


def _face_margin(part: Polyhedron, f: int) -> float:
    """Signed distance from the projection of c onto facet f to the facet's
    boundary (positive inside)."""
    fa = part.facets[f]
    n = fa.normal
    c = np.asarray(part.center_of_mass)
    p = c + (fa.offset - float(n @ c)) * n
    h = np.asarray(part.hull_vertices)[fa.vertices]
    d = np.roll(h, -1, axis=0) - h
    inward = np.cross(n, d)
    inward /= np.linalg.norm(inward, axis=1)[:, None]
    return float(np.min(np.einsum("ij,ij->i", p - h, inward)))


def stable_faces(part: Polyhedron, tol: Tolerance = DEFAULT_TOLERANCE) -> list[int]:
    """Facets the part rests on stably (minima of the radius terrain, spec
    5.1.2, Fig. 5.5(f)): the centre of mass projects strictly inside the facet,
    by more than ``tol.coplanar * scale`` (closer is meta-stable: degenerate
    contacts of Fig. 5.5(g)-(h), treated as unstable).

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import box, tetrahedron
    >>> len(stable_faces(box(3, 2, 1)))
    6
    """
    eps = tol.coplanar * part.scale
    return [f for f in range(part.n_facets) if _face_margin(part, f) > eps]


@dataclass(frozen=True)
class Equilibria:
    """Equilibrium contacts of the primary plane (spec 5.1.2): minima (stable
    facets), saddles (edges) and maxima (vertices) of the radius terrain.
    On the sphere, ``#minima - #saddles + #maxima = 2``."""

    faces: tuple[int, ...]
    edges: tuple[tuple[int, int], ...]
    vertices: tuple[int, ...]
    unstable_faces: tuple[int, ...]


def equilibria(part: Polyhedron, tol: Tolerance = DEFAULT_TOLERANCE) -> Equilibria:
    """All equilibria of the radius terrain.

    An edge ``(a, b)`` is a saddle when the foot of the perpendicular from c
    falls strictly inside it and the direction from the foot to c lies
    strictly inside the edge's cone of contact directions (between the
    inward normals of its two facets); a vertex is a maximum when the
    direction from it to c makes it the unique lowest point.

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import box
    >>> e = equilibria(box(3, 2, 1))
    >>> len(e.faces), len(e.edges), len(e.vertices)
    (6, 12, 8)
    """
    eps = tol.coplanar * part.scale
    c = np.asarray(part.center_of_mass)
    hv = np.asarray(part.hull_vertices)
    faces: list[int] = []
    unstable: list[int] = []
    for f in range(part.n_facets):
        m = _face_margin(part, f)
        (faces if m > eps else unstable).append(f)
    edges = []
    for a, b, fl, fr in part.edges:
        if fl < 0 or fr < 0:
            continue
        d = hv[b] - hv[a]
        L2 = float(d @ d)
        t = float((c - hv[a]) @ d) / L2
        if not (eps / math.sqrt(L2) < t < 1 - eps / math.sqrt(L2)):
            continue
        w = c - (hv[a] + t * d)
        n1, n2 = -part.facets[fl].normal, -part.facets[fr].normal
        A = np.array([[n1 @ n1, n1 @ n2], [n1 @ n2, n2 @ n2]])
        rhs = np.array([n1 @ w, n2 @ w])
        al, be = np.linalg.solve(A, rhs)
        if al > tol.coplanar and be > tol.coplanar:
            edges.append((a, b))
    nb = part.neighbours()
    verts = []
    for i in range(len(hv)):
        w = c - hv[i]
        w /= np.linalg.norm(w)
        if all(float((hv[j] - hv[i]) @ w) > eps for j in nb[i]):
            verts.append(i)
    return Equilibria(tuple(faces), tuple(edges), tuple(verts), tuple(unstable))


def face_frame(part: Polyhedron, f: int) -> NDArray[np.float64]:
    """Reference rotation ``R_f`` of facet ``f``: the part resting on ``f``
    with roll 0 (``R_f`` maps the facet's outward normal to ``-e_z``).

    The first row is a fixed unit vector in the facet's plane (the facet
    basis of :mod:`partfeeder.geometry.polyhedron`), so the frame depends only
    on the facet.
    """
    n = np.asarray(part.facets[f].normal)
    k = int(np.argmin(np.abs(n)))
    a = np.zeros(3)
    a[k] = 1.0
    e1 = _cross(a, n)
    e1 /= math.sqrt(float(e1 @ e1))
    z = -n
    e2 = _cross(z, e1)
    return np.array([e1, e2, z])


def face_projection(part: Polyhedron, f: int, tol: Tolerance = DEFAULT_TOLERANCE) -> Part:
    """The projection of the part resting on facet ``f`` onto the primary
    plane, in the facet's reference frame, as a planar :class:`Part` (its
    hull polygon with the projected centre of mass; spec 5.1.2, Lemma 5.8)."""
    from partfeeder.geometry.part import convex_hull

    Rf = face_frame(part, f)
    p = (np.asarray(part.hull_vertices) @ Rf.T)[:, :2]
    c = (Rf @ np.asarray(part.center_of_mass))[:2]
    return Part.from_vertices(
        convex_hull(p, tol),
        name=f"{part.name} on facet {f}",
        units=part.units,
        center_of_mass=c,
        tol=tol,
    )


def roll_on_face(
    part: Polyhedron, f: int, R: NDArray[np.float64], frame: NDArray[np.float64] | None = None
) -> float:
    """The roll ``theta`` with ``R = Rz(theta) R_f`` for an orientation resting on ``f``."""
    M = R @ (face_frame(part, f) if frame is None else frame).T
    return math.atan2(M[1, 0], M[0, 0])


@dataclass(frozen=True)
class Alignment:
    """Result of aligning with the primary plane.

    Attributes
    ----------
    rotation : (3, 3) array
        The orientation after alignment.
    kind : str
        ``"face"`` (stable facet), ``"unstable-face"``, ``"edge"`` or
        ``"vertex"``: the equilibrium reached.
    feature : int or tuple
        Facet index, edge (vertex pair) or vertex index.
    path : tuple
        The simple rotations: ``(pivot, axis_part_frame, angle)`` with pivot a
        tuple of hull-vertex indices (1: vertex, 2: edge).
    """

    rotation: NDArray[np.float64]
    kind: str
    feature: object
    path: tuple[tuple[tuple[int, ...], tuple[float, float, float], float], ...]

    @property
    def stable(self) -> bool:
        return self.kind == "face"


def _min_norm(
    G: NDArray[np.float64], u: NDArray[np.float64]
) -> tuple[NDArray[np.float64], list[int]]:
    """Minimum-norm point of the convex hull of the rows of ``G`` (vectors in
    the plane orthogonal to ``u``), and the rows supporting it (1 or 2; all
    rows if it is 0)."""
    if len(G) >= 3:
        from partfeeder.geometry.polyhedron import hull2d_indices as _hull2d_indices

        k = int(np.argmin(np.abs(u)))
        e1 = _cross(np.eye(3)[k], u)
        e1 /= math.sqrt(float(e1 @ e1))
        e2 = _cross(u, e1)
        q = np.c_[G @ e1, G @ e2]
        ring = _hull2d_indices(q, 0.0)
        if len(ring) >= 3:
            h = q[ring]
            d = np.roll(h, -1, axis=0) - h
            cr = d[:, 0] * (-h[:, 1]) - d[:, 1] * (-h[:, 0])
            if np.all(cr >= 0.0):
                return np.zeros(3), list(range(len(G)))
    if len(G) == 2:  # an edge on the plane (the common case): the same arithmetic, unrolled
        g0, g1 = G[0], G[1]
        v0, v1 = float(g0 @ g0), float(g1 @ g1)
        bv, bg, bs = (v1, g1, [1]) if v1 < v0 else (v0, g0, [0])
        d = g1 - g0
        dd = float(d @ d)
        if dd != 0.0:
            t = -float(g0 @ d) / dd
            if 0.0 < t < 1.0:
                g = g0 + t * d
                val = float(g @ g)
                if val < bv:
                    return g, [0, 1]
        return bg.copy(), bs
    best = None
    for i in range(len(G)):
        g = G[i]
        val = float(g @ g)
        if best is None or val < best[0]:
            best = (val, g.copy(), [i])
    for i in range(len(G)):
        for j in range(i + 1, len(G)):
            d = G[j] - G[i]
            dd = float(d @ d)
            if dd == 0.0:
                continue
            t = -float(G[i] @ d) / dd
            if 0.0 < t < 1.0:
                g = G[i] + t * d
                val = float(g @ g)
                if val < best[0]:  # type: ignore[index]
                    best = (val, g, [i, j])
    assert best is not None
    return best[1], best[2]


def align_primary(
    part: Polyhedron,
    R: NDArray[np.float64],
    tol: Tolerance = DEFAULT_TOLERANCE,
    faces_of: dict[frozenset[int], int] | None = None,
    stable: set[int] | None = None,
    normals: NDArray[np.float64] | None = None,
    frames: dict[int, NDArray[np.float64]] | None = None,
    rings: list[NDArray[np.int64]] | None = None,
) -> Alignment:
    """Align a part in orientation ``R`` with the primary plane (spec 5.1.2).

    Follows the steepest-descent path of simple rotations (module docstring)
    exactly, event by event, tracking the roll.  ``rings`` (from
    :func:`facet_rings`) restrict the search for the next contact of each
    simple rotation to the vertices of the hull facets at the pivot: the
    supporting plane leaves the pivot's cone of contact directions through
    one of them, so the result is the same, found in time independent of
    the number of hull vertices.

    Raises
    ------
    PartfeederError
        If the path is longer than Lemma 5.6 allows (an internal error).

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import box, rotation_about
    >>> b = box(3, 2, 1)
    >>> a = align_primary(b, rotation_about([1, 0, 0], 0.3))
    >>> a.kind, [round(float(x), 9) + 0.0 for x in a.rotation.T @ [0, 0, 1]]
    ('face', [0.0, 0.0, 1.0])
    """
    hv = np.asarray(part.hull_vertices)
    c = np.asarray(part.center_of_mass)
    eps = tol.coplanar * part.scale
    if faces_of is None:
        faces_of = {frozenset(int(i) for i in fa.vertices): k for k, fa in enumerate(part.facets)}
    if stable is None:
        stable = set(stable_faces(part, tol))
    R = np.array(R, dtype=np.float64)
    path: list[tuple[tuple[int, ...], tuple[float, float, float], float]] = []
    limit = 2 * (len(hv) + len(part.edges) + part.n_facets) + 4
    for _ in range(limit):
        u = R[2]  # = R^T e_z
        h = hv @ u
        low = float(h.min())
        S = np.flatnonzero(h <= low + eps)
        a = c - hv[S]
        if len(S) == 1:  # one vertex on the plane: its gradient (the common case)
            g = a[0] - (a[0] @ u) * u
            sup = [0]
        else:
            G = a - np.outer(a @ u, u)
            g, sup = _min_norm(G, u)
        gn = math.sqrt(float(g @ g))
        if gn <= tol.coplanar * max(1.0, math.sqrt(float(np.max(np.sum(a * a, axis=1))))):
            al = _classify(part, R, S, faces_of, stable, tuple(path), normals, frames)
            if al.kind != "unstable-face":
                return al
            # meta-stable facet (centre of mass above its boundary): tip over it
            p, sup_v = _meta_stable_tip(hv, c, u, S, eps)
            sup = [int(np.flatnonzero(S == v)[0]) for v in sup_v]
        else:
            p = -g / gn
        ref = int(S[sup[0]])
        piv = {int(S[i]) for i in sup}
        # vertices not on the pivot: first one to reach the plane along u(t)
        if rings is None:
            D = hv - hv[ref]
            A = D @ u
            B = D @ p
            cand = B < 0.0
            cand[S] = False  # on the plane but not pivots: they leave it
        else:
            # on a convex hull the next contact lies on a facet at the pivot
            idx = rings[ref] if len(piv) == 1 else np.concatenate([rings[i] for i in piv])
            D = hv[idx] - hv[ref]
            A = D @ u
            B = D @ p
            cand = (B < 0.0) & (h[idx] > low + eps)  # not on the plane (S)
        if not cand.any():
            raise PartfeederError(
                f"primary alignment of {part.name!r} found no next contact (internal error)"
            )
        tmin = float(np.min(np.arctan2(np.maximum(A[cand], 0.0), -B[cand])))
        k_axis = _cross(u, p)
        R = R @ _rotation(k_axis, -tmin)
        path.append(
            (
                tuple(sorted(piv)),
                (float(k_axis[0]), float(k_axis[1]), float(k_axis[2])),
                float(tmin),
            )
        )
    raise PartfeederError(
        f"primary alignment of {part.name!r} exceeded the Lemma 5.6 bound "
        f"of {limit} simple rotations"
    )


def facet_rings(part: Polyhedron) -> list[NDArray[np.int64]]:
    """Per hull vertex, the other vertices of the hull facets that contain it.

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import box
    >>> sorted(len(r) for r in facet_rings(box(3, 2, 1)))[:2]  # 3 squares at a corner
    [6, 6]
    """
    rings: list[set[int]] = [set() for _ in range(len(part.hull_vertices))]
    for fa in part.facets:
        vs = [int(i) for i in fa.vertices]
        for v in vs:
            rings[v].update(vs)
    return [np.array(sorted(r - {v}), dtype=np.int64) for v, r in enumerate(rings)]


def _rotation(k: NDArray[np.float64], angle: float) -> NDArray[np.float64]:
    """:func:`partfeeder.geometry.polyhedron.rotation_about` (Rodrigues'
    formula, the same arithmetic) without its argument conversions."""
    k = k / math.sqrt(float(k @ k))
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return _EYE3 + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


_EYE3 = np.eye(3)


def _meta_stable_tip(
    hv: NDArray[np.float64],
    c: NDArray[np.float64],
    u: NDArray[np.float64],
    S: NDArray[np.int64],
    eps: float,
) -> tuple[NDArray[np.float64], list[int]]:
    """Descent direction and pivot on a meta-stable facet: the centre of mass
    projects onto the boundary of the contact polygon; the part tips away from
    the polygon's centroid about the boundary feature nearest to the
    projection (an edge, or a vertex)."""
    from partfeeder.geometry.polyhedron import hull2d_indices as _hull2d_indices

    k = int(np.argmin(np.abs(u)))
    e1 = _cross(np.eye(3)[k], u)
    e1 /= math.sqrt(float(e1 @ e1))
    e2 = _cross(u, e1)
    q = np.c_[hv[S] @ e1, hv[S] @ e2]
    ring = _hull2d_indices(q, eps * eps)
    poly = q[ring]
    pc = np.array([c @ e1, c @ e2])
    cen = poly.mean(axis=0)
    best = (math.inf, [0], np.zeros(2))
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        d = b - a
        L2 = float(d @ d)
        t = float((pc - a) @ d) / L2
        L = math.sqrt(L2)
        if t <= eps / L:
            pt, feat = a, [i]
        elif t >= 1 - eps / L:
            pt, feat = b, [(i + 1) % len(poly)]
        else:
            pt, feat = a + t * d, [i, (i + 1) % len(poly)]
        dist = float(np.hypot(*(pc - pt)))
        if dist < best[0] - eps or (abs(dist - best[0]) <= eps and len(feat) > len(best[1])):
            out = pc - cen
            if len(feat) == 2:
                out = out - (out @ d) / L2 * d  # perpendicular to the edge
            best = (dist, feat, out)
    out2 = best[2] / float(np.hypot(*best[2]))
    direction = -(out2[0] * e1 + out2[1] * e2)  # u moves towards the polygon
    return direction, [int(S[ring[i]]) for i in best[1]]


def _classify(
    part: Polyhedron,
    R: NDArray[np.float64],
    S: NDArray[np.int64],
    faces_of: dict[frozenset[int], int],
    stable: set[int],
    path: tuple[tuple[tuple[int, ...], tuple[float, float, float], float], ...],
    normals: NDArray[np.float64] | None = None,
    frames: dict[int, NDArray[np.float64]] | None = None,
) -> Alignment:
    if len(S) >= 3:
        u = R[2]
        # the facet whose outward normal is -u
        nrm = np.array([fa.normal for fa in part.facets]) if normals is None else normals
        f = int(np.argmax(nrm @ (-u)))
        kind = "face" if f in stable else "unstable-face"
        # snap the rotation onto the facet exactly (keeps the roll)
        Rf = face_frame(part, f) if frames is None or f not in frames else frames[f]
        th = roll_on_face(part, f, R, Rf)
        return Alignment(rot_z(th) @ Rf, kind, f, path)
    if len(S) == 2:
        return Alignment(R, "edge", (int(S[0]), int(S[1])), path)
    return Alignment(R, "vertex", int(S[0]), path)


# ------------------------------------------------------------------ states
@dataclass(frozen=True)
class State:
    """A stable orientation of the part on the jaw: resting on facet ``face``
    after the secondary push, in the planar stable orientation ``sigma``
    (contact direction of the secondary plane in the facet's projection)."""

    face: int
    index: int
    sigma: float


class JawModel:
    """The generic jaw's model of one part: stable facets, their projections
    and planar push functions, and the stable states ``(facet, sigma)``.

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import box
    >>> m = JawModel(box(3, 2, 1))
    >>> len(m.faces), len(m.states)
    (6, 24)
    """

    def __init__(self, part: Polyhedron, tol: Tolerance = DEFAULT_TOLERANCE) -> None:
        self.part = part
        self.tol = tol
        self.faces: list[int] = stable_faces(part, tol)
        self._stable = set(self.faces)
        self._faces_of = {
            frozenset(int(i) for i in fa.vertices): k for k, fa in enumerate(part.facets)
        }
        self.frames = {f: face_frame(part, f) for f in self.faces}
        self._normals = np.array([fa.normal for fa in part.facets])
        self._rings = facet_rings(part)
        self.projections: dict[int, Part] = {f: face_projection(part, f, tol) for f in self.faces}
        self.push: dict[int, StepFunction] = {
            f: push_function(self.projections[f], tol) for f in self.faces
        }
        states: list[State] = []
        self._first: dict[int, int] = {}
        for f in self.faces:
            self._first[f] = len(states)
            for j, s in enumerate(self.push[f].stable):
                states.append(State(f, j, float(s)))
        self.states: list[State] = states

    def state_id(self, face: int, index: int) -> int:
        return self._first[face] + index

    def rotation(self, s: int) -> NDArray[np.float64]:
        """Orientation ``Rz(-sigma) R_f`` of state ``s``."""
        st = self.states[s]
        return rot_z(-st.sigma) @ self.frames[st.face]

    @cached_property
    def symmetry(self) -> dict[int, int]:
        """Per stable facet, the symmetry order of its projection's push function."""
        return {f: self.push[f].symmetry_order(self.tol) for f in self.faces}

    def settle(self, R: NDArray[np.float64]) -> tuple[int | None, Alignment]:
        """Primary alignment then secondary push from orientation ``R``; the
        state reached, or ``None`` with the alignment when the part stops at an
        unstable equilibrium."""
        al = align_primary(
            self.part, R, self.tol, self._faces_of, self._stable, self._normals, self.frames,
            self._rings,
        )
        if not al.stable:
            return None, al
        return self.pushed_state(int(al.feature), al.rotation), al  # type: ignore[call-overload]

    def pushed_state(self, f: int, R: NDArray[np.float64]) -> int:
        """The state the secondary push leaves a part in that rests on stable
        facet ``f`` with orientation ``R``."""
        th = roll_on_face(self.part, f, R, self.frames[f])
        fn = self.push[f]
        j = int(np.mod(fn.index(np.array([-th]))[0], fn.n_stable))
        return self.state_id(f, j)

    def apply(self, s: int, Q: NDArray[np.float64]) -> int | None:
        """State after one jaw application with action ``Q`` (``R <- Q R``)."""
        return self.settle(Q @ self.rotation(s))[0]

    def apply_planar(self, s: int, a: float) -> int:
        """State after the action ``Rz(-a)``: the planar basic push action with
        reorientation ``a`` on the state's facet (``push(sigma + a)``)."""
        st = self.states[s]
        fn = self.push[st.face]
        j = int(np.mod(fn.index(np.array([st.sigma + a]))[0], fn.n_stable))
        return self.state_id(st.face, j)
