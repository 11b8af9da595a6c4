"""Push plans for the generic two-plane jaw (spec 5.2-5.3).

The states are the part's stable orientations on the jaw, ``(facet,
sigma)`` (:class:`partfeeder.mechanics.push3d.JawModel`).  Two kinds of
action:

* a **roll action** ``Q = Rz(-a)`` (a spin about the primary normal): on its
  facet the part meets the secondary plane reoriented by ``a``, so every
  state moves by the planar basic push action ``push_f(sigma + a)``.  Per
  facet these actions form the planar jaw's transfer system
  (:func:`partfeeder.feeders.jaw.jaw_system` of the facet's projection), and
  COLLIDEROLLSSEQUENCE (Lemma 5.2) is that system's shortest plan from the
  generic planner (:func:`partfeeder.planning.shortest_plan`);
* a **primary action** (any other ``Q``): the part re-aligns with the primary
  plane.  COLLIDEPRIMARYACTION (Lemma 5.3) takes two states with orientations
  ``R1, R2`` and the rotation axis ``u`` of ``R2^T R1``: both states then meet
  the primary plane with the same contact direction ``u`` in the part frame,
  so they descend to the same facet.  ``u`` and ``-u`` are the two antipodal
  choices.

ORIENTPOLYHEDRON (spec 5.2) first applies COLLIDEROLLSSEQUENCE for every
stable facet (one roll left per facet), then repeatedly collides two
remaining states by a primary action followed by COLLIDEROLLSSEQUENCE on the
facet they share.  The 3D transfer functions are not monotonic (spec 5.5),
so there is no interval planner for the whole problem; :func:`search_plan`
is a greedy search over exact transfer maps that tries every distinct
planar action of every occupied facet (:func:`partfeeder.planning.candidate_actions`)
and a set of primary actions at each step, falling back to ORIENTPOLYHEDRON
steps when nothing reduces the possible states; :func:`plan_jaw3d` returns
the shorter of the two plans.

Symmetry.  States that put the hull in the same place are one physical
pose (the part's own rotational symmetry); a plan ends when one pose is
left.  A facet whose projection's push function has period ``2*pi/q``
(``q > 1``) can only be oriented up to that symmetry by roll actions; if the
plan cannot leave such facets it ends with one facet and one roll class
and says so (``oriented_up_to``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.errors import InvalidDesign, NoDesignExists
from partfeeder.geometry.polyhedron import (
    Polyhedron,
    matrix_from_quaternion,
    quaternion_from_matrix,
    rotation_about,
)
from partfeeder.mechanics.push3d import JawModel, rot_z
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "MODEL",
    "SCHEMA",
    "Action3D",
    "FinalPose3D",
    "Plan3D",
    "pose_classes",
    "class_representatives",
    "collision_pairs",
    "collide_rolls_sequence",
    "collide_primary_actions",
    "orient_polyhedron",
    "search_plan",
    "plan_jaw3d",
    "verify_plan",
    "jaw3d_json",
    "resimulate",
]

MODEL = (
    "generic two-plane jaw, quasi-static and frictionless (spec 5.1): steepest descent onto the "
    "primary plane z=0 by simple rotations, then a planar push by the secondary plane x=0"
)
SCHEMA = "partfeeder/jaw3d-plan@1"

#: perturbation angles (radians) of the robustness test of primary actions
_PERTURB = (math.radians(2.0), math.radians(1.0), math.radians(0.5), math.radians(0.2))


@dataclass(frozen=True)
class Action3D:
    """One application of the jaw.

    Attributes
    ----------
    kind : str
        ``"first"`` (meets an unknown orientation), ``"roll"`` or ``"primary"``.
    rotation : (3, 3) array
        The action ``Q`` (jaw frame): ``R <- Q R`` before the jaw closes.
    reorientation : float or None
        Roll actions: the planar reorientation ``a`` (``Q = Rz(-a)``).
    face : int or None
        Roll actions: the stable facet whose rolls the sequence collides;
        primary actions: the facet the collided pair lands on.
    possible : tuple of int
        State ids possible after the action (exact, from the model).
    margin : float
        Roll actions: the smallest angular distance (radians) of any possible
        state's contact direction to a step boundary of its facet's push
        function; primary actions: the largest tested perturbation of ``Q``
        (rotations up to 2 degrees about the jaw axes) that changes no
        outcome (0 if even 0.2 degrees does).
    """

    kind: str
    rotation: NDArray[np.float64]
    reorientation: float | None
    face: int | None
    possible: tuple[int, ...]
    margin: float


class FinalPose3D:
    """The final pose of a 3D design (a jaw plan, a plate design) from its
    ``model``, ``up_to`` (``"pose"`` or ``"projection-symmetry"``) and
    ``final_state`` (fields or properties of the subclass)."""

    model: JawModel
    up_to: str
    final_state: int

    @property
    def final_rotation(self) -> NDArray[np.float64]:
        """Orientation of the part in the last jaw frame."""
        return self.model.rotation(self.final_state)

    @property
    def final_face(self) -> int:
        """Hull facet index of the final resting facet."""
        return self.model.states[self.final_state].face

    @property
    def spins(self) -> tuple[float, ...]:
        """Spins about the primary normal under which the final pose is only
        known up to the projection's symmetry (``(0,)`` if oriented fully)."""
        if self.up_to == "pose":
            return (0.0,)
        q = self.model.symmetry[self.final_face]
        return tuple(2 * math.pi * k / q for k in range(q))


@dataclass(frozen=True)
class Plan3D(FinalPose3D):
    """A jaw plan that orients a polyhedral part.

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import box
    >>> plan = plan_jaw3d(box(3, 2, 1))
    >>> plan.up_to, plan.spins, plan.final_face == plan.model.states[plan.final_state].face
    ('pose', (0.0,), True)
    """

    model: JawModel
    actions: tuple[Action3D, ...]
    method: str
    up_to: str
    classes: NDArray[np.int64] = field(repr=False)

    @property
    def length(self) -> int:
        """Number of jaw applications."""
        return len(self.actions)

    @property
    def final_state(self) -> int:  # type: ignore[override]
        return self.actions[-1].possible[0]


# ------------------------------------------------------------------ helpers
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
    # renumber
    _, inv = np.unique(out, return_inverse=True)
    return inv.astype(np.int64)


def _boundary_distance(model: JawModel, states: tuple[int, ...], a: float) -> float:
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


def _roll_image(model: JawModel, states: tuple[int, ...], a: float) -> tuple[int, ...]:
    return tuple(sorted({model.apply_planar(s, a) for s in states}))


def collide_rolls_sequence(
    model: JawModel, f: int, tol: Tolerance = DEFAULT_TOLERANCE
) -> list[tuple[float, tuple[float, float]]]:
    """COLLIDEROLLSSEQUENCE (spec Lemma 5.2): planar reorientations that bring
    every stable roll on facet ``f`` to one (up to the projection's symmetry),
    with their admissible intervals.

    It is the shortest plan of the planar jaw on the facet's projection, from
    the generic planner; its first push is any jaw application, so only the
    ``k - 1`` reorientations are returned.

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import tetrahedron
    >>> m = JawModel(tetrahedron())
    >>> [len(collide_rolls_sequence(m, f)) for f in m.faces]
    [2, 2, 2, 2]
    """
    from partfeeder.feeders.jaw import jaw_system
    from partfeeder.planning import shortest_plan

    plan = shortest_plan(jaw_system(model.projections[f], tol), tol)
    out = []
    for st in plan.steps[1:]:
        assert st.reorientation is not None and st.interval is not None
        out.append((float(st.reorientation), (float(st.interval[0]), float(st.interval[1]))))
    return out


def _min_rotation_to_z(
    w: NDArray[np.float64], tol: Tolerance = DEFAULT_TOLERANCE
) -> NDArray[np.float64]:
    """The smallest rotation taking unit vector ``w`` (jaw frame) to ``e_z``."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(w, z)
    s = float(np.linalg.norm(axis))
    c = float(w @ z)
    if s <= tol.angle:
        return np.eye(3) if c > 0 else rotation_about([1.0, 0.0, 0.0], math.pi)
    return rotation_about(axis, math.atan2(s, c))


def collide_primary_actions(model: JawModel, s1: int, s2: int) -> list[NDArray[np.float64]]:
    """COLLIDEPRIMARYACTION (spec Lemma 5.3): the two antipodal primary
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
    return [_min_rotation_to_z(R1 @ (sgn * u), model.tol) for sgn in (1.0, -1.0)]


class _Images:
    """Exact images of state sets under actions (cached per action)."""

    def __init__(self, model: JawModel) -> None:
        self.model = model

    def primary(self, states: tuple[int, ...], Q: NDArray[np.float64]) -> tuple[int, ...] | None:
        out = set()
        for s in states:
            t = self.model.apply(s, Q)
            if t is None:
                return None
            out.add(t)
        return tuple(sorted(out))

    def margin(self, states: tuple[int, ...], Q: NDArray[np.float64]) -> float:
        """Largest tested perturbation angle that changes no state's image."""
        base = [self.model.apply(s, Q) for s in states]
        axes = (
            np.array([1.0, 0, 0]),
            np.array([0, 1.0, 0]),
            np.array([0, 0, 1.0]),
            np.array([1.0, 1.0, 0]) / math.sqrt(2),
            np.array([1.0, -1.0, 0]) / math.sqrt(2),
        )
        for d in _PERTURB:
            ok = True
            for ax in axes:
                for sg in (1.0, -1.0):
                    P = rotation_about(ax, sg * d) @ Q
                    if [self.model.apply(s, P) for s in states] != base:
                        ok = False
                        break
                if not ok:
                    break
            if ok:
                return d
        return 0.0


def _n_classes(classes: NDArray[np.int64], states: tuple[int, ...]) -> int:
    return len({int(classes[s]) for s in states})


def class_representatives(classes: NDArray[np.int64], states: tuple[int, ...]) -> list[int]:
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
    model: JawModel, classes: NDArray[np.int64], states: tuple[int, ...]
) -> list[tuple[int, int]]:
    """Pairs of :func:`class_representatives` of ``states`` to collide by a
    primary action (spec 5.2, Lemma 5.3): pairs on different resting facets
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


def _roll_class_goal(model: JawModel, states: tuple[int, ...]) -> bool:
    faces = {model.states[s].face for s in states}
    if len(faces) != 1:
        return False
    f = faces.pop()
    q = model.symmetry[f]
    m = model.push[f].n_stable // q
    return len({model.states[s].index % m for s in states}) == 1


def _safe_roll(
    model: JawModel, states: tuple[int, ...], a: float, lo: float, hi: float, tol: Tolerance
) -> float:
    """A reorientation in ``(lo, hi)`` (default ``a``) as far as possible from
    every state's step boundaries, among 33 evenly spaced candidates."""
    best_a, best_d = a, _boundary_distance(model, states, a)
    lo2, hi2 = lo + tol.margin, hi - tol.margin
    if hi2 > lo2:
        for x in np.linspace(lo2, hi2, 33):
            d = _boundary_distance(model, states, float(x))
            if d > best_d + tol.angle:
                best_a, best_d = float(x), d
    return best_a


class _Builder:
    """Accumulates actions and the possible states."""

    def __init__(self, model: JawModel, tol: Tolerance) -> None:
        self.model = model
        self.tol = tol
        self.images = _Images(model)
        self.current: tuple[int, ...] = tuple(range(len(model.states)))
        self.actions: list[Action3D] = [
            Action3D("first", np.eye(3), None, None, self.current, math.inf)
        ]

    def roll(self, a: float, face: int | None, interval: tuple[float, float] | None = None) -> None:
        if interval is not None:
            a = _safe_roll(self.model, self.current, a, interval[0], interval[1], self.tol)
        margin = _boundary_distance(self.model, self.current, a)
        self.current = _roll_image(self.model, self.current, a)
        self.actions.append(Action3D("roll", rot_z(-a), float(a), face, self.current, margin))

    def primary(self, Q: NDArray[np.float64], img: tuple[int, ...], face: int | None) -> None:
        margin = self.images.margin(self.current, Q)
        self.current = img
        self.actions.append(Action3D("primary", Q, None, face, img, margin))

    def rolls(self, f: int, seqs: dict[int, list[tuple[float, tuple[float, float]]]]) -> None:
        for a, iv in seqs[f]:
            self.roll(a, f, iv)


def _finish(model: JawModel, b: _Builder, classes: NDArray[np.int64], method: str) -> Plan3D:
    if _n_classes(classes, b.current) == 1:
        up_to = "pose"
    elif _roll_class_goal(model, b.current):
        up_to = "projection-symmetry"
    else:  # pragma: no cover - callers check
        raise NoDesignExists("internal: plan does not end in one state")
    return Plan3D(model, tuple(b.actions), method, up_to, classes)


def _done(
    model: JawModel, classes: NDArray[np.int64], states: tuple[int, ...], strict: bool
) -> bool:
    return _n_classes(classes, states) == 1 or (not strict and _roll_class_goal(model, states))


def _best_collision(
    model: JawModel,
    b: _Builder,
    classes: NDArray[np.int64],
    seqs: dict[int, list[tuple[float, tuple[float, float]]]],
    max_pairs: int = 12,
) -> tuple[NDArray[np.float64], tuple[int, ...], int] | None:
    """The best COLLIDEPRIMARYACTION over a few pairs of remaining states:
    fewest pose classes after the action and the facet's roll sequence."""
    cur = b.current
    pairs = collision_pairs(model, classes, cur)
    found: list[tuple[int, NDArray[np.float64], tuple[int, ...], int]] = []
    n0 = _n_classes(classes, cur)
    for s1, s2 in pairs[:max_pairs]:
        for Q in collide_primary_actions(model, s1, s2):
            img = b.images.primary(cur, Q)
            if img is None:
                continue
            t1, t2 = model.apply(s1, Q), model.apply(s2, Q)
            assert t1 is not None and t2 is not None
            f = model.states[t1].face
            if model.states[t2].face != f:
                continue  # degenerate: the common contact direction is on a basin boundary
            after = img
            for a, _ in seqs[f]:
                after = _roll_image(model, after, a)
            n = _n_classes(classes, after)
            if n < n0:
                found.append((n, Q, img, f))
        if found and min(x[0] for x in found) <= 1:
            break
    if not found:
        return None
    nbest = min(x[0] for x in found)
    top = [x for x in found if x[0] == nbest][:4]
    # among the best, the most robust to perturbations of the action
    _, Q, img, f = max(top, key=lambda x: b.images.margin(cur, x[1]))
    return Q, img, f


def orient_polyhedron(
    part_or_model: Polyhedron | JawModel, tol: Tolerance = DEFAULT_TOLERANCE
) -> Plan3D:
    """ORIENTPOLYHEDRON (spec 5.2, Theorem 5.4).

    Raises
    ------
    NoDesignExists
        If no collision makes progress (symmetric projections that no primary
        action can break).

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import tetrahedron
    >>> p = orient_polyhedron(tetrahedron())
    >>> p.up_to, len(p.actions[-1].possible)
    ('pose', 1)
    """
    model = part_or_model if isinstance(part_or_model, JawModel) else JawModel(part_or_model, tol)
    classes = pose_classes(model)
    seqs = {f: collide_rolls_sequence(model, f, tol) for f in model.faces}
    b = _Builder(model, tol)
    if _done(model, classes, b.current, True):
        return _finish(model, b, classes, "orient-polyhedron")
    for f in model.faces:  # initialisation: one roll per facet
        if len({model.states[s].face for s in b.current} & {f}):
            b.rolls(f, seqs)
        if _done(model, classes, b.current, True):
            return _finish(model, b, classes, "orient-polyhedron")
    for _ in range(4 * len(model.states) + 4):
        if _done(model, classes, b.current, True):
            break
        hit = _best_collision(model, b, classes, seqs)
        if hit is None:
            if _done(model, classes, b.current, False):
                break
            raise NoDesignExists(
                f"no jaw plan found for {model.part.name!r}: "
                f"{_n_classes(classes, b.current)} poses "
                "remain and no primary action collides them (symmetric projections: "
                + _symmetry_text(model)
                + ")"
            )
        Q, img, f = hit
        b.primary(Q, img, f)
        b.rolls(f, seqs)
    if not _done(model, classes, b.current, False):
        raise NoDesignExists(f"no jaw plan found for {model.part.name!r} (iteration bound reached)")
    return _finish(model, b, classes, "orient-polyhedron")


def _symmetry_text(model: JawModel) -> str:
    sym = {f: q for f, q in model.symmetry.items() if q > 1}
    if not sym:
        return "none"
    return ", ".join(f"facet {f}: {q}-fold" for f, q in sorted(sym.items()))


def _fibonacci(n: int) -> NDArray[np.float64]:
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    r = np.sqrt(1 - z * z)
    t = math.pi * (1 + 5**0.5) * i
    return np.c_[r * np.cos(t), r * np.sin(t), z]


def search_plan(
    part_or_model: Polyhedron | JawModel,
    tol: Tolerance = DEFAULT_TOLERANCE,
    max_length: int | None = None,
    n_directions: int = 24,
) -> Plan3D:
    """A greedy search for a short plan (module docstring).

    At each step: the planar action (one per distinct transfer map of every
    occupied facet, from :func:`partfeeder.planning.candidate_actions`) or
    primary action (Lemma 5.3 pairs, ``n_directions`` spread directions) that
    leaves the fewest poses; if none reduces them, the roll sequence of the
    facet with most poses, or one ORIENTPOLYHEDRON step.

    Raises
    ------
    NoDesignExists
        If it finds no plan within ``max_length`` actions.
    """
    from partfeeder.feeders.jaw import jaw_system
    from partfeeder.planning import candidate_actions

    model = part_or_model if isinstance(part_or_model, JawModel) else JawModel(part_or_model, tol)
    classes = pose_classes(model)
    seqs = {f: collide_rolls_sequence(model, f, tol) for f in model.faces}
    systems = {f: jaw_system(model.projections[f], tol) for f in model.faces}
    cands = {
        f: [a for a, _ in candidate_actions(systems[f], systems[f].transitions[0], tol)]
        for f in model.faces
    }
    dirs = [_min_rotation_to_z(d) for d in _fibonacci(n_directions)]
    limit = max_length if max_length is not None else 10 * len(model.states) + 10
    b = _Builder(model, tol)
    while not _done(model, classes, b.current, True):
        if len(b.actions) >= limit:
            if _done(model, classes, b.current, False):
                break
            raise NoDesignExists(f"search found no jaw plan within {limit} actions")
        n0 = _n_classes(classes, b.current)
        best: tuple[tuple[int, float], str, Any, tuple[int, ...]] | None = None
        for f in sorted({model.states[s].face for s in b.current}):
            for a in cands[f]:
                img = _roll_image(model, b.current, a)
                n = _n_classes(classes, img)
                m = _boundary_distance(model, b.current, a)
                if n < n0 and m > tol.margin and (best is None or (n, -m) < best[0]):
                    best = ((n, -m), "roll", a, img)
        if best is None:
            rep = class_representatives(classes, b.current)
            prim = [
                Q
                for i, p in enumerate(rep[:6])
                for q in rep[i + 1 : 6]
                for Q in collide_primary_actions(model, p, q)
            ] + dirs
            for Q in prim:
                img = b.images.primary(b.current, Q)  # type: ignore[assignment]
                if img is None:
                    continue
                n = _n_classes(classes, img)
                if n < n0 and (best is None or (n, 0.0) < best[0]):
                    best = ((n, 0.0), "primary", Q, img)
        if best is not None:
            _, kind, act, img = best
            if kind == "roll":
                b.roll(float(act), None)
            else:
                b.primary(act, img, model.states[img[0]].face)
            continue
        # nothing reduces: the roll sequence of the facet with most poses, or an ORIENT step
        per_face: dict[int, set[int]] = {}
        for s in b.current:
            per_face.setdefault(model.states[s].face, set()).add(int(classes[s]))
        f = max(per_face, key=lambda k: len(per_face[k]))
        if len(per_face[f]) > 1 and seqs[f]:
            b.rolls(f, seqs)
            if _n_classes(classes, b.current) < n0:
                continue
        hit = _best_collision(model, b, classes, seqs)
        if hit is None:
            if _done(model, classes, b.current, False):
                break
            raise NoDesignExists(f"search found no jaw plan for {model.part.name!r}")
        Q, img, f = hit
        b.primary(Q, img, f)
        b.rolls(f, seqs)
    return _finish(model, b, classes, "search")


def plan_jaw3d(part: Polyhedron, tol: Tolerance = DEFAULT_TOLERANCE, search: bool = True) -> Plan3D:
    """A jaw plan that orients ``part``: the shorter of ORIENTPOLYHEDRON and the
    greedy search (the search is skipped for parts with more than 400 stable
    states, where it would dominate the running time).

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import tetrahedron
    >>> plan_jaw3d(tetrahedron()).length <= orient_polyhedron(tetrahedron()).length
    True
    """
    model = JawModel(part, tol)
    best = orient_polyhedron(model, tol)
    if search and len(model.states) <= 400:
        try:
            other = search_plan(model, tol, max_length=best.length)
        except NoDesignExists:
            other = None
        if other is not None and (other.length, other.up_to != "pose") < (
            best.length,
            best.up_to != "pose",
        ):
            best = other
    return best


# ------------------------------------------------------------ verification
def verify_plan(plan: Plan3D, n_random: int = 1000, seed: int = 0):  # type: ignore[no-untyped-def]
    """Simulate the plan (:func:`partfeeder.simulation.push3d.simulate_jaw_plan`)
    from ``n_random`` uniform random orientations plus every stable state."""
    from partfeeder.simulation.push3d import simulate_jaw_plan

    m = plan.model
    extra = [m.rotation(s) for s in range(len(m.states))]
    return simulate_jaw_plan(
        m.part,
        [a.rotation for a in plan.actions],
        plan.final_rotation,
        n_random=n_random,
        seed=seed,
        extra=extra,
        spins=plan.spins,
        tol=m.tol,
    )


# ---------------------------------------------------------------- reporting
def stable_faces_json(model: JawModel) -> list[dict[str, Any]]:
    """``stable_faces``: per stable facet its outward normal (part frame) and
    the planar data of its projection (stable orientations, period, symmetry)."""
    out = []
    for k, f in enumerate(model.faces):
        fa = model.part.facets[f]
        fn = model.push[f]
        q = model.symmetry[f]
        out.append(
            {
                "index": k,
                "normal": [float(x) for x in fa.normal],
                "hull_facet": int(f),
                "area": fa.area,
                "stable_orientations": [float(x) for x in fn.stable],
                "period": 2 * math.pi / q,
                "symmetry_order": q,
                "reference_orientation": quaternion_from_matrix(model.frames[f]),
            }
        )
    return out


def _state_json(model: JawModel, s: int) -> dict[str, Any]:
    st = model.states[s]
    return {
        "face": model.faces.index(st.face),
        "roll": st.sigma,
        "orientation": quaternion_from_matrix(model.rotation(s)),
    }


def jaw3d_json(plan: Plan3D, verified: bool, n_checked: int) -> dict[str, Any]:
    """The ``partfeeder/jaw3d-plan@1`` object (docs/formats.md, "Polyhedral parts").

    The planar common fields hold the final facet's data:
    ``stable_orientations`` are the stable contact directions of the secondary
    plane on the final facet's projection, ``period`` its push function's
    period, and ``final_orientation`` is (per docs/formats.md for polyhedral
    parts) the final orientation as a quaternion ``(w, x, y, z)``.
    """
    from partfeeder.io.design_json import common_fields

    m = plan.model
    f = plan.final_face
    q = m.symmetry[f]
    d = common_fields(SCHEMA, m.part, m.push[f].stable, 2 * math.pi / q, 0.0, verified, MODEL)  # type: ignore[arg-type]
    d["final_orientation"] = quaternion_from_matrix(plan.final_rotation)
    d.update(
        {
            "frame": "jaw: primary plane z=0 pushing +z, secondary plane x=0 pushing +x; "
            "orientation R "
            "maps part to jaw coordinates; quaternions (w, x, y, z)",
            "stable_faces": stable_faces_json(m),
            "final_face": m.faces.index(f),
            "final_roll": m.states[plan.final_state].sigma,
            "oriented_up_to": "part symmetry"
            if plan.up_to == "pose"
            else f"{q}-fold symmetry of the final facet's projection",
            "symmetric_projections": [
                {"face": m.faces.index(g), "symmetry_order": qq, "period": 2 * math.pi / qq}
                for g, qq in sorted(m.symmetry.items())
                if qq > 1
            ],
            "actions": [quaternion_from_matrix(a.rotation) for a in plan.actions],
            "steps": [
                {
                    "step": k + 1,
                    "kind": a.kind,
                    "action": quaternion_from_matrix(a.rotation),
                    "reorientation": a.reorientation,
                    "contact_direction": [
                        float(x) for x in a.rotation.T @ np.array([0.0, 0.0, 1.0])
                    ],
                    "face": None if a.face is None else m.faces.index(a.face),
                    "margin": None if a.kind == "first" else a.margin,
                    "possible": [_state_json(m, s) for s in a.possible],
                }
                for k, a in enumerate(plan.actions)
            ],
            "pushes": plan.length,
            "method": plan.method,
            "verified_initial_orientations": n_checked,
        }
    )
    return d


def resimulate(data: dict[str, Any], n_random: int = 1000, seed: int = 0) -> dict[str, Any]:
    """Re-run a saved ``jaw3d-plan@1`` in the exact model (``partfeeder simulate``)."""
    from partfeeder.simulation.push3d import simulate_jaw_plan

    part = part_from_design3d(data)
    try:
        actions = [matrix_from_quaternion(q) for q in data["actions"]]
        final = matrix_from_quaternion(data["final_orientation"])
        spins = _spins_from(data)
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidDesign(f"jaw3d plan is missing or has a bad field: {exc}") from exc
    sim = simulate_jaw_plan(part, actions, final, n_random=n_random, seed=seed, spins=spins)
    return sim.report(SCHEMA, MODEL)


def _spins_from(data: dict[str, Any]) -> tuple[float, ...]:
    up = str(data.get("oriented_up_to", "part symmetry"))
    if up == "part symmetry":
        return (0.0,)
    q = int(round(2 * math.pi / float(data["period"])))
    return tuple(2 * math.pi * k / q for k in range(q))


def part_from_design3d(data: dict[str, Any]) -> Polyhedron:
    """The polyhedron stored in a design object."""
    pd = data.get("part")
    if not isinstance(pd, dict) or "vertices" not in pd:
        raise InvalidDesign("design has no 'part' object with 'vertices'")
    return Polyhedron.from_mesh(
        pd["vertices"],
        pd.get("faces"),
        name=str(pd.get("name", "part")),
        units=str(pd.get("units", "mm")),
        center_of_mass=pd.get("center_of_mass"),
    )
