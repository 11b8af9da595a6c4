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
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.errors import InvalidDesign, NoDesignExists
from partfeeder.geometry.polyhedron import (
    Polyhedron,
    matrix_from_quaternion,
    quaternion_from_matrix,
)
from partfeeder.mechanics.push3d import JawModel, rot_z
from partfeeder.planning.polyhedral import (
    Images,
    best_collision,
    boundary_distance,
    class_representatives,
    collide_primary_actions,
    collision_pairs,
    greedy_search,
    min_rotation_to_z,
    n_classes,
    orient_search,
    pose_classes,
    roll_class_goal,
    roll_image,
    spread_directions,
)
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


def planar_candidates(model: Any, tol: Tolerance) -> dict[int, list[float]]:
    """The candidate angles of a secondary-plane push on each stable face,
    per face of ``model``: the candidates of
    :func:`partfeeder.planning.candidate_actions` for the planar jaw on the
    face's projection (spec 5.1.2, 5.3); the moves of both the jaw's and the
    plates' searches."""
    from partfeeder.feeders.jaw import jaw_system
    from partfeeder.planning import candidate_actions

    out: dict[int, list[float]] = {}
    for f in model.faces:
        sysf = jaw_system(model.projections[f], tol)
        out[f] = [a for a, _ in candidate_actions(sysf, sysf.transitions[0], tol)]
    return out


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


def _safe_roll(
    model: JawModel, states: tuple[int, ...], a: float, lo: float, hi: float, tol: Tolerance
) -> float:
    """A reorientation in ``(lo, hi)`` (default ``a``) as far as possible from
    every state's step boundaries, among 33 evenly spaced candidates."""
    best_a, best_d = a, boundary_distance(model, states, a)
    lo2, hi2 = lo + tol.margin, hi - tol.margin
    if hi2 > lo2:
        for x in np.linspace(lo2, hi2, 33):
            d = boundary_distance(model, states, float(x))
            if d > best_d + tol.angle:
                best_a, best_d = float(x), d
    return best_a


class _JawSpace:
    """The jaw's actions for the drivers of :mod:`partfeeder.planning.polyhedral`
    (any roll, any primary action); accumulates actions and the possible
    states."""

    def __init__(self, model: JawModel, tol: Tolerance, classes: NDArray[np.int64],
                 max_length: int | None = None, n_directions: int = 24) -> None:
        self.model = model
        self.tol = tol
        self.classes = classes
        self.images = Images(model)
        self.current: tuple[int, ...] = tuple(range(len(model.states)))
        self.actions: list[Action3D] = [
            Action3D("first", np.eye(3), None, None, self.current, math.inf)
        ]
        self.seqs = {f: collide_rolls_sequence(model, f, tol) for f in model.faces}
        self.limit = max_length if max_length is not None else 10 * len(model.states) + 10
        self.n_directions = n_directions
        self.cands: dict[int, list[float]] = {}

    # -------------------------------------------------------- building
    def roll(self, a: float, face: int | None, interval: tuple[float, float] | None = None) -> None:
        if interval is not None:
            a = _safe_roll(self.model, self.current, a, interval[0], interval[1], self.tol)
        margin = boundary_distance(self.model, self.current, a)
        self.current = roll_image(self.model, self.current, a)
        self.actions.append(Action3D("roll", rot_z(-a), float(a), face, self.current, margin))

    def primary(self, Q: NDArray[np.float64], img: tuple[int, ...], face: int | None) -> None:
        margin = self.images.margin(self.current, Q)
        self.current = img
        self.actions.append(Action3D("primary", Q, None, face, img, margin))

    def rolls(self, f: int) -> None:
        for a, iv in self.seqs[f]:
            self.roll(a, f, iv)

    # ------------------------------------------------- the search space
    def planar_moves(self) -> Iterator[tuple[tuple[int, ...], float, Any]]:
        if not self.cands:
            self.cands = planar_candidates(self.model, self.tol)
        cur = self.current
        for f in sorted({self.model.states[s].face for s in cur}):
            for a in self.cands[f]:
                yield roll_image(self.model, cur, a), boundary_distance(self.model, cur, a), a

    def primary_moves(self) -> list[Iterator[tuple[Any, tuple[int, ...]]]]:
        rep = class_representatives(self.classes, self.current)
        prim = [
            Q
            for i, p in enumerate(rep[:6])
            for q in rep[i + 1 : 6]
            for Q in collide_primary_actions(self.model, p, q)
        ] + [min_rotation_to_z(d) for d in spread_directions(self.n_directions)]

        def moves() -> Iterator[tuple[Any, tuple[int, ...]]]:
            for Q in prim:
                img = self.images.primary(self.current, Q)
                if img is not None:
                    yield Q, img

        return [moves()]

    def commit(self, kind: str, move: Any, image: tuple[int, ...]) -> None:
        if kind == "planar":
            self.roll(float(move), None)
        else:
            self.primary(move, image, self.model.states[image[0]].face)

    def facet_rolls(self, f: int) -> bool:
        if not self.seqs[f]:
            return False
        self.rolls(f)
        return True

    def orient_step(self) -> bool:
        def after(f: int, img: tuple[int, ...]) -> tuple[int, ...]:
            for a, _ in self.seqs[f]:
                img = roll_image(self.model, img, a)
            return img

        def actions(s1: int, s2: int) -> Iterator[tuple[NDArray[np.float64], Any]]:
            for Q in collide_primary_actions(self.model, s1, s2):
                yield Q, None

        hit = best_collision(self.model, self.classes, self.current, self.images, actions, after)
        if hit is None:
            return False
        self.primary(hit.rotation, hit.image, hit.face)
        self.rolls(hit.face)
        return True

    def at_limit(self) -> bool:
        return len(self.actions) >= self.limit

    def limit_error(self, greedy: bool) -> Exception:
        if greedy:
            return NoDesignExists(f"search found no jaw plan within {self.limit} actions")
        return NoDesignExists(
            f"no jaw plan found for {self.model.part.name!r} (iteration bound reached)")

    def no_design(self, greedy: bool) -> Exception:
        if greedy:
            return NoDesignExists(f"search found no jaw plan for {self.model.part.name!r}")
        return NoDesignExists(
            f"no jaw plan found for {self.model.part.name!r}: "
            f"{n_classes(self.classes, self.current)} poses "
            "remain and no primary action collides them (symmetric projections: "
            + _symmetry_text(self.model)
            + ")"
        )


def _finish(space: _JawSpace, method: str) -> Plan3D:
    model, classes = space.model, space.classes
    if n_classes(classes, space.current) == 1:
        up_to = "pose"
    elif roll_class_goal(model, space.current):
        up_to = "projection-symmetry"
    else:  # pragma: no cover - callers check
        raise NoDesignExists("internal: plan does not end in one state")
    return Plan3D(model, tuple(space.actions), method, up_to, classes)


def orient_polyhedron(
    part_or_model: Polyhedron | JawModel, tol: Tolerance = DEFAULT_TOLERANCE
) -> Plan3D:
    """ORIENTPOLYHEDRON (spec 5.2, Theorem 5.4;
    :func:`partfeeder.planning.polyhedral.orient_search` over the jaw's
    actions).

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
    space = _JawSpace(model, tol, pose_classes(model))
    orient_search(space)
    return _finish(space, "orient-polyhedron")


def _symmetry_text(model: JawModel) -> str:
    sym = {f: q for f, q in model.symmetry.items() if q > 1}
    if not sym:
        return "none"
    return ", ".join(f"facet {f}: {q}-fold" for f, q in sorted(sym.items()))


def search_plan(
    part_or_model: Polyhedron | JawModel,
    tol: Tolerance = DEFAULT_TOLERANCE,
    max_length: int | None = None,
    n_directions: int = 24,
) -> Plan3D:
    """A greedy search for a short plan (module docstring;
    :func:`partfeeder.planning.polyhedral.greedy_search` over the jaw's
    actions).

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
    model = part_or_model if isinstance(part_or_model, JawModel) else JawModel(part_or_model, tol)
    space = _JawSpace(model, tol, pose_classes(model), max_length, n_directions)
    greedy_search(space)
    return _finish(space, "search")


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
