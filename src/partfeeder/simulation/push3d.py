"""Exact simulation of the generic two-plane jaw (spec 5.1), independent of
the planner.

This is a second implementation of the jaw's idealised model, written in
the *jaw (world) frame* and by explicit contact rules instead of the
minimum-norm descent of :mod:`partfeeder.mechanics.push3d` (which works on
the sphere of contact directions in the part frame).  The part's hull
vertices, relative to the centre of mass, are rotated about horizontal axes
through the contact until the next vertex reaches the plane:

* one vertex on the plane: tip about it, away from the vertex (the centre
  of mass falls; an equilibrium if it is straight above the vertex);
* two: if the foot of the centre of mass on the edge lies strictly inside
  it, tip about the edge; otherwise about the end point on the centre's
  side (Lemma 5.6: the farther vertex leaves the plane);
* three or more (a facet): stable when the centre of mass projects strictly
  inside the contact polygon; otherwise tip about the polygon's edge or
  vertex nearest to that projection.

The secondary plane then pushes the projection with the exact planar
simulation :func:`partfeeder.simulation.push.simulate_push`.  Nothing here
reads the planner's tables (push functions, transfer maps, plans).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.errors import PartfeederError
from partfeeder.geometry.part import Part
from partfeeder.geometry.polyhedron import Polyhedron, rotation_about
from partfeeder.simulation.push import SuccessRate
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["JawSimulator", "random_rotations", "Simulation3D", "simulate_jaw_plan"]


def random_rotations(n: int, seed: int = 0) -> NDArray[np.float64]:
    """``n`` rotation matrices uniform on SO(3) (normalised Gaussian
    quaternions, seeded)."""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    w, x, y, z = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=1),
        ],
        axis=1,
    )


def _inside(poly: NDArray[np.float64], p: NDArray[np.float64], eps: float) -> bool:
    d = np.roll(poly, -1, axis=0) - poly
    cr = d[:, 0] * (p[1] - poly[:, 1]) - d[:, 1] * (p[0] - poly[:, 0])
    L = np.hypot(d[:, 0], d[:, 1])
    return bool(np.all(cr > eps * L))


def _nearest_on_polygon(
    poly: NDArray[np.float64], p: NDArray[np.float64], eps: float
) -> tuple[int, ...]:
    """Indices (into ``poly``) of the feature of the polygon nearest to ``p``:
    one vertex or an edge (two vertices)."""
    best: tuple[float, tuple[int, ...]] = (math.inf, ())
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        d = b - a
        L2 = float(d @ d)
        t = float((p - a) @ d) / L2
        if t <= eps / math.sqrt(L2):
            q, feat = a, (i,)
        elif t >= 1 - eps / math.sqrt(L2):
            q, feat = b, ((i + 1) % n,)
        else:
            q, feat = a + t * d, (i, (i + 1) % n)  # type: ignore[assignment]
        dist = float(np.hypot(*(p - q)))
        if dist < best[0] - eps or (abs(dist - best[0]) <= eps and len(feat) > len(best[1])):
            best = (dist, feat)
    return best[1]


@dataclass
class JawSimulator:
    """Simulates jaw applications on one part (see the module docstring)."""

    part: Polyhedron
    tol: Tolerance = DEFAULT_TOLERANCE

    def __post_init__(self) -> None:
        from partfeeder.mechanics.push3d import face_frame, face_projection

        self._rel = np.asarray(self.part.hull_vertices) - np.asarray(self.part.center_of_mass)
        self._eps = self.tol.coplanar * self.part.scale
        # an edge or vertex contact is an equilibrium only when the centre of
        # mass is straight above it to within the length tolerance (a saddle
        # or maximum of the radius terrain, measure zero): within the looser
        # coplanar band the part still tips, as a real part does
        self._exact = self.tol.length * self.part.scale
        self._normals = np.array([fa.normal for fa in self.part.facets])
        self._frames: dict[int, NDArray[np.float64]] = {}
        self._proj: dict[int, Part] = {}
        self._face_frame = face_frame
        self._face_projection = face_projection

    def _projection(self, f: int) -> tuple[NDArray[np.float64], Part]:
        if f not in self._proj:
            self._frames[f] = self._face_frame(self.part, f)
            self._proj[f] = self._face_projection(self.part, f, self.tol)
        return self._frames[f], self._proj[f]

    def primary(self, R: NDArray[np.float64]) -> tuple[NDArray[np.float64], str, int]:
        """Align with the primary plane: ``(R, kind, facet)``, kind ``"face"``
        for a stable facet, else ``"edge"``, ``"vertex"`` or ``"unstable-face"``."""
        eps = self._eps
        R = np.array(R, dtype=np.float64)
        limit = 2 * (len(self._rel) + len(self.part.edges) + self.part.n_facets) + 4
        for _ in range(limit):
            P = self._rel @ R.T  # world coordinates, centre of mass at the origin
            z = P[:, 2]
            S = np.flatnonzero(z <= z.min() + eps)
            pivot: tuple[int, ...]
            if len(S) >= 3:
                from partfeeder.geometry.polyhedron import hull2d_indices as _hull2d_indices

                ring = [int(S[i]) for i in _hull2d_indices(P[S, :2], eps * eps)]
                poly = P[ring, :2]
                if _inside(poly, np.zeros(2), eps):
                    f = int(np.argmax(self._normals @ (R.T @ np.array([0.0, 0.0, -1.0]))))
                    return R, "face", f
                feat = _nearest_on_polygon(poly, np.zeros(2), eps)
                pivot = tuple(ring[i] for i in feat)
                # the centre of mass above the polygon's boundary (meta-stable
                # facet): tip away from the polygon's centroid
                interior = np.r_[poly.mean(axis=0), 0.0]
            elif len(S) == 2:
                interior = None
                i, j = int(S[0]), int(S[1])
                t = _foot_t(P, (i, j))
                L = float(np.linalg.norm(P[j, :2] - P[i, :2]))
                if eps / L < t < 1 - eps / L:
                    pivot = (i, j)
                else:
                    pivot = (i,) if t <= 0.5 else (j,)
                if self._over(P, pivot, self._exact):
                    return R, "edge" if len(pivot) == 2 else "vertex", -1
            else:
                interior = None
                pivot = (int(S[0]),)
                if self._over(P, pivot, self._exact):
                    return R, "vertex", -1
            axis = self._axis(P, pivot, interior)
            q = P[pivot[0]]
            W = P - q
            bz = W[:, 1] * axis[0] - W[:, 0] * axis[1]  # (axis x W)_z for a horizontal axis
            cand = bz < 0
            cand[S] = False
            if not np.any(cand):
                raise PartfeederError("jaw simulation: no next contact (internal error)")
            t = float(np.min(np.arctan2(np.maximum(W[cand, 2], 0.0), -bz[cand])))
            R = rotation_about(axis, t) @ R
        raise PartfeederError(
            f"jaw simulation of {self.part.name!r} did not settle within the Lemma 5.6 bound"
        )

    def _over(self, P: NDArray[np.float64], pivot: tuple[int, ...],
              eps: float | None = None) -> bool:
        """Whether the centre of mass is straight above the pivot, within
        ``eps`` (default the coplanar band of meta-stable facets; edge and
        vertex equilibria use the length tolerance)."""
        eps = self._eps if eps is None else eps
        if len(pivot) == 1:
            return float(np.hypot(*P[pivot[0], :2])) <= eps
        a, b = P[pivot[0], :2], P[pivot[1], :2]
        d = b - a
        return abs(float(d[0] * (-a[1]) - d[1] * (-a[0]))) / float(np.hypot(*d)) <= eps

    def _axis(self, P: NDArray[np.float64], pivot: tuple[int, ...],
              interior: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Horizontal rotation axis through the pivot along which the centre of
        mass (the origin) descends for a positive angle; when the centre is
        straight above the pivot (a meta-stable facet), the axis that lifts
        the contact polygon's ``interior`` point instead."""
        q = P[pivot[0]]
        over = interior is not None and self._over(P, pivot)
        if len(pivot) == 1:
            d = (q - interior)[:2] if over else -q[:2]  # type: ignore[operator]
            a = np.array([-d[1], d[0], 0.0])  # e_z x d
        else:
            e = P[pivot[1]] - q
            a = np.array([e[0], e[1], 0.0])
            if over:
                w = interior - q  # type: ignore[operator]
                if a[0] * w[1] - a[1] * w[0] < 0:  # (a x w)_z must be positive: it rises
                    a = -a
            else:
                w = -q
                if a[0] * w[1] - a[1] * w[0] > 0:  # (a x w)_z must be negative
                    a = -a
        return a / float(np.linalg.norm(a))

    def secondary(self, R: NDArray[np.float64], f: int) -> NDArray[np.float64]:
        """Push with the secondary plane on facet ``f`` (planar exact simulation)."""
        from partfeeder.simulation.push import simulate_push

        Rf, proj = self._projection(f)
        M = R @ Rf.T
        theta = math.atan2(M[1, 0], M[0, 0])
        sigma = simulate_push(proj, -theta, self.tol)
        c, s = math.cos(-sigma), math.sin(-sigma)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ Rf

    def apply(
        self, R: NDArray[np.float64], Q: NDArray[np.float64] | None
    ) -> tuple[NDArray[np.float64], str, int]:
        """One jaw application with action ``Q`` (``None``: identity)."""
        R1 = R if Q is None else Q @ R
        R2, kind, f = self.primary(R1)
        if kind != "face":
            return R2, kind, f
        return self.secondary(R2, f), kind, f

    def same_pose(
        self, R1: NDArray[np.float64], R2: NDArray[np.float64], spins: tuple[float, ...] = (0.0,)
    ) -> bool:
        """Whether two orientations put the hull in the same place (up to the
        part's own rotational symmetry), optionally also up to spins about the
        primary normal (a symmetric projection)."""
        from scipy.spatial import cKDTree

        A = self._rel @ R1.T
        tree = cKDTree(A)
        for sp in spins:
            c, s = math.cos(sp), math.sin(sp)
            Z = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            B = self._rel @ (Z @ R2).T
            d, _ = tree.query(B)
            if float(np.max(d)) <= 1e3 * self._eps:
                return True
        return False


def _foot_t(P: NDArray[np.float64], e: tuple[int, ...]) -> float:
    a, b = P[e[0], :2], P[e[1], :2]
    d = b - a
    return float((-a) @ d) / float(d @ d)


@dataclass(frozen=True)
class Simulation3D(SuccessRate):
    """Outcome of simulating a plan from many initial orientations."""

    n: int
    ok: NDArray[np.bool_]
    final_faces: NDArray[np.int64]
    unstable: int

    def report(self, design_schema: str, model: str) -> dict[str, Any]:
        """The ``partfeeder simulate`` object (``schema`` ``partfeeder/simulation@1``)
        of a re-simulated 3D design of schema ``design_schema`` in ``model``."""
        return {
            "schema": "partfeeder/simulation@1",
            "design_schema": design_schema,
            "model": model,
            "initial_orientations": self.n,
            "final_faces": self.final_faces.tolist(),
            "success_rate": self.success_rate,
            "verified": self.verified,
        }


def simulate_jaw_plan(
    part: Polyhedron,
    actions: list[NDArray[np.float64]],
    expected: NDArray[np.float64],
    *,
    n_random: int = 1000,
    seed: int = 0,
    extra: list[NDArray[np.float64]] | None = None,
    spins: tuple[float, ...] = (0.0,),
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> Simulation3D:
    """Run a jaw plan (``actions[0]`` meets the unknown orientation and is
    ignored) from ``n_random`` uniform random orientations plus ``extra``;
    every run must end in the pose ``expected`` (up to the part's symmetry and
    the given ``spins`` about the primary normal)."""
    sim = JawSimulator(part, tol)
    starts = list(random_rotations(n_random, seed)) + list(extra or [])
    ok = np.zeros(len(starts), dtype=bool)
    faces = np.full(len(starts), -1, dtype=np.int64)
    unstable = 0
    for i, R in enumerate(starts):
        good = True
        f = -1
        for k, Q in enumerate(actions):
            R, kind, f = sim.apply(R, None if k == 0 else Q)
            if kind != "face":
                good = False
                unstable += 1
                break
        faces[i] = f
        ok[i] = good and sim.same_pose(R, expected, spins)
    return Simulation3D(len(starts), ok, faces, unstable)
