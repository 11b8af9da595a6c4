"""The whole-part search for polyhedral parts, shared by the two-plane jaw
and the plates with fences (R.-P. Berretty, *Geometric design of part
feeders*, PhD thesis, Utrecht University, 2000, §5.2-5.5).

Both devices act on the same states, the stable orientations ``(facet,
sigma)`` of a :class:`partfeeder.mechanics.push3d.JawModel`, with two kinds of
action: *planar* actions (a jaw roll, a fence on the same plate) that move
every state within its facet by the facet's push function, and *primary*
actions (a jaw re-alignment, a new plate) that re-align the part with the
primary plane.  The 3D transfer functions are not monotonic (§5.5), so
there is no interval planner over the whole part; this module holds what
the two devices' searches have in common:

* sets of states and their images: pose classes (the part's own symmetry),
  exact images under planar and primary actions (:class:`Images`, with the
  robustness margin of a primary action);
* COLLIDEPRIMARYACTION (Lemma 5.3, :func:`collide_primary_actions`) and the
  choice of the best colliding primary action over pairs of remaining
  states (:func:`best_collision`);
* the two drivers: ORIENTPOLYHEDRON (§5.2, Theorem 5.4;
  :func:`orient_search`) and the greedy search over exact transfer maps
  (:func:`greedy_search`), both over a device's :class:`SearchSpace`, which
  says which actions the device can take (any rotation for the jaw; for
  plates only those the feeder's gravity and slope limits allow, §5.4).

Per facet, the planar actions that collide the rolls come from the generic
planner over the facet projection's transfer system (the device's
business: the jaw's or the fences' system).
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from partfeeder.geometry.polyhedron import rotation_about
from partfeeder.mechanics.push3d import JawModel
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "PERTURBATIONS",
    "pose_classes",
    "n_classes",
    "class_representatives",
    "collision_pairs",
    "roll_class_goal",
    "done",
    "roll_image",
    "boundary_distance",
    "min_rotation_to_z",
    "collide_primary_actions",
    "spread_directions",
    "Images",
    "Collision",
    "best_collision",
    "SearchSpace",
    "greedy_search",
    "orient_search",
]

#: perturbation angles (radians) of the robustness test of primary actions
PERTURBATIONS = (math.radians(2.0), math.radians(1.0), math.radians(0.5), math.radians(0.2))

States = tuple[int, ...]


# ------------------------------------------------------------ state sets
def pose_classes(model: JawModel) -> NDArray[np.int64]:
    """Physical pose class of every state: states whose orientations put the
    hull in the same place (the part's own rotational symmetry) share a class.

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import box
    >>> m = JawModel(box(2, 2, 2))
    >>> len(m.states), len(set(pose_classes(m).tolist()))
    (24, 1)
    """
    from scipy.spatial import cKDTree

    part = model.part
    rel = np.asarray(part.hull_vertices) - np.asarray(part.center_of_mass)
    eps = 1e3 * model.tol.coplanar * part.scale
    out = np.full(len(model.states), -1, dtype=np.int64)
    reps: dict[tuple[int, ...], list[tuple[int, Any]]] = {}
    for s in range(len(model.states)):
        P = rel @ model.rotation(s).T
        key = tuple(np.round(np.sort(P[:, 2]) / (1e4 * eps)).astype(np.int64).tolist())
        bucket = reps.setdefault(key, [])
        for cls, tree in bucket:
            d, _ = tree.query(P)
            if float(np.max(d)) <= eps:
                out[s] = cls
                break
        else:
            out[s] = s
            bucket.append((s, cKDTree(P)))
    _, inv = np.unique(out, return_inverse=True)
    return inv.astype(np.int64)


def n_classes(classes: NDArray[np.int64], states: States) -> int:
    """Number of pose classes among ``states``."""
    return len({int(classes[s]) for s in states})


def class_representatives(classes: NDArray[np.int64], states: States) -> list[int]:
    """The first of ``states`` in each pose class (``classes`` from
    :func:`pose_classes`), in the order of ``states``.

    Examples
    --------
    >>> class_representatives(np.array([0, 1, 0, 2]), (2, 0, 1, 3))
    [2, 1, 3]
    """
    reps: dict[int, int] = {}
    for s in states:
        reps.setdefault(int(classes[s]), s)
    return list(reps.values())


def collision_pairs(
    model: JawModel, classes: NDArray[np.int64], states: States
) -> list[tuple[int, int]]:
    """Pairs of :func:`class_representatives` of ``states`` to collide by a
    primary action (§5.2, Lemma 5.3): pairs on different resting facets
    first (a collision can merge them), then by state index.

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import box
    >>> m = JawModel(box(3, 2, 1))
    >>> cls = pose_classes(m)
    >>> pairs = collision_pairs(m, cls, tuple(range(len(m.states))))
    >>> len(set(cls.tolist())), len(pairs), all(cls[p] != cls[q] for p, q in pairs)
    (6, 15, True)
    """
    rep = class_representatives(classes, states)
    pairs = [(p, q) for i, p in enumerate(rep) for q in rep[i + 1 :]]
    pairs.sort(key=lambda pq: (model.states[pq[0]].face == model.states[pq[1]].face, pq))
    return pairs


def roll_class_goal(model: JawModel, states: States) -> bool:
    """All ``states`` on one facet and in one roll class of its projection's
    symmetry (the part is oriented up to that symmetry)."""
    faces = {model.states[s].face for s in states}
    if len(faces) != 1:
        return False
    f = faces.pop()
    q = model.symmetry[f]
    m = model.push[f].n_stable // q
    return len({model.states[s].index % m for s in states}) == 1


def done(model: JawModel, classes: NDArray[np.int64], states: States, strict: bool) -> bool:
    """One pose left (``strict``), or else one roll class of one facet."""
    return n_classes(classes, states) == 1 or (not strict and roll_class_goal(model, states))


def roll_image(model: JawModel, states: States, a: float) -> States:
    """The states after the planar action with reorientation ``a``."""
    return tuple(sorted({model.apply_planar(s, a) for s in states}))


def boundary_distance(model: JawModel, states: States, a: float) -> float:
    """Smallest angular distance of ``sigma + a`` to a step boundary of its
    facet's push function, over the given states."""
    best = math.inf
    for s in states:
        st = model.states[s]
        lo = np.asarray(model.push[st.face].lower)
        x = st.sigma + a
        d = np.abs(np.remainder(x - lo + math.pi, 2 * math.pi) - math.pi)
        best = min(best, float(d.min()))
    return best


# ------------------------------------------------------- primary actions
def min_rotation_to_z(
    w: NDArray[np.float64], tol: Tolerance = DEFAULT_TOLERANCE
) -> NDArray[np.float64]:
    """The smallest rotation taking unit vector ``w`` (jaw frame) to ``e_z``.

    Examples
    --------
    >>> R = min_rotation_to_z(np.array([1.0, 0.0, 0.0]))
    >>> [round(float(x), 9) + 0.0 for x in R @ [1.0, 0.0, 0.0]]
    [0.0, 0.0, 1.0]
    """
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(w, z)
    s = float(np.linalg.norm(axis))
    c = float(w @ z)
    if s <= tol.angle:
        return np.eye(3) if c > 0 else rotation_about([1.0, 0.0, 0.0], math.pi)
    return rotation_about(axis, math.atan2(s, c))


def collide_primary_actions(model: JawModel, s1: int, s2: int) -> list[NDArray[np.float64]]:
    """COLLIDEPRIMARYACTION (§5.2, Lemma 5.3): the two antipodal primary
    actions after which states ``s1`` and ``s2`` meet the primary plane with
    the same contact direction (the rotation axis of ``R2^T R1``), so that
    both descend to the same facet.  Empty if the two orientations are equal.
    """
    R1, R2 = model.rotation(s1), model.rotation(s2)
    M = R2.T @ R1
    axis = np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
    if float(np.linalg.norm(axis)) <= model.tol.angle:
        # angle 0 or pi: the axis is the eigenvector of eigenvalue 1
        vals, vecs = np.linalg.eig(M)
        k = int(np.argmin(np.abs(vals - 1.0)))
        axis = np.real(vecs[:, k])
        if np.allclose(M, np.eye(3), atol=model.tol.angle):
            return []
    u = axis / float(np.linalg.norm(axis))
    return [min_rotation_to_z(R1 @ (sgn * u), model.tol) for sgn in (1.0, -1.0)]


def spread_directions(n: int) -> NDArray[np.float64]:
    """``n`` unit vectors spread evenly over the sphere (a Fibonacci lattice).

    Examples
    --------
    >>> d = spread_directions(24)
    >>> d.shape, bool(np.allclose(np.linalg.norm(d, axis=1), 1.0))
    ((24, 3), True)
    """
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    r = np.sqrt(1 - z * z)
    t = math.pi * (1 + 5**0.5) * i
    return np.c_[r * np.cos(t), r * np.sin(t), z]


#: alignments already computed, per model (shared by every search over it)
_ALIGNMENTS: weakref.WeakKeyDictionary[JawModel, dict[Any, Any]] = weakref.WeakKeyDictionary()


class Images:
    """Exact images of state sets under primary actions (spec §5.1: steepest
    descent onto the primary plane, then the secondary push).

    The descent depends only on the contact direction ``u = R^T e_z``: its
    simple rotations are about axes fixed in the part frame and horizontal
    in the jaw frame, so a spin ``Rz(a)`` of the jaw commutes with it,
    ``align(Rz(a) R) = Rz(a) align(R)``.  Alignments are therefore cached per
    state and contact direction (rounded to ``1e-12``) and reused for every
    action that differs only by such a spin (the first fence's angle on a new
    plate, perturbations about the plate normal); only the secondary push is
    recomputed.
    """

    def __init__(self, model: JawModel) -> None:
        self.model = model
        self._cache = _ALIGNMENTS.setdefault(model, {})

    def apply(self, s: int, Q: NDArray[np.float64]) -> int | None:
        """State after the primary action ``Q`` from state ``s`` (``None``:
        the part stops at an unstable equilibrium)."""
        q = Q[2]
        key = (s, round(float(q[0]), 12), round(float(q[1]), 12), round(float(q[2]), 12))
        hit = self._cache.get(key)
        if hit is None:
            t, al = self.model.settle(Q @ self.model.rotation(s))
            self._cache[key] = (Q, t, al)
            return t
        Q0, t0, al = hit
        if t0 is None:
            return None
        if Q0 is Q or np.array_equal(Q0, Q):
            return int(t0)
        return self.model.pushed_state(int(al.feature), (Q @ Q0.T) @ al.rotation)

    def primary(self, states: States, Q: NDArray[np.float64]) -> States | None:
        """The image of ``states`` under ``Q``, or ``None`` when one of them
        stops at an unstable equilibrium."""
        out = set()
        for s in states:
            t = self.apply(s, Q)
            if t is None:
                return None
            out.add(t)
        return tuple(sorted(out))

    def margin(self, states: States, Q: NDArray[np.float64]) -> float:
        """Largest tested perturbation angle (:data:`PERTURBATIONS`, rotations
        of ``Q`` about the jaw's axes and two diagonals) that changes no
        state's image (0 if even the smallest does)."""
        base = [self.apply(s, Q) for s in states]
        axes = (
            np.array([1.0, 0, 0]),
            np.array([0, 1.0, 0]),
            np.array([0, 0, 1.0]),
            np.array([1.0, 1.0, 0]) / math.sqrt(2),
            np.array([1.0, -1.0, 0]) / math.sqrt(2),
        )
        for d in PERTURBATIONS:
            ok = True
            for ax in axes:
                for sg in (1.0, -1.0):
                    P = rotation_about(ax, sg * d) @ Q
                    if [self.apply(s, P) for s in states] != base:
                        ok = False
                        break
                if not ok:
                    break
            if ok:
                return d
        return 0.0


@dataclass(frozen=True)
class Collision:
    """A primary action that collides states (:func:`best_collision`)."""

    rotation: NDArray[np.float64]
    image: States
    face: int
    margin: float
    #: the device's description of the action (e.g. a plate's slope and heading)
    extra: Any


def best_collision(
    model: JawModel,
    classes: NDArray[np.int64],
    current: States,
    images: Images,
    actions: Callable[[int, int], Iterable[tuple[NDArray[np.float64], Any]]],
    after: Callable[[int, States], States],
    max_pairs: int = 12,
) -> Collision | None:
    """The best COLLIDEPRIMARYACTION over a few pairs of remaining states
    (§5.2): fewest pose classes after the action and the roll sequence of
    the facet the pair lands on (``after(face, image)``), the most robust to
    perturbations among the best (:meth:`Images.margin`).

    ``actions(s1, s2)`` yields the device's admissible actions that collide
    the pair, with the device's description of each.  Pairs on different
    facets come first; the search stops after the first pair with an action
    that leaves one pose.
    """
    pairs = collision_pairs(model, classes, current)
    n0 = n_classes(classes, current)
    found: list[tuple[int, NDArray[np.float64], States, int, Any]] = []
    for s1, s2 in pairs[:max_pairs]:
        for Q, extra in actions(s1, s2):
            img = images.primary(current, Q)
            if img is None:
                continue
            t1, t2 = images.apply(s1, Q), images.apply(s2, Q)
            assert t1 is not None and t2 is not None
            f = model.states[t1].face
            if model.states[t2].face != f:
                continue  # degenerate: the common contact direction is on a basin boundary
            n = n_classes(classes, after(f, img))
            if n < n0:
                found.append((n, Q, img, f, extra))
        if found and min(x[0] for x in found) <= 1:
            break
    if not found:
        return None
    nbest = min(x[0] for x in found)
    top = [x for x in found if x[0] == nbest][:4]
    scored = [(images.margin(current, x[1]), x) for x in top]
    margin, (_, Q, img, f, extra) = max(scored, key=lambda mx: mx[0])
    return Collision(Q, img, f, margin, extra)


# ---------------------------------------------------------------- drivers
class SearchSpace(Protocol):
    """What a device offers the drivers: its current possible states and the
    actions it can take from them."""

    model: JawModel
    classes: NDArray[np.int64]
    tol: Tolerance
    current: States

    def planar_moves(self) -> Iterator[tuple[States, float, Any]]:
        """Candidate planar actions: ``(image, boundary margin, move)``."""
        ...

    def primary_moves(self) -> Iterable[Iterable[tuple[Any, States]]]:
        """Groups of candidate primary actions ``(move, image)``; a later
        group is tried only when no action of the earlier ones reduces the
        poses."""
        ...

    def commit(self, kind: str, move: Any, image: States) -> None:
        """Take a move (``kind`` ``"planar"`` or ``"primary"``)."""
        ...

    def facet_rolls(self, f: int) -> bool:
        """Apply facet ``f``'s roll-colliding sequence; False if it has none."""
        ...

    def orient_step(self) -> bool:
        """One ORIENTPOLYHEDRON step (a colliding primary action and the
        landing facet's sequence); False when none is found."""
        ...

    def at_limit(self) -> bool:
        """The greedy search has used its budget of actions."""
        ...

    def limit_error(self, greedy: bool) -> Exception:
        """What to raise at the greedy search's budget (``greedy``) or at
        ORIENTPOLYHEDRON's iteration bound."""
        ...

    def no_design(self, greedy: bool) -> Exception:
        """What to raise when no action makes progress."""
        ...


def greedy_search(space: SearchSpace, symmetric_at_limit: bool = True) -> None:
    """The greedy search over exact transfer maps (§5.5): at each step the
    planar action leaving the fewest poses (largest boundary margin among
    equals, margins above ``tol.margin`` only), else the primary action
    leaving the fewest; if none reduces the poses, the roll sequence of the
    facet with most poses, or one ORIENTPOLYHEDRON step.  Runs until one
    pose is left (or one roll class of one facet, when nothing else works).

    Raises
    ------
    NoDesignExists
        From ``space`` (``limit_error``, ``no_design``).
    """
    model, classes, tol = space.model, space.classes, space.tol
    while not done(model, classes, space.current, True):
        if space.at_limit():
            if symmetric_at_limit and done(model, classes, space.current, False):
                break
            raise space.limit_error(True)
        cur = space.current
        n0 = n_classes(classes, cur)
        best: tuple[tuple[int, float], str, Any, States] | None = None
        for img, m, move in space.planar_moves():
            n = n_classes(classes, img)
            if n < n0 and m > tol.margin and (best is None or (n, -m) < best[0]):
                best = ((n, -m), "planar", move, img)
        if best is None:
            for group in space.primary_moves():
                for move, img in group:
                    n = n_classes(classes, img)
                    if n < n0 and (best is None or (n, 0.0) < best[0]):
                        best = ((n, 0.0), "primary", move, img)
                if best is not None:
                    break
        if best is not None:
            _, kind, move, img = best
            space.commit(kind, move, img)
            continue
        per_face: dict[int, set[int]] = {}
        for s in cur:
            per_face.setdefault(model.states[s].face, set()).add(int(classes[s]))
        f = max(per_face, key=lambda k: len(per_face[k]))
        if len(per_face[f]) > 1 and space.facet_rolls(f):
            if n_classes(classes, space.current) < n0:
                continue
        if not space.orient_step():
            if done(model, classes, space.current, False):
                break
            raise space.no_design(True)


def orient_search(space: SearchSpace) -> bool:
    """ORIENTPOLYHEDRON (§5.2, Theorem 5.4): the roll sequence of every
    occupied stable facet, then colliding primary actions (each followed by
    its landing facet's sequence) until one pose is left.  Returns whether
    one pose is left (else one roll class of one facet is).

    Raises
    ------
    NoDesignExists
        From ``space.no_design`` when no collision makes progress, or
        ``space.limit_error`` after ``4 * states + 4`` steps.
    """
    model, classes = space.model, space.classes
    for f in model.faces:  # initialisation: one roll per facet
        if done(model, classes, space.current, True):
            break
        if f in {model.states[s].face for s in space.current}:
            space.facet_rolls(f)
    for _ in range(4 * len(model.states) + 4):
        if done(model, classes, space.current, True):
            break
        if not space.orient_step():
            if done(model, classes, space.current, False):
                break
            raise space.no_design(False)
    if not done(model, classes, space.current, False):
        raise space.limit_error(False)
    return done(model, classes, space.current, True)
