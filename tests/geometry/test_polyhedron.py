"""Polyhedral parts: validation, hull facets, centre of mass, readers, and
stable resting facets against independent computations (spec 5.1)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import bracket, triangle

from partfeeder.errors import InvalidInput, InvalidPart
from partfeeder.geometry.polyhedron import (
    Polyhedron,
    box,
    matrix_from_quaternion,
    prism,
    quaternion_from_matrix,
    random_hull,
    rotation_about,
    tetrahedron,
)
from partfeeder.io.mesh import example_polyhedron, load_polyhedron
from partfeeder.mechanics.push import push_function
from partfeeder.mechanics.push3d import equilibria, radius_function3d, stable_faces

OBTUSE = [[0, 0], [4, 0], [5, 2], [0, 2]]


def _normals(part: Polyhedron, faces: list[int]) -> np.ndarray:
    return np.array([part.facets[f].normal for f in faces]).reshape(-1, 3)


def _same_set(a: np.ndarray, b: np.ndarray) -> bool:
    if len(a) != len(b):
        return False
    return all(np.max(b @ n) > 1 - 1e-9 for n in a) and all(np.max(a @ n) > 1 - 1e-9 for n in b)


# ------------------------------------------------------------ construction
def test_box_facets_volume_centroid():
    b = box(3, 2, 1)
    assert b.n_facets == 6 and len(b.hull_vertices) == 8 and len(b.edges) == 12
    assert b.volume == pytest.approx(6.0)
    assert np.allclose(b.center_of_mass, 0.0)
    assert sorted(round(f.area, 9) for f in b.facets) == [2, 2, 3, 3, 6, 6]


def test_coplanar_triangles_are_merged():
    # a box whose faces are subdivided into many coplanar triangles
    m = trimesh.creation.box(extents=(3, 2, 1)).subdivide().subdivide()
    p = Polyhedron.from_mesh(m.vertices, m.faces)
    assert len(m.faces) == 192 and p.n_facets == 6 and len(p.hull_vertices) == 8


def test_coplanar_merging_does_not_drift_on_a_fine_sphere():
    m = trimesh.creation.icosphere(subdivisions=3)  # 1280 triangles, none coplanar
    p = Polyhedron.from_mesh(m.vertices, m.faces)
    assert p.n_facets == 1280


def test_volume_centroid_matches_trimesh_for_nonconvex_mesh():
    p = example_polyhedron("bracket")
    m = trimesh.Trimesh(p.vertices, p.faces, process=False)
    assert p.volume == pytest.approx(m.volume)
    assert np.allclose(p.center_of_mass, m.center_mass)
    # the hull of the L is larger than the part; the centroid is the part's
    assert p.volume < trimesh.Trimesh(p.hull_vertices).convex_hull.volume


def test_points_without_faces_are_their_hull():
    rng = np.random.default_rng(4)
    pts = rng.normal(size=(40, 3))
    p = Polyhedron.from_mesh(pts)
    h = trimesh.Trimesh(pts).convex_hull
    assert p.volume == pytest.approx(h.volume)
    assert np.allclose(p.center_of_mass, h.center_mass)
    assert len(p.vertices) == len(p.hull_vertices) <= 40


def test_rigid_motion_moves_facets_and_centre():
    p = tetrahedron()
    R = rotation_about([1, 2, 3], 0.7)
    t = np.array([5.0, -2.0, 1.0])
    q = Polyhedron.from_mesh(np.asarray(p.vertices) @ R.T + t, np.asarray(p.faces))
    assert np.allclose(q.center_of_mass, R @ p.center_of_mass + t)
    assert _same_set(q.normals, p.normals @ R.T)
    assert len(stable_faces(q)) == len(stable_faces(p))


def test_quaternion_round_trip():
    R = rotation_about([0.2, -1, 0.4], 2.1)
    q = quaternion_from_matrix(R)
    assert q[0] >= 0 and math.isclose(sum(x * x for x in q), 1.0)
    assert np.allclose(matrix_from_quaternion(q), R)
    with pytest.raises(ValueError):
        matrix_from_quaternion([0, 0, 0, 0])


# --------------------------------------------------------------- validation
def _box_mesh():
    m = trimesh.creation.box(extents=(2, 2, 2))
    return np.asarray(m.vertices), np.asarray(m.faces)


def test_not_watertight():
    v, f = _box_mesh()
    with pytest.raises(InvalidPart, match="not watertight: 3 boundary edge"):
        Polyhedron.from_mesh(v, f[1:])


def test_inside_out():
    v, f = _box_mesh()
    with pytest.raises(InvalidPart, match="inside-out"):
        Polyhedron.from_mesh(v, f[:, ::-1])


def test_inconsistent_winding():
    v, f = _box_mesh()
    f = f.copy()
    f[0] = f[0][::-1]
    with pytest.raises(InvalidPart, match="inconsistently wound"):
        Polyhedron.from_mesh(v, f)


@pytest.mark.parametrize(
    ("vertices", "faces", "com", "match"),
    [
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], None, None, "coplanar"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], None, None, "at least 4"),
        ([[0, 0, 0]] * 5, None, None, "coincide"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, float("nan")]], None, None, "NaN"),
        ([[0, 0], [1, 0], [0, 1], [1, 1]], None, None, r"\[x, y, z\]"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], None, [1, 1, 1], "not strictly inside"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], None, [0, 0.2, 0.2], "not strictly inside"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 1, 7]], None, "does not exist"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 1, 1]], None, "repeats a vertex"),
    ],
)
def test_invalid_parts(vertices, faces, com, match):
    with pytest.raises(InvalidPart, match=match):
        Polyhedron.from_mesh(vertices, faces, center_of_mass=com)


def test_readers_round_trip(tmp_path):
    p = example_polyhedron("bracket")
    m = trimesh.Trimesh(p.vertices, p.faces, process=False)
    for ext in ("stl", "obj", "ply"):
        path = tmp_path / f"bracket.{ext}"
        m.export(path)
        q = load_polyhedron(path)
        assert q.volume == pytest.approx(p.volume, rel=1e-6)
        assert np.allclose(q.center_of_mass, p.center_of_mass, atol=1e-6)
        assert q.n_facets == p.n_facets
    j = tmp_path / "t.json"
    j.write_text(json.dumps({"name": "t", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                             "center_of_mass": [0.2, 0.2, 0.2]}))
    t = load_polyhedron(j)
    assert t.name == "t" and t.com_given and t.n_facets == 4


def test_reader_errors(tmp_path):
    with pytest.raises(InvalidInput, match="no such file"):
        load_polyhedron(tmp_path / "missing.stl")
    (tmp_path / "x.xyz").write_text("solid")
    with pytest.raises(InvalidInput, match="unknown mesh format"):
        load_polyhedron(tmp_path / "x.xyz")
    (tmp_path / "x.step").write_text("solid")  # STEP is read, and this is none
    with pytest.raises(InvalidInput, match="not a STEP file"):
        load_polyhedron(tmp_path / "x.step")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(InvalidInput, match="not valid JSON"):
        load_polyhedron(tmp_path / "bad.json")
    open_box = trimesh.creation.box()
    open_box = trimesh.Trimesh(open_box.vertices, open_box.faces[2:])
    open_box.export(tmp_path / "open.stl")
    with pytest.raises(InvalidPart, match="not watertight"):
        load_polyhedron(tmp_path / "open.stl")


# --------------------------------------------------- stable resting facets
def _brute_stable(part: Polyhedron) -> list[int]:
    """Independent: a facet is a stable resting facet iff its contact
    direction is a strict local minimum of the radius function (sampled on a
    small ring of directions around it)."""
    out = []
    for f, fa in enumerate(part.facets):
        u = -np.asarray(fa.normal)
        k = int(np.argmin(np.abs(u)))
        e1 = np.cross(np.eye(3)[k], u)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(u, e1)
        r0 = float(radius_function3d(part, u))
        # a ring small enough that only the facet's own vertices can touch
        h = np.asarray(part.hull_vertices) @ u
        h = np.delete(h - h.min(), np.asarray(fa.vertices))
        # and small enough that the second-order drop r0 d^2 / 2 stays below the
        # first-order rise d * margin for any margin above Tolerance.coplanar
        d0 = min(1e-8, 0.01 * float(h.min()) / part.scale)
        ok = True
        for d in (d0, 0.1 * d0):
            ang = np.linspace(0, 2 * math.pi, 2880, endpoint=False)
            ring = u[None, :] + d * (np.cos(ang)[:, None] * e1 + np.sin(ang)[:, None] * e2)
            ring /= np.linalg.norm(ring, axis=1)[:, None]
            if np.any(radius_function3d(part, ring) <= r0 + 1e-15 * part.scale):
                ok = False
        if ok:
            out.append(f)
    return out


def _lp_stable(part: Polyhedron) -> list[int]:
    """Independent: a facet is stable iff the centre of mass is a strict convex
    combination of the facet's vertices after projection onto its plane
    (linear program maximising the smallest weight)."""
    from scipy.optimize import linprog

    out = []
    c = np.asarray(part.center_of_mass)
    for f, fa in enumerate(part.facets):
        n = np.asarray(fa.normal)
        V = np.asarray(part.hull_vertices)[fa.vertices]
        G = (V - c) - np.outer((V - c) @ n, n)  # in-plane vectors from the projection of c
        k = len(V)
        # variables: weights (k) and t; maximise t with weights >= t
        A_eq = np.c_[np.r_[G.T, np.ones((1, k))], np.zeros(4)]
        b_eq = np.r_[np.zeros(3), 1.0]
        A_ub = np.c_[-np.eye(k), np.ones(k)]
        res = linprog(np.r_[np.zeros(k), -1.0], A_ub=A_ub, b_ub=np.zeros(k), A_eq=A_eq, b_eq=b_eq,
                      bounds=[(None, None)] * (k + 1), method="highs")
        if res.status == 0 and -res.fun > 1e-9:
            out.append(f)
    return out


def test_box_all_faces_stable():
    b = box(3, 2, 1)
    assert stable_faces(b) == _brute_stable(b) == list(range(6))


def test_tetrahedron_stable_faces_by_barycentric_coordinates():
    t = tetrahedron()
    c = t.center_of_mass
    ind = []
    for f, fa in enumerate(t.facets):
        a, b, cc = np.asarray(t.hull_vertices)[fa.vertices]
        p = c - (fa.normal @ (c - a)) * fa.normal
        T = np.c_[b - a, cc - a]
        lam = np.linalg.lstsq(T, p - a, rcond=None)[0]
        if lam.min() > 0 and lam.sum() < 1:
            ind.append(f)
    assert stable_faces(t) == ind == _brute_stable(t)
    # a very flat-leaning tetrahedron has an unstable face
    lean = tetrahedron([[0, 0, 0], [1, 0, 0], [0, 1, 0], [4, 4, 1]])
    assert len(stable_faces(lean)) < 4
    assert stable_faces(lean) == _brute_stable(lean)


@pytest.mark.parametrize("poly", [triangle(), bracket()])
def test_prism_side_faces_follow_planar_push_function(poly):
    """Independent: the side facets of a right prism that are stable are those
    over the polygon's stable hull edges (planar push function), plus both caps."""
    P = prism(poly.vertices, 7.0)
    f2 = push_function(poly)
    side = [f for f in stable_faces(P) if abs(P.facets[f].normal[2]) < 0.5]
    caps = [f for f in stable_faces(P) if abs(P.facets[f].normal[2]) > 0.5]
    assert len(caps) == 2
    # planar stable contact directions = inward normals of stable edges
    dirs = np.array([[math.cos(s), math.sin(s)] for s in f2.stable])
    got = np.array([-P.facets[f].normal[:2] for f in side])
    assert _same_set(np.c_[dirs, np.zeros(len(dirs))], np.c_[got, np.zeros(len(got))])
    assert stable_faces(P) == _brute_stable(P)


def test_meta_stable_facet_is_not_stable():
    """The centre of mass straight above an edge of a facet (degenerate,
    Fig. 5.5(g)): the facet is not a stable resting facet."""
    P = prism(OBTUSE, 1.0)
    Q = Polyhedron.from_mesh(P.vertices, P.faces, center_of_mass=[4.0, 1.0, 0.5])
    bottom_side = [f for f in range(Q.n_facets) if Q.facets[f].normal[1] < -0.99]
    assert bottom_side and bottom_side[0] not in stable_faces(Q)
    # nudged inside it is stable, nudged outside it is not
    inside = Polyhedron.from_mesh(P.vertices, P.faces, center_of_mass=[3.99, 1.0, 0.5])
    assert any(inside.facets[f].normal[1] < -0.99 for f in stable_faces(inside))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(5, 40))
def test_random_hulls_stable_faces_and_morse_count(seed, n):
    p = random_hull(np.random.default_rng(seed), n)
    e = equilibria(p)
    assert list(e.faces) == stable_faces(p) == _lp_stable(p)
    # a sampled descent direction proves a facet unstable (a narrow descent
    # cone may be missed, so only this direction is checked)
    assert set(stable_faces(p)) <= set(_brute_stable(p))
    # minima - saddles + maxima = Euler characteristic of the sphere
    assert len(e.faces) - len(e.edges) + len(e.vertices) == 2
    # Euler's formula for the merged hull
    assert len(p.hull_vertices) - len(p.edges) + p.n_facets == 2


@pytest.mark.parametrize("seed", range(6))
def test_agrees_with_trimesh_compute_stable_poses(seed):
    """trimesh's toppling graph (exact centre of mass: sigma=0) finds the same
    stable facets on generic hulls."""
    p = random_hull(np.random.default_rng(seed), 30)
    m = trimesh.Trimesh(p.vertices, p.faces)
    T, _ = m.compute_stable_poses(center_mass=p.center_of_mass, sigma=0.0, n_samples=1,
                                  threshold=0.0)
    theirs = np.array([t[:3, :3].T @ np.array([0.0, 0.0, -1.0]) for t in T])
    assert _same_set(_normals(p, stable_faces(p)), theirs)


def test_differs_from_trimesh_only_where_trimesh_is_wrong():
    """Where the two differ, trimesh is wrong, for known reasons:

    1. It keys poses by normals rounded to 3 decimals, so two distinct stable
       facets whose normals differ by less than ~1e-3 come out as one pose.
    2. Its stability test works on hull *triangles* with the centre of mass
       projecting inside a triangle; a facet whose centre projects exactly on
       an edge (meta-stable, Fig. 5.5(g)) depends on the triangulation, while
       we classify it as unstable by ``Tolerance.coplanar``.
    """
    # (1) a box with one face very slightly bevelled into two stable facets
    v = [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
         [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1], [0, 0, 1.0004], [0, 0.5, 1.0004]]
    p = Polyhedron.from_mesh(v)
    ours = stable_faces(p)
    m = trimesh.Trimesh(p.vertices, p.faces)
    T, _ = m.compute_stable_poses(center_mass=p.center_of_mass, sigma=0.0, n_samples=1,
                                  threshold=0.0)
    theirs = np.array([t[:3, :3].T @ np.array([0.0, 0.0, -1.0]) for t in T])
    assert len(theirs) < len(ours)
    # every pose trimesh reports is one of ours
    assert all(np.max(_normals(p, ours) @ n) > 1 - 1e-6 for n in theirs)
    assert ours == _brute_stable(p)
    # (2) the centre of mass straight above an edge of the facet y = 0
    P = prism(OBTUSE, 1.0)
    Q = Polyhedron.from_mesh(P.vertices, P.faces, center_of_mass=[4.0, 1.0, 0.5])
    T, _ = trimesh.Trimesh(Q.vertices, Q.faces).compute_stable_poses(
        center_mass=Q.center_of_mass, sigma=0.0, n_samples=1, threshold=0.0)
    theirs = np.array([t[:3, :3].T @ np.array([0.0, 0.0, -1.0]) for t in T])
    ours = _normals(Q, stable_faces(Q))
    extra = [n for n in theirs if np.max(ours @ n) < 1 - 1e-6]
    assert len(extra) == 1 and np.allclose(extra[0], [0, -1, 0])  # the meta-stable facet
    assert all(np.max(theirs @ n) > 1 - 1e-6 for n in ours)
