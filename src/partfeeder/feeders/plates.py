"""Plates with fences: the three-dimensional feeder of spec 5.4.

The part cascades down a sequence of tilted plates; fences across each
plate brush it as it slides.  Each plate plays the generic jaw's primary
plane and each fence its secondary plane (spec 5.4), so a design is a jaw
plan whose actions obey the feeder's gravity constraints, and it is
verified by the jaw's exact simulation.

World frame and plate frames (docs/plates.md)
---------------------------------------------
World: ``z`` up, gravity along ``-z``.  Plate ``i`` has slope ``s_i`` (angle
from the horizontal) and heading ``h_i`` (azimuth of its downhill
horizontal direction ``g_i = (cos h_i, sin h_i, 0)``).  Its frame has
``z_P = sin(s) g + cos(s) e_z`` (the upward surface normal), ``y_P = -cos(s) g
+ sin(s) e_z`` (uphill, the belt's upstream) and ``x_P = y_P x z_P``; on the
plate, fences follow the conveyor conventions of docs/formats.md in
``(x_P, y_P)``: left fences on the ``x = 0`` rail with angles in
``(-pi/2, 0)``, right fences on ``x = width`` with angles in ``(0, pi/2)``.

The model (spec 5.4, the jaw of spec 5.1 with these rules):

* a fence with angle ``theta`` pushes along its normal, at angle ``beta =
  theta + pi/2`` from ``x_P``: in that fence's *jaw frame* (``x`` the fence
  normal, ``z`` the plate normal) the part is pushed by the secondary plane;
* a fence's curved tip leaves the stable edge parallel to the fall line
  (``beta = 0`` after a left fence, ``pi`` after a right one), so the next
  fence's reorientation is docs/formats.md's ``theta + pi/2`` or ``theta - pi/2``
  (:func:`partfeeder.feeders.fences.reorientation`);
* the plate's curved tip turns the resting facet vertical, a rotation by
  ``pi/2 - s_i`` about ``x_P``, keeping the roll; the part then falls onto
  the next plate, which touches it from below and the part aligns with it by
  the jaw's steepest descent (no tumbling while fences brush it).

So moving to the next plate is the jaw action ``Q = Rz(-beta_1) F_{i+1}^T
F_i Rx(pi/2 - s_i) Rz(beta_exit)`` (``F`` the plate frames, ``beta_1`` the next
plate's first fence), whose new contact direction ``Q^T e_z`` must make an
angle in ``(min_slope, max_slope)`` with world up; in the last fence's jaw
frame world up is ``+y`` after a left fence and ``-y`` after a right one:
the reachable hemisphere of spec Fig. 5.10.  COLLIDEPRIMARYACTION gives two
antipodal contact directions and one of them is in that hemisphere (spec
5.4); we take it when its slope is admissible, else another pair of states,
else one more fence first.  Per facet the fence sequence that collides the
rolls is the conveyor-fence transfer system of the facet's projection
(:func:`partfeeder.feeders.fences.fence_system`) planned by the generic
planner.  Following spec 5.5, only actions after which every possible state
rests on a *stable* facet are used, and primary actions are preferred when
small perturbations (up to 2 degrees) of the plate change no outcome.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.angles import HALF_PI
from partfeeder.errors import InvalidDesign, InvalidInput, NoDesignExists
from partfeeder.feeders.jaw3d import FinalPose3D, planar_candidates, stable_faces_json
from partfeeder.geometry.polyhedron import (
    Polyhedron,
    matrix_from_quaternion,
    quaternion_from_matrix,
)
from partfeeder.geometry.transforms import plate_frame
from partfeeder.mechanics.push3d import JawModel, rot_z
from partfeeder.planning.polyhedral import (
    Images,
    best_collision,
    boundary_distance,
    class_representatives,
    collide_primary_actions,
    done,
    greedy_search,
    n_classes,
    orient_search,
    pose_classes,
    roll_image,
)
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "MODEL",
    "SCHEMA",
    "PlateLimits",
    "facet_fence_plans",
    "FenceSpec",
    "PlateSpec",
    "PlateDesign",
    "plate_frame",
    "tip_transform",
    "transition_action",
    "actions_from_plates",
    "design_plates",
    "design_plates_measured",
    "HandoverModel",
    "choose_measured",
    "plate_length",
    "verify_design",
    "plate_design_json",
    "resimulate",
]

MODEL = (
    "cascade of tilted plates with fences, quasi-static and frictionless (spec 5.4): the part "
    "aligns with each plate by steepest descent (the jaw's primary plane), fences push it as the "
    "secondary plane, curved fence tips leave the stable edge along the fall line, curved plate "
    "tips turn the resting facet vertical keeping the roll, the next plate touches from below"
)
SCHEMA = "partfeeder/plate-design@1"
#: with friction ``mu`` every fence satisfies ``FRICTION_SAFETY * mu <
#: tan(slope) sin|fence angle|``: the part slides along it with at least a
#: third of the pull left over friction
FRICTION_SAFETY = 1.5


def _rx(a: float) -> NDArray[np.float64]:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


@dataclass(frozen=True)
class PlateLimits:
    """Physical limits of a design (radians).

    Attributes
    ----------
    min_slope, max_slope : float
        Admissible plate slopes (open interval), from the horizontal.
    min_fence, max_fence : float
        Admissible ``|fence angle|`` (open interval), as for conveyor fences.
    friction : float
        The part-plate Coulomb friction coefficient the design must work
        with (0: the frictionless model only).  It raises the smallest fence
        angle (:attr:`fence_floor`) so that the part slides along every
        fence (docs/plates.md, "Friction").

    Examples
    --------
    >>> lim = PlateLimits(min_slope=math.radians(30), friction=0.1)
    >>> round(math.degrees(lim.fence_floor), 2)  # asin(1.5 * 0.1 / tan 30°)
    15.06
    >>> PlateLimits(friction=0.5)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidInput: with friction 0.5 no fence angle below 85° ...
    """

    min_slope: float = math.radians(15.0)
    max_slope: float = math.radians(75.0)
    min_fence: float = math.radians(5.0)
    max_fence: float = math.radians(85.0)
    friction: float = 0.0

    def __post_init__(self) -> None:
        if not 0 < self.min_slope < self.max_slope < HALF_PI:
            raise InvalidInput("plate slopes need 0 < --min-slope < --max-slope < 90°")
        if not 0 <= self.min_fence < self.max_fence <= HALF_PI:
            raise InvalidInput("fence angles need 0 <= --min-angle < --max-angle <= 90°")
        if not (math.isfinite(self.friction) and self.friction >= 0):
            raise InvalidInput(f"friction must be a number >= 0, not {self.friction}")
        if not self.fence_floor < self.max_fence:
            raise InvalidInput(
                f"with friction {self.friction:g} no fence angle below "
                f"{math.degrees(self.max_fence):.0f}° lets the part slide along a fence on a "
                f"{math.degrees(self.min_slope):.0f}° plate (mu * {FRICTION_SAFETY:g} < "
                "tan(slope) sin|fence angle|): raise --min-slope"
            )

    @property
    def fence_floor(self) -> float:
        """Smallest admissible ``|fence angle|``: ``min_fence``, raised so that
        ``FRICTION_SAFETY * friction < tan(s) sin|angle|`` on every admissible
        slope ``s`` (the part slides along the fence against the plate's
        Coulomb friction; spec 5.4 is frictionless)."""
        if self.friction <= 0:
            return self.min_fence
        x = FRICTION_SAFETY * self.friction / math.tan(self.min_slope)
        return max(self.min_fence, math.asin(x) if x < 1 else HALF_PI)

    def fence_model(self):  # type: ignore[no-untyped-def]
        from partfeeder.feeders.fences import FenceModel

        return FenceModel(min_angle=self.fence_floor, max_angle=self.max_fence)


@dataclass(frozen=True)
class FenceSpec:
    """One fence on a plate (docs/formats.md fence angle, side)."""

    side: str
    angle: float
    reorientation: float | None
    possible: tuple[int, ...]
    margin: float
    #: the states MuJoCo's runs of the design's drops leave the part in after
    #: this (a plate's last) fence, most frequent first (``None``: not
    #: measured, or measured into ``possible``)
    measured: tuple[int, ...] | None = None


@dataclass(frozen=True)
class PlateSpec:
    """One plate: slope, heading, its fences, and the states after landing."""

    slope: float
    heading: float
    fences: tuple[FenceSpec, ...]
    landing_margin: float | None
    #: longest measured travel down this plate while the part settles after
    #: landing (part units; 0 when not measured)
    travel: float = 0.0

    @property
    def frame(self) -> NDArray[np.float64]:
        return plate_frame(self.slope, self.heading)


@dataclass(frozen=True)
class PlateDesign(FinalPose3D):
    """A plate-and-fence design that orients a polyhedral part.

    ``final_rotation`` is the orientation in the last fence's jaw frame
    (x: fence normal, z: plate normal)."""

    model: JawModel
    plates: tuple[PlateSpec, ...]
    up_to: str
    limits: PlateLimits
    classes: NDArray[np.int64] = field(repr=False)
    method: str = "orient-polyhedron"
    #: plate friction the hand-overs were measured with (``None``: the
    #: idealised hand-over of spec 5.4)
    mu_plate: float | None = None
    handover_runs: int = 0
    #: a population design: the part's measured main pose after the last
    #: fence (jaw frame), the prediction the drops are judged by (``None``:
    #: the final state's pose)
    final_pose: NDArray[np.float64] | None = field(default=None, repr=False)
    #: how the search ended (a population design), for ``physics.notes``
    notes: tuple[str, ...] = ()
    #: a population design: the share of its drops in the predicted pose
    own_rate: float | None = None

    @property
    def final_state(self) -> int:  # type: ignore[override]
        last = self.plates[-1].fences[-1]
        return (last.measured or last.possible)[0]

    @property
    def final_rotation(self) -> NDArray[np.float64]:
        """Orientation of the part in the last fence's jaw frame: the
        measured main pose of a population design, else the final state's."""
        if self.final_pose is not None:
            return np.asarray(self.final_pose, dtype=np.float64)
        return self.model.rotation(self.final_state)

    @property
    def n_fences(self) -> int:
        return sum(len(p.fences) for p in self.plates)


# ------------------------------------------------------------- kinematics
def _beta(side: str, angle: float) -> float:
    """Direction of a fence's push (its normal) from ``x_P``."""
    del side
    return angle + HALF_PI


def _beta_exit(side: str) -> float:
    return 0.0 if side == "left" else math.pi


def tip_transform(slope: float, heading: float, last_side: str) -> NDArray[np.float64]:
    """Maps the last fence's jaw coordinates to world coordinates at the
    moment the part leaves the plate's curved tip (module docstring)."""
    return plate_frame(slope, heading) @ _rx(HALF_PI - slope) @ rot_z(_beta_exit(last_side))


def transition_action(prev: PlateSpec, nxt: PlateSpec) -> NDArray[np.float64]:
    """The jaw action of moving from plate ``prev`` to plate ``nxt`` and
    meeting ``nxt``'s first fence."""
    T = tip_transform(prev.slope, prev.heading, prev.fences[-1].side)
    f1 = nxt.fences[0]
    return rot_z(-_beta(f1.side, f1.angle)) @ plate_frame(nxt.slope, nxt.heading).T @ T


def actions_from_plates(
    plates: list[PlateSpec] | tuple[PlateSpec, ...],
) -> list[NDArray[np.float64]]:
    """The equivalent jaw plan of a design, from its physical parameters only
    (slopes, headings, fence sides and angles): one action per fence."""
    from partfeeder.feeders.fences import reorientation

    acts: list[NDArray[np.float64]] = []
    for i, p in enumerate(plates):
        for k, fe in enumerate(p.fences):
            if i == 0 and k == 0:
                acts.append(np.eye(3))
            elif k == 0:
                acts.append(transition_action(plates[i - 1], p))
            else:
                a = reorientation(p.fences[k - 1].side, fe.angle)
                acts.append(rot_z(-a))
    return acts


# ---------------------------------------------------------------- planner
class _PlateBuilder:
    def __init__(self, model: JawModel, limits: PlateLimits, tol: Tolerance) -> None:
        from partfeeder.feeders.fences import FenceModel

        self.model = model
        self.limits = limits
        self.tol = tol
        self.fm: FenceModel = limits.fence_model()
        self.images = Images(model)
        self._frame_key: Any = None
        self._frame_tip = np.eye(3)
        self.current: tuple[int, ...] = tuple(range(len(model.states)))
        side = "left"
        first = FenceSpec(side, self.fm.first_angle(side), None, self.current, math.inf)
        slope0 = 0.5 * (limits.min_slope + limits.max_slope)
        self.plates: list[dict[str, Any]] = [
            {"slope": slope0, "heading": 0.0, "fences": [first], "landing_margin": None}
        ]

    @property
    def last_side(self) -> str:
        return str(self.plates[-1]["fences"][-1].side)

    def transition_interval(self, side: str) -> tuple[float, float]:
        tr = next(
            t for t in self.fm.transitions() if t.source == self.last_side and t.target == side
        )
        return float(tr.lo), float(tr.hi)

    def fence(self, side: str, a: float, interval: tuple[float, float] | None = None) -> None:
        from partfeeder.feeders.fences import fence_angle

        lo, hi = self.transition_interval(side)
        if interval is not None:
            lo, hi = max(lo, interval[0]), min(hi, interval[1])
        a = self._safe(a, lo, hi)
        angle = fence_angle(self.last_side, a)
        margin = boundary_distance(self.model, self.current, a)
        self.current = roll_image(self.model, self.current, a)
        self.plates[-1]["fences"].append(
            FenceSpec(side, float(angle), float(a), self.current, margin)
        )

    def _safe(self, a: float, lo: float, hi: float) -> float:
        lo2, hi2 = lo + self.tol.margin, hi - self.tol.margin
        if not lo2 < hi2:
            return a
        best_a = min(max(a, lo2), hi2)
        best_d = boundary_distance(self.model, self.current, best_a)
        for x in np.linspace(lo2, hi2, 33):
            d = boundary_distance(self.model, self.current, float(x))
            if d > best_d + self.tol.angle:
                best_a, best_d = float(x), d
        return best_a

    def sequence(self, plan: Any) -> None:
        """Append a fence plan (from the generic planner) for one facet."""
        steps = plan.steps
        if len(steps) == 1:
            return
        if steps[0].mode != self.last_side:
            lo, hi = self.transition_interval(steps[0].mode)
            self.fence(steps[0].mode, 0.5 * (lo + hi))
        for st in steps[1:]:
            self.fence(st.mode, float(st.reorientation), tuple(st.interval))

    def tip(self) -> NDArray[np.float64]:
        p = self.plates[-1]
        return tip_transform(p["slope"], p["heading"], self.last_side)

    def plate_for(self, w: NDArray[np.float64]) -> tuple[float, float] | None:
        """Slope and heading of a plate whose upward normal is the contact
        direction ``w`` (last fence's jaw frame), if admissible."""
        n = self.tip() @ w
        if n[2] <= 0:
            return None
        s = math.acos(min(1.0, float(n[2])))
        if not self.limits.min_slope < s < self.limits.max_slope:
            return None
        return s, math.atan2(float(n[1]), float(n[0]))

    def new_plate_action(
        self, slope: float, heading: float, side: str, angle: float
    ) -> NDArray[np.float64]:
        key = (len(self.plates), self.last_side, self.plates[-1]["slope"],
               self.plates[-1]["heading"], slope, heading)
        if self._frame_key != key:  # the same plate with another first fence: reuse
            self._frame_key = key
            self._frame_tip = plate_frame(slope, heading).T @ self.tip()
        return rot_z(-_beta(side, angle)) @ self._frame_tip

    def new_plate(
        self,
        slope: float,
        heading: float,
        side: str,
        angle: float,
        img: tuple[int, ...],
        margin: float,
    ) -> None:
        self.current = img
        fe = FenceSpec(side, float(angle), None, img, math.inf)
        self.plates.append(
            {"slope": slope, "heading": heading, "fences": [fe], "landing_margin": margin}
        )

    def specs(self) -> tuple[PlateSpec, ...]:
        return tuple(
            PlateSpec(p["slope"], p["heading"], tuple(p["fences"]), p["landing_margin"])
            for p in self.plates
        )


def _first_angles(fm: Any) -> list[tuple[str, float]]:
    out = []
    for t in (0.5, 0.25, 0.75):
        for side in ("left", "right"):
            lo, hi = fm.angle_range(side)
            out.append((side, lo + t * (hi - lo)))
    return out


def design_plates(
    part: Polyhedron,
    limits: PlateLimits | None = None,
    tol: Tolerance = DEFAULT_TOLERANCE,
    search: bool = True,
) -> PlateDesign:
    """A plate-and-fence design (spec 5.4, Theorem 5.10) for ``part``.

    ORIENTPOLYHEDRON under the feeder's constraints (module docstring):
    fence sequences per stable facet from the generic planner on the
    conveyor-fence transfer system of the facet's projection, and new plates
    from COLLIDEPRIMARYACTION in the reachable hemisphere.  With ``search``
    also a greedy design (the admissible fence or plate leaving the fewest
    poses at each step, ORIENTPOLYHEDRON steps when none reduces them); the
    one with fewer fences is returned.

    Raises
    ------
    NoDesignExists
        When no admissible plate collides the remaining states (for example
        symmetric projections, or slope limits too tight).

    Examples
    --------
    >>> from partfeeder.geometry.polyhedron import tetrahedron
    >>> d = design_plates(tetrahedron())
    >>> d.up_to, len(d.plates) >= 1
    ('pose', True)
    """
    limits = limits or PlateLimits()
    model = JawModel(part, tol)
    classes = pose_classes(model)
    fplans, _ = facet_fence_plans(model, limits.fence_model(), tol, candidates=False)
    best = _orient_plates(model, classes, fplans, limits, tol)
    if search and len(model.states) <= 400:
        try:
            other = _greedy_plates(model, classes, fplans, limits, tol, best.n_fences)
        except NoDesignExists:
            other = None
        if other is not None and (other.n_fences, other.up_to != "pose") < (
            best.n_fences,
            best.up_to != "pose",
        ):
            best = other
    return best


def _done(model: JawModel, classes: NDArray[np.int64], b: _PlateBuilder, strict: bool) -> bool:
    return done(model, classes, b.current, strict)


def _orient_step(
    model: JawModel, b: _PlateBuilder, classes: NDArray[np.int64], fplans: dict[int, Any]
) -> bool:
    """One ORIENTPOLYHEDRON step on plates: a colliding plate (after one more
    fence, or a sampled plate, if needed) and the landing facet's fences.
    Returns False when nothing is found."""
    hit = _collide_with_plate(model, b, classes, fplans)
    if hit is None:
        # one more fence (each side, a few reorientations) and try again
        for side in ("left", "right"):
            lo, hi = b.transition_interval(side)
            for t in (0.5, 0.2, 0.8):
                saved = (b.current, list(b.plates[-1]["fences"]))
                b.fence(side, lo + t * (hi - lo))
                hit = _collide_with_plate(model, b, classes, fplans)
                if hit is not None:
                    break
                b.current, b.plates[-1]["fences"] = saved
            if hit is not None:
                break
    if hit is None:
        hit = _sampled_plate(model, b, classes, fplans)
    if hit is None:
        return False
    slope, heading, side, angle, img, margin, f = hit
    b.new_plate(slope, heading, side, angle, img, margin)
    if not _done(model, classes, b, True) and fplans[f] is not None:
        b.sequence(fplans[f])
    return True


def _no_design(
    part: Polyhedron, b: _PlateBuilder, classes: NDArray[np.int64], limits: PlateLimits
) -> NoDesignExists:
    return NoDesignExists(
        f"no plate design found for {part.name!r}: {n_classes(classes, b.current)} poses "
        "remain and no admissible plate (slope in "
        f"({math.degrees(limits.min_slope):.0f}°, {math.degrees(limits.max_slope):.0f}°)) "
        "collides them"
    )


class _PlateSpace(_PlateBuilder):
    """The plates' actions for the drivers of
    :mod:`partfeeder.planning.polyhedral`: fences on the current plate
    (planar actions within the fence model's transition intervals) and new
    plates in the reachable hemisphere with admissible slopes (primary
    actions, spec 5.4)."""

    def __init__(self, model: JawModel, limits: PlateLimits, tol: Tolerance,
                 classes: NDArray[np.int64], fplans: dict[int, Any],
                 max_fences: int | None = None) -> None:
        super().__init__(model, limits, tol)
        self.classes = classes
        self.fplans = fplans
        self.max_fences = max_fences
        self.cands: dict[int, list[float]] = {}

    def planar_moves(self) -> Iterator[tuple[tuple[int, ...], float, Any]]:
        if not self.cands:
            self.cands = planar_candidates(self.model, self.tol)
        model, tol, cur = self.model, self.tol, self.current
        for f in sorted({model.states[s].face for s in cur}):
            T = 2 * math.pi / model.symmetry[f]
            for a in self.cands[f]:
                for side in ("left", "right"):
                    lo, hi = self.transition_interval(side)
                    x = a + math.ceil((lo + tol.margin - a) / T) * T
                    while x < hi - tol.margin:
                        yield roll_image(model, cur, x), boundary_distance(model, cur, x), (side, x)
                        x += T

    def primary_moves(self) -> list[Iterator[tuple[Any, tuple[int, ...]]]]:
        model, limits, cur = self.model, self.limits, self.current
        if len(cur) > 30:
            return []
        rep = class_representatives(self.classes, cur)[:6]
        plates = []
        for i, p in enumerate(rep):
            for q in rep[i + 1 :]:
                for Qj in collide_primary_actions(model, p, q):
                    sh = self.plate_for(Qj.T @ np.array([0.0, 0.0, 1.0]))
                    if sh is not None:
                        plates.append(sh)
        grid = [
            (float(sl), float(h))
            for sl in np.linspace(limits.min_slope, limits.max_slope, 6)[1:-1]
            for h in np.linspace(-math.pi, math.pi, 12, endpoint=False)
        ]

        def moves(group: list[tuple[float, float]]) -> Iterator[tuple[Any, tuple[int, ...]]]:
            for sl, h in group:
                for side, angle in _first_angles(self.fm)[:2]:
                    Q = self.new_plate_action(sl, h, side, angle)
                    img = self.images.primary(cur, Q)
                    if img is not None:
                        yield (sl, h, side, angle, Q), img

        # the spread grid only if no Lemma 5.3 plate reduces
        return [moves(plates), moves(grid)]

    def commit(self, kind: str, move: Any, image: tuple[int, ...]) -> None:
        if kind == "planar":
            side, x = move
            self.fence(side, x, (x - self.tol.angle, x + self.tol.angle))
        else:
            sl, h, side, angle, Q = move
            self.new_plate(sl, h, side, angle, image, self.images.margin(self.current, Q))

    def facet_rolls(self, f: int) -> bool:
        if self.fplans[f] is None:
            return False
        self.sequence(self.fplans[f])
        return True

    def orient_step(self) -> bool:
        return _orient_step(self.model, self, self.classes, self.fplans)

    def at_limit(self) -> bool:
        return self.max_fences is not None and self.n_fences() >= self.max_fences

    def n_fences(self) -> int:
        return sum(len(p["fences"]) for p in self.plates)

    def limit_error(self, greedy: bool) -> Exception:
        if greedy:
            return NoDesignExists("greedy plate design is not shorter")
        return NoDesignExists(
            f"no plate design found for {self.model.part.name!r} (iteration bound)")

    def no_design(self, greedy: bool) -> Exception:
        return _no_design(self.model.part, self, self.classes, self.limits)


def _orient_plates(
    model: JawModel,
    classes: NDArray[np.int64],
    fplans: dict[int, Any],
    limits: PlateLimits,
    tol: Tolerance,
) -> PlateDesign:
    b = _PlateSpace(model, limits, tol, classes, fplans)
    orient_search(b)
    up_to = "pose" if _done(model, classes, b, True) else "projection-symmetry"
    return PlateDesign(model, b.specs(), up_to, limits, classes, "orient-polyhedron")


def _greedy_plates(
    model: JawModel,
    classes: NDArray[np.int64],
    fplans: dict[int, Any],
    limits: PlateLimits,
    tol: Tolerance,
    max_fences: int,
) -> PlateDesign:
    b = _PlateSpace(model, limits, tol, classes, fplans, max_fences)
    greedy_search(b, symmetric_at_limit=False)
    up_to = "pose" if _done(model, classes, b, True) else "projection-symmetry"
    return PlateDesign(model, b.specs(), up_to, limits, classes, "search")


def _collide_with_plate(
    model: JawModel,
    b: _PlateBuilder,
    classes: NDArray[np.int64],
    fplans: dict[int, Any],
    max_pairs: int = 12,
) -> Any:
    """COLLIDEPRIMARYACTION with a new plate
    (:func:`partfeeder.planning.polyhedral.best_collision`): the admissible
    plate in the reachable hemisphere, with either first fence, that leaves
    the fewest poses after the landing facet's fences."""

    def actions(s1: int, s2: int) -> Iterator[tuple[NDArray[np.float64], Any]]:
        for Qj in collide_primary_actions(model, s1, s2):
            sh = b.plate_for(Qj.T @ np.array([0.0, 0.0, 1.0]))
            if sh is None:
                continue
            slope, heading = sh
            for side, angle in _first_angles(b.fm)[:2]:
                yield b.new_plate_action(slope, heading, side, angle), (slope, heading, side,
                                                                        angle)

    def after(f: int, img: tuple[int, ...]) -> tuple[int, ...]:
        for st in fplans[f].steps[1:] if fplans[f] is not None else ():
            img = roll_image(model, img, float(st.reorientation))
        return img

    hit = best_collision(model, classes, b.current, b.images, actions, after, max_pairs)
    if hit is None:
        return None
    slope, heading, side, angle = hit.extra
    return slope, heading, side, angle, hit.image, hit.margin, hit.face

def _bounded_image(images: Images, classes: NDArray[np.int64], states: tuple[int, ...],
                   Q: NDArray[np.float64], bound: int) -> tuple[int, ...] | None:
    """The image of ``states`` under the primary action ``Q`` if it holds
    fewer than ``bound`` pose classes, else ``None`` (also when a state
    stops at an unstable equilibrium); stops as soon as the bound is met."""
    out: set[int] = set()
    seen: set[int] = set()
    for s in states:
        t = images.apply(s, Q)
        if t is None:
            return None
        out.add(t)
        seen.add(int(classes[t]))
        if len(seen) >= bound:
            return None
    return tuple(sorted(out))


def _sampled_plate(
    model: JawModel, b: _PlateBuilder, classes: NDArray[np.int64], fplans: dict[int, Any]
) -> Any:
    """Fallback when no Lemma 5.3 plate is admissible: plates sampled over
    slopes and headings (and both first-fence sides).  The one leaving the
    fewest poses if that reduces them; otherwise the first plate after which a
    Lemma 5.3 plate becomes admissible (it is committed here and the
    colliding plate returned)."""
    lim = b.limits
    cur = b.current
    n0 = n_classes(classes, cur)
    # a coarse grid first; a finer one (few states left) only if it finds nothing
    grids = [(7, 16, 2)] + ([(13, 48, 6)] if len(cur) <= 8 else [])
    cands: list[Any] = []
    for gi, (ns, nh, nf) in enumerate(grids):
        grid = [
            (float(sl), float(h), side, angle)
            for sl in np.linspace(lim.min_slope, lim.max_slope, ns)[1:-1]
            for h in np.linspace(-math.pi, math.pi, nh, endpoint=False)
            for side, angle in _first_angles(b.fm)[:nf]
        ]
        # first pass: the first plate (in grid order) leaving the fewest poses,
        # if fewer than now.  A plate's image is abandoned as soon as it holds
        # as many poses as the best so far, and the pass stops at one pose
        # (none can do better): the same plate as evaluating every image
        best: Any = None
        best_n = n0
        for sl, h, side, angle in grid:
            Q = b.new_plate_action(sl, h, side, angle)
            img = _bounded_image(b.images, classes, cur, Q, best_n)
            if img is None:
                continue
            best_n = n_classes(classes, img)
            best = (sl, h, side, angle, img, Q)
            if best_n <= 1:
                break
        if best is not None:
            sl, h, side, angle, img, Q = best
            f = model.states[img[0]].face
            return sl, h, side, angle, img, b.images.margin(cur, Q), f
        if gi + 1 < len(grids):
            continue
        # nothing reduces: every plate's full image, for the plates below
        cands = []
        for sl, h, side, angle in grid:
            Q = b.new_plate_action(sl, h, side, angle)
            img = b.images.primary(cur, Q)
            if img is None:
                continue
            cands.append((n_classes(classes, img), sl, h, side, angle, img, Q))
        cands.sort(key=lambda x: x[0])
    if not cands:
        return None
    seen: set[tuple[int, ...]] = set()
    tried = 0
    for _n, sl, h, side, angle, img, Q in cands:
        if img in seen or tried >= 40:
            continue
        seen.add(img)
        tried += 1
        saved_cur = b.current
        saved_plates = [dict(p, fences=list(p["fences"])) for p in b.plates]
        b.new_plate(sl, h, side, angle, img, b.images.margin(cur, Q))
        hit = _collide_with_plate(model, b, classes, fplans)
        if hit is None:  # one more fence on the new plate, then collide
            for fside in ("left", "right"):
                lo, hi = b.transition_interval(fside)
                before = b.current
                b.fence(fside, 0.5 * (lo + hi))
                hit = _collide_with_plate(model, b, classes, fplans)
                if hit is not None:
                    break
                b.current = before
                b.plates[-1]["fences"].pop()
        if hit is not None:
            return hit
        b.current, b.plates = saved_cur, saved_plates
    return None


# ------------------------------------------------------------ verification
def verify_design(design: PlateDesign, n_random: int = 1000, seed: int = 0):  # type: ignore[no-untyped-def]
    """Simulate the design from its physical parameters (slopes, headings,
    fence sides and angles, via :func:`actions_from_plates`) in the exact
    jaw simulation, from ``n_random`` uniform random orientations plus every
    stable state."""
    from partfeeder.simulation.push3d import simulate_jaw_plan

    m = design.model
    acts = actions_from_plates(design.plates)
    extra = [m.rotation(s) for s in range(len(m.states))]
    return simulate_jaw_plan(
        m.part,
        acts,
        design.final_rotation,
        n_random=n_random,
        seed=seed,
        extra=extra,
        spins=design.spins,
        tol=m.tol,
    )


# ---------------------------------------------------------------- layout
#: lateral width of the landing zone on each plate after the first, in part
#: diameters: the part leaves the previous tip within about one diameter of
#: the predicted point (measured in MuJoCo, docs/plates.md)
LANDING_WIDTH = 2.0
#: push along each fence's normal after the latest first contact, in part
#: radii (the conveyor layout's ``settle_push``; 2.5 before the plate-length
#: limit: the MuJoCo plate runs measure what the fences do with less)
SETTLE_PUSH = 2.5
#: straight face left after the settling push, in part diameters (the
#: conveyor layout's ``face_reserve``; its compact value)
FACE_RESERVE = 1.0
#: angle (radians) from the fall line at which each fence's tractrix tip hands
#: over to its closing arc (the conveyor layout's ``tip_end``, 0.02 there): the
#: tractrix's length grows like ``ln(1/tip_end)``, and with 0.02 a plate's two
#: tips took 8-10 of its 20 diameters
PLATE_TIP_END = 0.1
#: plate length kept upstream of the landing point, in part diameters
APRON = 1.5
#: radius of each plate's curved tip, in part diameters: a part sliding at
#: speed ``v`` leaves the arc where ``cos(phi) = v**2 / (g R)``, before its
#: facet is vertical (docs/plates.md, "Hand-over").  On the measured designs'
#: plates of 20-40° the part slides at 0.03-0.2 m/s, so a 2.5 D tip releases
#: it within a few degrees of vertical while adding only ``R cos(slope)`` of
#: height (6 D tips made a third of the cascade's height)
TIP_RADIUS = 2.5


def _layout_part(model: JawModel, states: tuple[int, ...]) -> Any:
    """The planar part the fence layout of one plate is sized for: the
    projection of the resting facet when every possible state on the plate
    rests on one facet, else a 24-gon of the part's 3D radius (it covers
    every projection)."""
    from partfeeder.geometry.part import Part

    faces = {model.states[s].face for s in states}
    if len(faces) == 1:
        return model.projections[faces.pop()]
    part = model.part
    rho = float(
        np.max(np.linalg.norm(np.asarray(part.hull_vertices) - part.center_of_mass, axis=1))
    )
    t = np.linspace(0.0, 2 * math.pi, 24, endpoint=False)
    return Part.from_vertices(np.c_[rho * np.cos(t), rho * np.sin(t)], name=f"{part.name} disc")


def _exit_offsets(model: JawModel, states: tuple[int, ...]) -> tuple[float, float]:
    """Mean distance of the centre of mass from the last fence's face and
    from the plate, over the possible states after the last fence (jaw
    frame: the fence pushes along ``+x``, the plate along ``+z``)."""
    hv = np.asarray(model.part.hull_vertices) - model.part.center_of_mass
    r, h = [], []
    for s in states:
        w = hv @ model.rotation(s).T
        r.append(-float(w[:, 0].min()))
        h.append(-float(w[:, 2].min()))
    return float(np.mean(r)), float(np.mean(h))


def _plate_fence_layout(model: JawModel, fences: Any, travel: float,
                        D: float) -> tuple[Any, float, float]:
    """One plate's conveyor layout of ``fences`` (the parts resting on the
    facets of the first fence's possible states), its landing point's ``y``
    (the part settles within ``travel`` of it, measured, before the first
    fence) and the plate's length (``APRON`` diameters above the landing
    point), in part units."""
    from partfeeder.feeders.fences.layout import layout_fences

    states = fences[0].possible or tuple(range(len(model.states)))
    lay = layout_fences(
        _layout_part(model, states),
        [(fe.side, fe.angle) for fe in fences],
        entry_width=LANDING_WIDTH * D,
        settle_push=SETTLE_PUSH,
        face_reserve=FACE_RESERVE,
        tip_end=PLATE_TIP_END,
    )
    y_land = lay.entry_y + max(0.5 * D, travel + SETTLE_MARGIN * D)
    return lay, y_land, y_land + APRON * D


def plate_length(model: JawModel, fences: Any, travel: float = 0.0) -> float:
    """The length of a plate carrying ``fences`` as :func:`_layout` lays it
    out, in part diameters (``travel``: the measured settling travel, part
    units)."""
    hv = np.asarray(model.part.hull_vertices)
    D = float(np.max(np.linalg.norm(hv[:, None, :] - hv[None, :, :], axis=2)))
    return _plate_fence_layout(model, fences, travel, D)[2] / D


def _layout(design: PlateDesign) -> list[dict[str, Any]]:
    """A concrete placement of plates and fences in the world frame
    (docs/plates.md, "Layout").

    Only slopes, headings, fence sides and angles enter the model; positions
    and lengths are placed so that a part can follow the model: each plate's
    fences by :func:`partfeeder.feeders.fences.layout_fences` (every part
    leaving one tip meets the next fence, settles on it and fits past each
    tip), sized for the facet's projection; each plate after the first is
    placed so that the part, leaving the previous plate's curved tip at the
    last fence's exit point, falls vertically into the middle of its landing
    zone (``LANDING_WIDTH`` diameters wide beside the first fence's rail,
    ``APRON`` diameters of plate upstream), and every plate lies wholly below
    the previous plate's lowest point (no plate can catch the falling part
    early).
    """
    from partfeeder.physics.plates import HandoverGeometry, exit_point

    model = design.model
    part = model.part
    hv = np.asarray(part.hull_vertices)
    D = float(np.max(np.linalg.norm(hv[:, None, :] - hv[None, :, :], axis=2)))
    rho = float(np.max(np.linalg.norm(hv - part.center_of_mass, axis=1)))
    geo = HandoverGeometry(D, rho, TIP_RADIUS * D, APRON * D)
    out: list[dict[str, Any]] = []
    exit_com = np.zeros(3)
    for i, p in enumerate(design.plates):
        F = p.frame
        states = p.fences[0].possible or tuple(range(len(model.states)))
        lay, y_land, L = _plate_fence_layout(model, p.fences, p.travel, D)
        W = lay.belt_width
        first = lay.fences[0]
        x_land = 0.5 * lay.entry_width if first.side == "left" else W - 0.5 * lay.entry_width
        R = TIP_RADIUS * D
        if i == 0:
            origin = np.zeros(3)
        else:
            # the landing point lies vertically below the previous exit, low
            # enough that this plate's top edge and rails stay below the part
            land = exit_com - np.array([0.0, 0.0, geo.drop(p.slope)])
            origin = land - x_land * F[:, 0] - y_land * F[:, 1]
        fences = []
        for fe, pf in zip(p.fences, lay.fences, strict=True):
            d = pf.to_dict()
            d.update(
                {
                    "reorientation": fe.reorientation,
                    "margin": None if fe.reorientation is None else fe.margin,
                    "points": np.asarray(pf.points).tolist(),
                }
            )
            fences.append(d)
        # where the part leaves this plate: the last tip's exit, then down the
        # fall line and over the curved plate tip, its facet vertical
        last = p.fences[-1]
        r, _h = _exit_offsets(model, last.possible or states)
        xe = lay.fences[-1].exit_point[0] + (r if last.side == "left" else -r)
        # as in the measured hand-over scenes: the tip's end below the exit
        exit_com = exit_point(F, origin, p.slope, p.heading, xe, R, 0.0)
        out.append(
            {
                "index": i,
                "slope": p.slope,
                "heading": p.heading,
                "frame": quaternion_from_matrix(F),
                "frame_matrix": F.tolist(),
                "origin": origin.tolist(),
                "width": W,
                "length": L,
                "tip_radius": R,
                "landing_point": [x_land, y_land],
                "landing_width": lay.entry_width,
                "exit_point": [xe, 0.0],
                "landing_margin": p.landing_margin,
                # vertical fall of the centre of mass from the previous exit
                "drop": 0.0 if i == 0 else geo.drop(p.slope),
                # the plate's own height: its rise over its length and its tip
                "rise": L * math.sin(p.slope) + R * math.cos(p.slope),
                # a population design: the states its drops leave this plate
                # in, most frequent pose first (None: not measured so)
                "measured_states": None if last.measured is None else list(last.measured),
                "fences": fences,
            }
        )
    return out


# ---------------------------------------------------------------- reporting
#: the plates' layout objects (``plates`` of the JSON), for renderers
plate_layout = _layout


def plate_design_json(
    design: PlateDesign, verified: bool, n_checked: int, mesh_file: str | None = None
) -> dict[str, Any]:
    """The ``partfeeder/plate-design@1`` object (docs/plates.md).

    ``stable_orientations`` and ``period`` (planar common fields) hold the
    final facet's projection data; ``final_orientation`` is a quaternion
    ``(w, x, y, z)`` of the part in the last fence's jaw frame (``x`` the
    fence normal, ``z`` the plate normal), as for ``jaw3d``.
    """
    from partfeeder.io.design_json import common_fields

    m = design.model
    f = design.final_face
    q = m.symmetry[f]
    d = common_fields(SCHEMA, m.part, m.push[f].stable, 2 * math.pi / q, 0.0, verified, MODEL)  # type: ignore[arg-type]
    last = design.plates[-1]
    T = plate_frame(last.slope, last.heading) @ rot_z(_beta_exit(last.fences[-1].side))
    d["final_orientation"] = quaternion_from_matrix(design.final_rotation)
    d.update(
        {
            "world_frame": "z up, gravity -z; plate frame columns x_P (across, left rail at x=0), "
            "y_P (uphill = upstream), z_P (upward normal); quaternions (w, x, y, z)",
            "part_mesh": {
                "name": m.part.name,
                "units": m.part.units,
                "file": mesh_file,
                "frame": "the mesh file's own frame",
            },
            "stable_faces": stable_faces_json(m),
            "final_face": m.faces.index(f),
            "final_roll": m.states[design.final_state].sigma,
            "final_orientation_world": quaternion_from_matrix(T @ design.final_rotation),
            # how far the predicted pose is from the final state's (a
            # population design predicts the pose its drops measured)
            "final_pose_error": _pose_gap(design),
            "oriented_up_to": "part symmetry"
            if design.up_to == "pose"
            else f"{q}-fold symmetry of the final facet's projection",
            "symmetric_projections": [
                {"face": m.faces.index(g), "symmetry_order": qq}
                for g, qq in sorted(m.symmetry.items())
                if qq > 1
            ],
            "limits": {
                "min_slope": design.limits.min_slope,
                "max_slope": design.limits.max_slope,
                "min_fence_angle": design.limits.min_fence,
                "max_fence_angle": design.limits.max_fence,
                "friction": design.limits.friction,
                "fence_floor": design.limits.fence_floor,
            },
            "plates": _layout(design),
            "part_diameter": float(np.max(np.linalg.norm(
                np.asarray(m.part.hull_vertices)[:, None, :]
                - np.asarray(m.part.hull_vertices)[None, :, :], axis=2))),
            "actions": [quaternion_from_matrix(a) for a in actions_from_plates(design.plates)],
            "n_plates": len(design.plates),
            "method": design.method,
            "n_fences": design.n_fences,
            "verified_initial_orientations": n_checked,
        }
    )
    return d


def _pose_gap(design: PlateDesign) -> float:
    """Radians between the design's final rotation and its final state's
    pose, up to the part's symmetry (0 unless measured)."""
    if design.final_pose is None:
        return 0.0
    from partfeeder.physics.plates import pose_error

    m = design.model
    hull = np.asarray(m.part.hull_vertices) - np.asarray(m.part.center_of_mass)
    return float(pose_error(design.final_rotation, m.rotation(design.final_state), hull))


def _plates_from_json(data: dict[str, Any]) -> list[PlateSpec]:
    try:
        out = []
        for p in data["plates"]:
            fences = tuple(
                FenceSpec(str(fe["side"]), float(fe["angle"]), None, (), 0.0) for fe in p["fences"]
            )
            if not fences:
                raise ValueError("a plate without fences")
            for fe in fences:
                if fe.side not in ("left", "right"):
                    raise ValueError(f"fence side {fe.side!r}")
            out.append(PlateSpec(float(p["slope"]), float(p["heading"]), fences, None))
        return out
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidDesign(f"plate design is missing or has a bad field: {exc}") from exc


def resimulate(data: dict[str, Any], n_random: int = 1000, seed: int = 0) -> dict[str, Any]:
    """Re-run a saved plate design in the model it was made in: a spec 5.4
    design from its physical fields in the exact model (``n_random`` random
    orientations), a ``measured-handover`` design by MuJoCo drops through its
    laid-out cascade (:func:`resimulate_physics`)."""
    if data.get("method") == "measured-handover":
        return resimulate_physics(data, n_random, seed)
    from partfeeder.feeders.jaw3d import _spins_from, part_from_design3d
    from partfeeder.simulation.push3d import simulate_jaw_plan

    part = part_from_design3d(data)
    plates = _plates_from_json(data)
    try:
        final = matrix_from_quaternion(data["final_orientation"])
        spins = _spins_from(data)
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidDesign(f"plate design is missing or has a bad field: {exc}") from exc
    sim = simulate_jaw_plan(
        part, actions_from_plates(plates), final, n_random=n_random, seed=seed, spins=spins
    )
    return {
        "schema": "partfeeder/simulation@1",
        "design_schema": SCHEMA,
        "model": MODEL,
        "initial_orientations": sim.n,
        "final_faces": sim.final_faces.tolist(),
        "success_rate": sim.success_rate,
        "verified": sim.verified,
    }


#: largest number of MuJoCo drops ``partfeeder simulate`` runs for a
#: measured design (each drop runs the whole cascade)
MAX_RESIMULATION_DROPS = 100


def resimulate_physics(data: dict[str, Any], n_random: int = 1000,
                       seed: int = 0) -> dict[str, Any]:
    """Re-run a ``measured-handover`` plate design in MuJoCo, the model it was
    designed and checked in: ``min(n_random, the design's own drop count
    (30 if absent), MAX_RESIMULATION_DROPS)`` seeded drops from uniformly
    random orientations through the laid-out cascade, with the plate friction
    and speed of the design's ``physics`` record; verified when at least
    :data:`partfeeder.physics.plates.REQUIRED_RATE` end in the predicted pose.

    Raises
    ------
    InvalidDesign
        MuJoCo is not installed, or the design misses a field the drops need.
    """
    try:
        import mujoco  # noqa: F401
    except ImportError as exc:
        raise InvalidDesign("a measured-handover plate design is re-simulated in MuJoCo, "
                            "which is not installed (pip install mujoco)") from exc
    from partfeeder.physics.plates import REQUIRED_RATE, physics_check

    ph = data.get("physics") if isinstance(data.get("physics"), dict) else {}
    assert isinstance(ph, dict)
    try:
        own = int(ph.get("drops", 30))
        mu = float(ph.get("mu_plate", 0.1))
        speed = float(ph.get("terminal_speed", 0.3))
    except (TypeError, ValueError) as exc:
        raise InvalidDesign(f"plate design has a bad 'physics' field: {exc}") from exc
    drops = max(1, min(int(n_random), max(own, 1), MAX_RESIMULATION_DROPS))
    try:
        res = physics_check(data, drops, seed, mu_plate=mu, terminal_speed=speed)
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise InvalidDesign(f"plate design is missing or has a bad field: {exc}") from exc
    lo, hi = res["interval"]
    return {
        "schema": "partfeeder/simulation@1",
        "design_schema": SCHEMA,
        "model": f"{data.get('model') or MEASURED_MODEL}; re-simulated: {drops} seeded "
                 "MuJoCo drops "
                 f"(plate friction {mu:g}), success = predicted pose up to the part's symmetry",
        "initial_orientations": drops,
        "successes": res["successes"],
        "success_rate": res["rate"],
        "interval": [lo, hi],
        "required_rate": REQUIRED_RATE,
        "verified": bool(res["recommended"]),
        "physics": res,
    }


# ------------------------------------------------- measured hand-over design
#: plate slopes (degrees) and relative headings (degrees from the previous
#: plate's heading) tried for each hand-over of a physics-measured design
HANDOVER_SLOPES = (20.0, 25.0, 30.0, 40.0)
#: slope (degrees) of a measured design's first plate
FIRST_SLOPE = 25.0
#: candidate plates run in MuJoCo (hand-over and fences, every pose, every
#: perturbation) per hand-over, in the order of the screening (fewest poses,
#: then the lowest slope)
MAX_CONFIRMED = 6
#: a screened landing whose roll is within this angle of a step of the next
#: plate's first-fence push function ranks after those that are not
STEP_MARGIN = math.radians(2.0)
#: with few poses left more candidates are run: up to this many poses (each
#: under every perturbation) per hand-over
CONFIRM_POSES = 48
#: longest plate of a measured design, in part diameters, as laid out (a hard
#: limit of the fence choice: a fence that makes the plate longer is not
#: added, a candidate plate that is longer is not run)
MAX_PLATE_LENGTH = 20.5
#: most plates of a measured design
MAX_PLATES = 8
HANDOVER_HEADINGS = (0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0)
#: at most this many fences per plate (a plate with more gets long and wide:
#: every same-side fence in a row reaches further across)
MAX_FENCES_PER_PLATE = 3
#: largest ``|fence angle|`` of a measured design: a fence at angle ``a``
#: needs ``reach / cos(a)`` of face, so steeper ones make long plates
MAX_FENCE_MEASURED = math.radians(60.0)
_log = logging.getLogger(__name__)
#: the next plate's first fence is placed at least this many diameters below
#: the landing point, beyond the longest measured settling travel
SETTLE_MARGIN = 1.0
#: perturbed runs per pose and candidate plate when confirming a hand-over
#: (``partfeeder.physics.plates.HANDOVER_PERTURBATIONS``)
N_PERTURBATIONS = 3


@dataclass
class HandoverModel:
    """The hand-over from plate to plate as MuJoCo does it (docs/plates.md,
    "Measured hand-over"): for a state on the previous plate and a plate
    change (previous slope and last fence side, next slope, relative
    heading), the part's rotations once it rests on the next plate, one per
    perturbation (:data:`partfeeder.physics.plates.HANDOVER_PERTURBATIONS`),
    in the frame of a previous plate with heading 0.

    Measured lazily and cached (in memory and, with ``cache_file``, in a JSON
    file keyed by the part's hull, friction and speed)."""

    model: JawModel
    mu_plate: float
    terminal_speed: float = 0.3
    cache_file: Path | None = None
    landings: dict[str, list[float] | None] = field(default_factory=dict)
    travel: dict[str, float] = field(default_factory=dict)
    #: measured plate exits (:func:`_measure_segment`), keyed by the laid-out
    #: hand-over and plate and the starting poses
    segments: dict[str, dict[str, Any] | None] = field(default_factory=dict)
    runs: int = 0

    def __post_init__(self) -> None:
        import json

        part = self.model.part
        hv = np.asarray(part.hull_vertices)
        self.D = float(np.max(np.linalg.norm(hv[:, None, :] - hv[None, :, :], axis=2)))
        self.rho = float(np.max(np.linalg.norm(hv - part.center_of_mass, axis=1)))
        if self.cache_file is not None and self.cache_file.exists():
            try:
                data = json.loads(self.cache_file.read_text())
                if data.get("key") == self.key:
                    self.landings.update(data["landings"])
                    self.travel.update(data["travel"])
                    self.segments.update(data.get("segments", {}))
            except (ValueError, KeyError, TypeError):
                pass

    @property
    def key(self) -> str:
        import hashlib

        p = self.model.part
        h = hashlib.sha256()
        h.update(np.round(np.asarray(p.hull_vertices, dtype=np.float64), 9).tobytes())
        h.update(np.round(np.asarray(p.center_of_mass, dtype=np.float64), 9).tobytes())
        h.update(f"{p.units} {self.mu_plate:.6g} {self.terminal_speed:.6g} "
                 f"tip {TIP_RADIUS:.6g} apron {APRON:.6g} v3".encode())
        return h.hexdigest()[:20]

    def geometry(self) -> Any:
        from partfeeder.physics.plates import HandoverGeometry

        return HandoverGeometry(self.D, self.rho, TIP_RADIUS * self.D, APRON * self.D)

    def save(self) -> None:
        import json

        if self.cache_file is None:
            return
        self.cache_file.parent.mkdir(parents=True, exist_ok=True)
        self.cache_file.write_text(json.dumps(
            {"key": self.key, "landings": self.landings, "travel": self.travel,
             "segments": self.segments}))

    @staticmethod
    def _k(s: int, prev_slope: float, side: str, slope: float, dh: float) -> str:
        return (f"{s}|{math.degrees(prev_slope):.3f}|{side}|{math.degrees(slope):.3f}|"
                f"{math.degrees(dh) % 360.0:.3f}")

    def measure(self, states: list[int], prev_slope: float, side: str, slope: float,
                dh: float, n_pert: int = 3) -> dict[int, list[NDArray[np.float64] | None]]:
        """Landed rotations (previous heading 0) of each state under the first
        ``n_pert`` perturbations."""
        from partfeeder.physics.plates import HANDOVER_PERTURBATIONS, measure_handovers

        perts = HANDOVER_PERTURBATIONS[:n_pert]
        for j, pert in enumerate(perts):
            # a run that did not rest is measured again unless it ran for the
            # slope-scaled time limit (travel -1; a fixed 3 s cut slow ones off)
            todo = [s for s in states
                    if (k := f"{self._k(s, prev_slope, side, slope, dh)}|{j}") not in
                    self.landings or (self.landings[k] is None and self.travel.get(k) != -1.0)]
            if not todo:
                continue
            poses = [rot_z(_beta_exit(side)) @ self.model.rotation(s) for s in todo]
            res = measure_handovers(self.model.part, poses, (prev_slope, 0.0), (slope, dh),
                                    self.geometry(), mu_plate=self.mu_plate,
                                    terminal_speed=self.terminal_speed, perturbations=(pert,))
            self.runs += len(todo)
            for s, row in zip(todo, res, strict=True):
                k = f"{self._k(s, prev_slope, side, slope, dh)}|{j}"
                L = row[0]
                self.landings[k] = None if L.rotation is None else L.rotation.ravel().tolist()
                self.travel[k] = L.travel if L.rotation is not None else -1.0
        out: dict[int, list[NDArray[np.float64] | None]] = {}
        for s in states:
            base = self._k(s, prev_slope, side, slope, dh)
            rows = [self.landings[f"{base}|{j}"] for j in range(len(perts))]
            out[s] = [None if r is None else np.asarray(r).reshape(3, 3) for r in rows]
        return out

    def max_travel(self, states: list[int], prev_slope: float, side: str, slope: float,
                   dh: float) -> float:
        v = [self.travel.get(f"{self._k(s, prev_slope, side, slope, dh)}|{j}", math.nan)
             for s in states for j in range(3)]
        v = [x for x in v if math.isfinite(x) and x >= 0.0]
        return max(v) if v else 0.0


def tip_angles(model: JawModel) -> dict[int, float]:
    """Per stable facet, ``atan(d / h)``: ``d`` the distance of the centre of
    mass's projection from the facet's nearest edge, ``h`` its height above
    the facet (the tilt that tips the part over that edge)."""
    from partfeeder.mechanics.push3d import _face_margin

    part = model.part
    c = np.asarray(part.center_of_mass)
    out = {}
    for f in model.faces:
        fa = part.facets[f]
        h = float(fa.offset - fa.normal @ c)
        out[f] = math.atan2(_face_margin(part, f), h)
    return out


#: seeded random drops onto the first plate when measuring where it leaves
#: the part (the later plates start from every measured landing)
FIRST_PLATE_DROPS = 30


def _measure_plate(model: JawModel, b: _PlateBuilder, limits: PlateLimits,
                   starts: list[NDArray[np.float64]], resting: bool, mu: float,
                   terminal_speed: float) -> tuple[int, ...] | None:
    """Run the current (last) plate of ``b``, laid out as the cascade lays it
    out, in MuJoCo from each start rotation and return the states it leaves
    the part in (the last fence's jaw frame), or ``None`` when a run sticks,
    falls off or ends unstable."""
    from partfeeder.physics.plates import plate_exits

    tmp = PlateDesign(model, b.specs(), "pose", limits, np.zeros(1, dtype=np.int64),
                      "measured-handover")
    lay = dict(_layout(tmp)[-1], origin=[0.0, 0.0, 0.0])
    data = _part_data(model, [lay])
    F = plate_frame(float(lay["slope"]), float(lay["heading"]))
    side = b.last_side
    out: set[int] = set()
    for R in plate_exits(data, starts, mu_plate=mu, terminal_speed=terminal_speed,
                         resting=resting):
        if R is None:
            return None
        t, _ = model.settle(rot_z(-_beta_exit(side)) @ F.T @ R)
        if t is None:
            return None
        out.add(t)
    return tuple(sorted(out))


def _segment_key(b: _PlateBuilder, reps: list[int], mu: float, terminal_speed: float) -> str:
    """Cache key of a measured segment: the last two plates' slopes,
    headings, travel and fences (side, angle, possible states: they fix the
    layout), the starting poses, friction and speed."""
    import hashlib
    import json

    def spec(p: dict[str, Any]) -> list[Any]:
        return [round(float(p["slope"]), 9), round(float(p["heading"]), 9),
                round(float(p.get("travel", 0.0)), 9),
                [[f.side, round(float(f.angle), 9), list(f.possible or ())] for f in p["fences"]]]

    text = json.dumps([spec(b.plates[-2]), spec(b.plates[-1]), list(reps),
                       round(mu, 9), round(terminal_speed, 9),
                       [SETTLE_PUSH, FACE_RESERVE, PLATE_TIP_END, LANDING_WIDTH, APRON,
                        TIP_RADIUS, SETTLE_MARGIN]])
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def _measure_segment(model: JawModel, b: _PlateBuilder, limits: PlateLimits,
                     reps: list[int], mu: float, terminal_speed: float,
                     ho: HandoverModel | None = None) -> list[int] | None:
    """Run the last hand-over and the new (last) plate of ``b`` in MuJoCo, as
    the cascade lays them out, from each pose of ``reps`` sliding towards the
    previous plate's tip at its exit point (under the hand-over
    perturbations), and return the state the new plate leaves the part in
    per run (pose by pose, :data:`N_PERTURBATIONS` runs each; ``None`` when a
    run sticks, falls off or ends unstable).  With ``ho`` the result is
    cached in its ``segments``."""
    key = _segment_key(b, reps, mu, terminal_speed)
    if ho is not None and isinstance(hit := ho.segments.get(key, 0), dict | None):
        return None if hit is None else list(hit["exits"])
    got = _run_segment(model, b, limits, reps, mu, terminal_speed)
    if ho is not None:
        ho.runs += len(reps) * N_PERTURBATIONS
        ho.segments[key] = None if got is None else {"exits": list(got)}
    return got


def _run_segment(model: JawModel, b: _PlateBuilder, limits: PlateLimits,
                 reps: list[int], mu: float, terminal_speed: float) -> list[int] | None:
    from partfeeder.physics.plates import (
        HANDOVER_PERTURBATIONS,
        _rot,
        damping_constant,
        segment_exits,
    )

    tmp = PlateDesign(model, b.specs(), "pose", limits, np.zeros(1, dtype=np.int64),
                      "measured-handover")
    lays = _layout(tmp)[-2:]
    part = model.part
    data = _part_data(model, lays)
    prev = b.plates[-2]
    Fp = plate_frame(float(prev["slope"]), float(prev["heading"]))
    side_p = str(prev["fences"][-1].side)
    Fn = plate_frame(float(b.plates[-1]["slope"]), float(b.plates[-1]["heading"]))
    side = b.last_side
    hv = np.asarray(part.hull_vertices) - np.asarray(part.center_of_mass)
    D = float(np.max(np.linalg.norm(hv[:, None, :] - hv[None, :, :], axis=2)))
    O = np.asarray(lays[0]["origin"])
    xe = float(lays[0]["exit_point"][0])
    mass_per = 1.0  # the speed depends on the damping per unit mass only
    s_p = float(prev["slope"])
    v = max(0.02, 9.81 * (math.sin(s_p) - mu * math.cos(s_p)) * mass_per
            / damping_constant(mass_per, terminal_speed))
    # the lateral perturbation moves the part away from the last fence only
    # (it slides along that fence's tip: towards it the start would overlap it)
    away = 1.0 if side_p == "left" else -1.0
    starts = []
    for s in reps:
        for droll, dx, fv in HANDOVER_PERTURBATIONS:
            P = (_rot(np.array([0.0, 0.0, 1.0]), droll) @ rot_z(_beta_exit(side_p))
                 @ model.rotation(s))
            Rw = Fp @ P
            h = float(-np.min((hv @ Rw.T) @ Fp[:, 2]))
            pos = O + Fp @ np.array([xe + away * (abs(dx) + 0.02) * D, 1.5 * D,
                                     h + 1e-4 * D])
            starts.append((Rw, pos, -Fp[:, 1] * v * fv))
    out: list[int] = []
    for R in segment_exits(data, starts, mu_plate=mu, terminal_speed=terminal_speed):
        if R is None:
            return None
        t, _ = model.settle(rot_z(-_beta_exit(side)) @ Fn.T @ R)
        if t is None:
            return None
        out.append(int(t))
    return out


#: seeded random drops that drive a population design (docs/plates.md,
#: "Physics before printing", step 3): every plate is run from the states
#: these drops reach at the end of the plate before
POPULATION = 60
#: seed of the population's drops; the check drops of
#: :func:`physical_design` use the command's ``--seed`` (0 by default), so
#: the design is judged on drops that did not choose it
POPULATION_SEED = 1_000_003
#: a population design stops when at most one in this many of its drops
#: (rounded down: 1 of 30, 2 of 60) ends outside the most frequent pose class
POPULATION_SLACK = 30


def _population_key(b: _PlateBuilder, pop: Sequence[Any], mu: float,
                    terminal_speed: float) -> str:
    """Cache key of a population run: the segment's plates (as
    :func:`_segment_key`) and the drops' checkpoints."""
    import hashlib

    h = hashlib.sha256(_segment_key(b, [], mu, terminal_speed).encode())
    h.update(np.round(np.asarray([c.to_list() for c in pop]), 7).tobytes())
    return "pop3-" + h.hexdigest()[:24]


def _run_population(model: JawModel, b: _PlateBuilder, limits: PlateLimits,
                    pop: Sequence[Any], mu: float, terminal_speed: float,
                    ho: HandoverModel | None = None, lost: int = 0) -> PopulationRuns | None:
    """Run the last hand-over and the new (last) plate of ``b`` in MuJoCo, as
    the cascade lays them out, from each drop's checkpoint on the plate
    before (:class:`partfeeder.physics.plates.Checkpoint`): where the new
    plate leaves each drop (``lost`` drops were lost before; ``None`` when
    more runs stick or fall off than :func:`_loss_limit` allows).  Cached in
    ``ho.segments`` (a rejected candidate is run again)."""
    from partfeeder.physics.plates import segment_exits

    key = _population_key(b, pop, mu, terminal_speed) + (f"-lost{lost}" if lost else "")
    if ho is not None and (hit := ho.segments.get(key)) is not None:
        return PopulationRuns.from_json(hit)
    tmp = PlateDesign(model, b.specs(), "pose", limits, np.zeros(1, dtype=np.int64),
                      "measured-handover")
    lays = _layout(tmp)[-2:]
    data = _part_data(model, lays)
    Fp = np.asarray(lays[0]["frame_matrix"], dtype=np.float64)
    Op = np.asarray(lays[0]["origin"], dtype=np.float64)
    Fn = plate_frame(float(b.plates[-1]["slope"]), float(b.plates[-1]["heading"]))
    side = b.last_side
    cks: list[Any] = []
    rots = segment_exits(data, [c.start(Fp, Op) for c in pop], mu_plate=mu,
                         terminal_speed=terminal_speed, checkpoints=cks,
                         max_failures=_loss_limit(len(pop) + lost))
    got = _population_runs(model, rots, cks, Fn, side, lost, len(pop) + lost)
    if ho is not None:
        ho.runs += len(pop)
        ho.segments[key] = None if got is None else got.to_json()
    return got


@dataclass(frozen=True)
class PopulationRuns:
    """Where a plate leaves the drops of a population design.

    Per drop: the model state whose pose is nearest the part's at the
    plate's lower edge (``exits``; the last fence's jaw frame, up to the
    part's symmetry: :func:`partfeeder.physics.plates.pose_error`), that
    pose error (``errors``, radians), the part's rotation there
    (``rotations``, jaw frame) and the drop's checkpoint near the edge
    (``checkpoints``, where a run down the next plate starts).  ``main``:
    the drops in the most frequent physical pose (within
    :data:`partfeeder.physics.plates.MAX_POSE_ERROR` of ``pose``, the
    rotation of the drop with the most others within half of that), which
    need not be a model state's: a part may rest on a facet the model calls
    unstable, or short of the fence's stable roll."""

    exits: list[int]
    errors: list[float]
    checkpoints: list[Any]
    rotations: list[NDArray[np.float64]] = field(default_factory=list)
    main: list[int] = field(default_factory=list)
    pose: NDArray[np.float64] | None = None
    #: drops lost on the way (stuck or fallen off, this plate or earlier)
    lost: int = 0

    def to_json(self) -> dict[str, Any]:
        return {"exits": self.exits, "errors": self.errors,
                "checkpoints": [c.to_list() for c in self.checkpoints],
                "rotations": [np.asarray(R).ravel().tolist() for R in self.rotations],
                "main": self.main,
                "pose": None if self.pose is None else np.asarray(self.pose).ravel().tolist(),
                "lost": self.lost}

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> PopulationRuns:
        from partfeeder.physics.plates import Checkpoint

        return cls(list(d["exits"]), list(d["errors"]),
                   [Checkpoint.from_list(c) for c in d["checkpoints"]],
                   [np.asarray(R, dtype=np.float64).reshape(3, 3) for R in d["rotations"]],
                   list(d["main"]),
                   None if d["pose"] is None else np.asarray(d["pose"]).reshape(3, 3),
                   int(d.get("lost", 0)))

    def in_pose(self) -> list[int]:
        """The exits of the drops in the main pose."""
        return [self.exits[i] for i in self.main]


def main_pose(rotations: Sequence[NDArray[np.float64]], hull: NDArray[np.float64]
              ) -> tuple[list[int], NDArray[np.float64] | None]:
    """The most frequent pose of ``rotations`` (up to the part's symmetry):
    the rotation with the most others within half the success tolerance,
    and the indices of those within the tolerance of it."""
    from partfeeder.physics.plates import MAX_POSE_ERROR, pose_error

    n = len(rotations)
    if n == 0:
        return [], None
    E = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1, n):
            E[i, j] = E[j, i] = pose_error(rotations[i], rotations[j], hull)
    c = int(np.argmax((E <= 0.5 * MAX_POSE_ERROR).sum(axis=1)))
    return [i for i in range(n) if E[c, i] <= MAX_POSE_ERROR], np.asarray(rotations[c])


def _loss_limit(size: int) -> int:
    """How many of a population of ``size`` drops may be lost (stuck or
    fallen off) in all: those allowed outside the main pose."""
    return size // POPULATION_SLACK


def _population_runs(model: JawModel, rots: Sequence[NDArray[np.float64] | None],
                     cks: Sequence[Any], F: NDArray[np.float64], side: str,
                     lost: int = 0, size: int | None = None) -> PopulationRuns | None:
    """Each run's nearest model state at the lower edge of the plate with
    frame ``F`` whose last fence is on ``side`` (the part's rotation in that
    fence's jaw frame against every state's, up to its symmetry), the pose
    error, the rotation, its checkpoint, and the main pose.  Runs that did
    not get there are lost (``lost`` before this plate, of ``size`` drops);
    ``None`` when more are lost than :func:`_loss_limit` allows."""
    from partfeeder.physics.plates import pose_error

    size = len(rots) + lost if size is None else size
    ok = [i for i, (R, c) in enumerate(zip(rots, cks, strict=False))
          if R is not None and c is not None]
    lost += size - lost - len(ok)
    if lost > _loss_limit(size) or not ok:
        return None
    rots = [rots[i] for i in ok]
    cks = [cks[i] for i in ok]
    hull = np.asarray(model.part.hull_vertices) - np.asarray(model.part.center_of_mass)
    poses = [model.rotation(t) for t in range(len(model.states))]
    exits: list[int] = []
    errors: list[float] = []
    jaw: list[NDArray[np.float64]] = []
    for R in rots:
        assert R is not None
        Rj = rot_z(-_beta_exit(side)) @ F.T @ R
        e = [pose_error(Rj, P, hull) for P in poses]
        t = int(np.argmin(e))
        exits.append(t)
        errors.append(float(e[t]))
        jaw.append(Rj)
    main, pose = main_pose(jaw, hull)
    return PopulationRuns(exits, errors, list(cks), jaw, main, pose, lost)


def _part_data(model: JawModel, lays: list[dict[str, Any]]) -> dict[str, Any]:
    """A plate-design object of ``lays`` for the MuJoCo runs."""
    part = model.part
    return {"part": {"vertices": np.asarray(part.vertices).tolist(),
                     "faces": np.asarray(part.faces).tolist(),
                     "center_of_mass": np.asarray(part.center_of_mass).tolist(),
                     "units": part.units},
            "plates": lays, "final_orientation_world": [1.0, 0.0, 0.0, 0.0]}


def _by_count(exits: Sequence[int], classes: NDArray[np.int64],
              in_pose: Sequence[int] | None = None) -> tuple[int, ...]:
    """The distinct states of ``exits``, those of the most frequent pose
    class first (counted over ``in_pose``, default ``exits``; then by
    count, then by state)."""
    from collections import Counter

    cc = Counter(int(classes[t]) for t in (exits if in_pose is None else in_pose))
    ct = Counter(int(t) for t in exits)
    return tuple(sorted(ct, key=lambda t: (-cc[int(classes[t])], -ct[t], t)))


def _minority(exits: Sequence[int], classes: NDArray[np.int64],
              in_pose: Sequence[int] | None = None) -> int:
    """How many of ``exits`` lie outside their most frequent pose class
    (with ``in_pose``, the subset of ``exits`` close to their state's pose:
    the others count as outside, whatever their state)."""
    from collections import Counter

    cc = Counter(int(classes[t]) for t in (exits if in_pose is None else in_pose))
    return len(exits) - (max(cc.values()) if cc else 0)


def _first_population(model: JawModel, b: _PlateBuilder, limits: PlateLimits, n: int,
                      mu: float, terminal_speed: float, ho: HandoverModel | None = None
                      ) -> PopulationRuns | None:
    """``n`` seeded random drops (:data:`POPULATION_SEED`) down the first
    plate of ``b`` as laid out: the state each leaves it in and its
    checkpoint near the plate's end (``None`` when a drop sticks, falls off
    or ends unstable).  Cached in ``ho.segments``."""
    import hashlib
    import json

    from partfeeder.physics.plates import plate_exits

    p = b.plates[0]
    key = "pop1c-" + hashlib.sha256(json.dumps(
        [round(float(p["slope"]), 9), [[f.side, round(float(f.angle), 9), list(f.possible or ())]
                                       for f in p["fences"]],
         n, POPULATION_SEED, round(mu, 9), round(terminal_speed, 9),
         [SETTLE_PUSH, FACE_RESERVE, PLATE_TIP_END, LANDING_WIDTH, APRON, TIP_RADIUS]]
    ).encode()).hexdigest()[:24]
    if ho is not None and (hit := ho.segments.get(key)) is not None:
        return PopulationRuns.from_json(hit)
    from partfeeder.physics.plates import _random_rotation

    tmp = PlateDesign(model, b.specs(), "pose", limits, np.zeros(1, dtype=np.int64),
                      "measured-handover")
    lay = dict(_layout(tmp)[-1], origin=[0.0, 0.0, 0.0])
    F = plate_frame(float(lay["slope"]), float(lay["heading"]))
    rng = np.random.default_rng(POPULATION_SEED)
    starts = [_random_rotation(rng) for _ in range(n)]
    cks: list[Any] = []
    rots = plate_exits(_part_data(model, [lay]), starts, mu_plate=mu,
                       terminal_speed=terminal_speed, resting=False, checkpoints=cks)
    got = _population_runs(model, rots, cks, F, b.last_side, 0, n)
    if ho is not None:
        ho.runs += n
        ho.segments[key] = None if got is None else got.to_json()
    return got


def _commit_population(b: _PlateBuilder, runs: PopulationRuns,
                       classes: NDArray[np.int64]) -> None:
    """The states after the current plate are the population's (``runs``,
    one per drop); the plate's layout (its fences' ``possible``) stays as
    the runs had it, and its last fence records them as ``measured``."""
    import dataclasses

    b.current = tuple(sorted(set(int(t) for t in runs.exits)))
    fences = b.plates[-1]["fences"]
    fences[-1] = dataclasses.replace(
        fences[-1], measured=_by_count(runs.exits, classes, runs.in_pose()))


def _commit_measured(b: _PlateBuilder, states: tuple[int, ...]) -> None:
    """Replace the model's states after the current plate by measured ones."""
    import dataclasses

    b.current = states
    fences = b.plates[-1]["fences"]
    fences[-1] = dataclasses.replace(fences[-1], possible=states)


def _landed_state(model: JawModel, R0: NDArray[np.float64], slope: float, dh: float,
                  side: str, angle: float) -> tuple[int | None, float]:
    """The model state after the next plate's first fence of a part resting
    with world rotation ``R0`` (previous heading 0) on the plate ``(slope,
    dh)``, and the angular distance of its roll from the fence push
    function's nearest step boundary."""
    from partfeeder.mechanics.push3d import roll_on_face

    Rj = rot_z(-_beta(side, angle)) @ plate_frame(slope, dh).T @ R0
    t, al = model.settle(Rj)
    if t is None:
        return None, 0.0
    f = model.states[t].face
    th = roll_on_face(model.part, f, al.rotation, model.frames[f])
    lo = np.asarray(model.push[f].lower)
    d = np.abs(np.remainder(-th - lo + math.pi, 2 * math.pi) - math.pi)
    return t, float(d.min())



def facet_fence_plans(model: JawModel, fence_model: Any, tol: Tolerance = DEFAULT_TOLERANCE,
                      *, candidates: bool = True
                      ) -> tuple[dict[int, Any], dict[int, list[float]]]:
    """Per stable facet of ``model``: the shortest fence plan of its
    projection under ``fence_model`` (``None`` when no fence sequence
    collides the facet's rolls within the limits; spec 5.4, the plate's
    fences as a conveyor's, spec 3.3), and, with ``candidates``, the jaw's
    candidate reorientations of that projection (the cells of spec 2.2.2,
    which the measured design's greedy fence choice tries)."""
    from partfeeder.feeders.fences import fence_system
    from partfeeder.feeders.jaw import jaw_system
    from partfeeder.planning import candidate_actions, shortest_plan

    fplans: dict[int, Any] = {}
    cands: dict[int, list[float]] = {}
    for f in model.faces:
        try:
            fplans[f] = shortest_plan(fence_system(model.projections[f], fence_model, tol), tol)
        except NoDesignExists:
            fplans[f] = None
        if candidates:
            sysf = jaw_system(model.projections[f], tol)
            cands[f] = [a for a, _ in candidate_actions(sysf, sysf.transitions[0], tol)]
    return fplans, cands

def _greedy_fences(model: JawModel, b: _PlateBuilder, classes: NDArray[np.int64],
                   cands: dict[int, list[float]], fplans: dict[int, Any], budget: int,
                   max_length: float = math.inf) -> None:
    """Add up to ``budget`` fences to the current plate, each the admissible
    fence leaving the fewest poses (largest boundary margin among equals),
    or the fence sequence of the facet with most poses when no single fence
    reduces them (exact: fences match MuJoCo, docs/plates.md); no fence that
    makes the plate, as laid out, longer than ``max_length`` diameters."""
    tol = b.tol

    def too_long() -> bool:
        p = b.plates[-1]
        return plate_length(model, p["fences"], float(p.get("travel", 0.0))) > max_length
    period = {f: 2 * math.pi / model.symmetry[f] for f in model.faces}
    added = 0
    while added < budget and n_classes(classes, b.current) > 1:
        cur = b.current
        n0 = n_classes(classes, cur)
        best: Any = None
        for f in sorted({model.states[s].face for s in cur}):
            T = period[f]
            for a in cands[f]:
                for side in ("left", "right"):
                    lo, hi = b.transition_interval(side)
                    x = a + math.ceil((lo + tol.margin - a) / T) * T
                    while x < hi - tol.margin:
                        img = roll_image(model, cur, x)
                        n = n_classes(classes, img)
                        mg = boundary_distance(model, cur, x)
                        # a fence on the same side as the previous one
                        # must reach further across: prefer alternating
                        same = side == b.last_side
                        if n < n0 and mg > math.radians(2.0) and (
                                best is None or (n, same, -mg) < best[0]):
                            best = ((n, same, -mg), side, x)
                        x += T
        if best is not None:
            _, side, x = best
            saved = (b.current, list(b.plates[-1]["fences"]))
            b.fence(side, x, (x - tol.angle, x + tol.angle))
            if too_long():
                _log.debug("    fence %s %.0f° (poses %d to %d) makes the plate too long",
                           side, math.degrees(b.plates[-1]["fences"][-1].angle), n0, best[0][0])
                b.current, b.plates[-1]["fences"] = saved
                break
            added += 1
            continue
        per_face: dict[int, set[int]] = {}
        for s in cur:
            per_face.setdefault(model.states[s].face, set()).add(int(classes[s]))
        f = max(per_face, key=lambda k: len(per_face[k]))
        plan = fplans.get(f)
        if len(per_face[f]) > 1 and plan is not None and len(plan.steps) - 1 <= budget - added:
            saved = (b.current, list(b.plates[-1]["fences"]))
            b.sequence(plan)
            if n_classes(classes, b.current) < n0 and not too_long():
                added += len(b.plates[-1]["fences"]) - len(saved[1])
                continue
            b.current, b.plates[-1]["fences"] = saved
        break


def choose_measured(screened: Sequence[Any], run: Callable[[Any], list[int] | None],
                    classes: NDArray[np.int64], cur: tuple[int, ...],
                    n_pert: int = N_PERTURBATIONS,
                    minority: Callable[[Any, list[int]], int] | None = None) -> Any:
    """The candidate plate a measured design takes (docs/plates.md, "Physics
    before printing", step 3).

    ``screened``: candidates in screening order, each ``(key, slope, turn,
    plate, model_states)`` with ``key[0]`` the poses the screening predicts
    after the plate, ``key[2]`` whether a screened landing lies within
    :data:`STEP_MARGIN` of a push-function step, ``key[3]`` its slope and
    ``key[4]`` its fences; ``run``
    returns a candidate's measured plate exits (the state MuJoCo leaves the
    part in after the hand-over and the plate's fences, per run: ``n_pert``
    perturbed runs per pose; ``None``: a run stuck, fell off or ended
    unstable).  A candidate is *deterministic* when every pose's perturbed
    runs end in the same pose.  With ``minority(candidate, exits)`` (a
    population design: one run per drop, ``n_pert`` 1: how many runs end
    outside the most frequent pose) candidates leaving as many poses are
    ranked next by it.  The
    candidates are run in order; the first
    deterministic one whose measured exits hold fewer poses than ``cur`` and
    no more than screened is taken, else the one leaving the fewest (then a
    deterministic one, one that changes the states, one away from
    push-function steps, the lowest, the fewest fences).  The landing facet
    does not enter: a pose landing on a nearly flat facet that the fence
    then tips over deterministically is as good as any, and a set-valued
    transfer is fine as long as the union of outcomes shrinks.

    Returns ``((poses, minority, not deterministic, unchanged, near_step,
    slope, fences), plate, measured states, slope, turn)`` (minority 0
    without ``minority``), or ``None`` when no candidate's runs all ended on
    the next plate's lower edge.
    """
    n0 = n_classes(classes, cur)
    best: Any = None
    for x in screened:
        key, sl, dh, plate, _model_after = x
        exits = run(x)
        if exits is None:
            continue
        meas = tuple(sorted(set(exits)))
        n = n_classes(classes, meas)
        det = all(len({int(classes[t]) for t in exits[i:i + n_pert]}) == 1
                  for i in range(0, len(exits), n_pert))
        mino = 0 if minority is None else minority(x, exits)
        y = ((n, mino, not det, n >= n0 and set(meas) == set(cur), key[2], key[3], key[4]),
             plate, meas, sl, dh)
        if best is None or y[0] < best[0]:
            best = y
        if det and n < n0 and n <= key[0]:
            break
    return best


#: distinct measured exits screened one plate ahead when no run reduces the
#: poses (each costs one landing per pose and candidate plate)
LOOKAHEAD_OUTCOMES = 6


def _lookahead(ran: Sequence[tuple[Any, list[int]]], classes: NDArray[np.int64], n0: int,
               screen_all: Callable[[dict[str, Any], tuple[int, ...]], list[Any]],
               n_pert: int = N_PERTURBATIONS, limit: int = LOOKAHEAD_OUTCOMES,
               visited: frozenset[tuple[int, ...]] = frozenset()) -> Any:
    """A one-plate lookahead for a stalled hand-over (docs/plates.md,
    "Physics before printing", step 3).

    ``ran``: the candidates run, in order, each with its measured exits (per
    run, ``n_pert`` runs per pose); ``screen_all(plate, states)`` screens
    every plate after ``plate`` leaving ``states``.  The deterministic
    candidates leaving at most ``n0`` poses are taken in order, one per
    distinct set of exits (at most ``limit``) and none of ``visited`` (the
    states after earlier plates: going back to them would cycle), and the
    first whose exits some next plate's screening reduces is returned in
    :func:`choose_measured`'s form, else ``None``.
    """
    seen: set[tuple[int, ...]] = set()
    for x, exits in ran:
        key, sl, dh, plate, _model_after = x
        meas = tuple(sorted(set(exits)))
        n = n_classes(classes, meas)
        det = all(len({int(classes[t]) for t in exits[i:i + n_pert]}) == 1
                  for i in range(0, len(exits), n_pert))
        if not det or n > n0 or meas in seen or meas in visited:
            continue
        if len(seen) >= limit:
            break
        seen.add(meas)
        nxt = screen_all(plate, meas)
        _log.debug("  lookahead slope %.0f turn %.0f -> %s: next plate screens %s",
                   math.degrees(sl), math.degrees(dh), meas,
                   nxt[0][0][0] if nxt else None)
        if nxt and nxt[0][0][0] < n:
            return ((n, 0, False, False, key[2], key[3], key[4]), plate, meas, sl, dh)
    return None


def design_plates_measured(
    part: Polyhedron,
    limits: PlateLimits | None = None,
    *,
    mu_plate: float | None = None,
    terminal_speed: float = 0.3,
    cache_file: Path | None = None,
    max_plates: int = MAX_PLATES,
    tol: Tolerance = DEFAULT_TOLERANCE,
    progress: Any = None,
    start: tuple[Sequence[PlateSpec], tuple[int, ...]] | None = None,
    population: int = 0,
) -> PlateDesign:
    """A plate design whose plate-to-plate transfer is measured in MuJoCo.

    Spec 5.4's hand-over (quasi-static steepest descent onto the next plate)
    is not what a part does when it leaves a curved tip and falls (docs/
    plates.md, "Hand-over"); fences are.  So: fences by the exact model
    (greedy, at most :data:`MAX_FENCES_PER_PLATE` per plate and no plate
    longer than :data:`MAX_PLATE_LENGTH` diameters), and every plate change
    screened with a :class:`HandoverModel` (each possible pose slid over the
    previous tip onto each candidate plate, :data:`HANDOVER_SLOPES` x
    :data:`HANDOVER_HEADINGS`, once, its resting rotation pushed by the
    model's fences) and then chosen by what MuJoCo does after the next
    plate's fences: the best screened candidates are run, hand-over and
    plate as laid out, from every pose under three perturbations, and
    :func:`choose_measured` takes one by its measured exits (set-valued
    transfers admissible, deterministic ones preferred).  When none reduces
    the poses, the choice looks one plate ahead (:func:`_lookahead`: the
    measured exits that some next plate's screening reduces, never back to
    states an earlier plate left); more than two such stalls end the search.

    ``start``: continue the search after these plates (a measured design's)
    from these states after the last one (the poses the design's drops
    through the cascade end in: :func:`physical_design`); the plates are kept
    and later ones are chosen by the same rule.

    ``population``: when positive, a *population design*: that many seeded
    random drops (:data:`POPULATION_SEED`) run down the first plate, and
    every later candidate plate is run, hand-over and fences, from the
    states those drops reach at the end of the plate before
    (:func:`_run_population`) instead of from every pose under three
    perturbations; the design is followed by the drops it chose, and it
    stops when at most one in :data:`POPULATION_SLACK` of them ends outside
    one pose class.  Not with ``start``.

    Raises
    ------
    NoDesignExists
        No candidate plate reduces the poses within ``max_plates`` plates.
    """
    import dataclasses

    limits = limits or PlateLimits()
    if limits.max_fence > MAX_FENCE_MEASURED and limits.fence_floor < MAX_FENCE_MEASURED:
        limits = dataclasses.replace(limits, max_fence=MAX_FENCE_MEASURED)
    mu = limits.friction if mu_plate is None else mu_plate
    model = JawModel(part, tol)
    classes = pose_classes(model)
    fplans, cands = facet_fence_plans(model, limits.fence_model(), tol)
    ho = HandoverModel(model, mu, terminal_speed, cache_file)
    b = _PlateBuilder(model, limits, tol)
    if start is not None and population:
        raise ValueError("a population design starts at the first plate")
    # the population's runs down the last plate: their states and checkpoints
    pop_runs = PopulationRuns([], [], [])
    if start is not None:
        b.plates = [{"slope": p.slope, "heading": p.heading, "fences": list(p.fences),
                     "landing_margin": p.landing_margin, "travel": p.travel}
                    for p in start[0]]
        _commit_measured(b, tuple(sorted(set(start[1]))))
        _log.debug("continued after plate %d from %s", len(b.plates), b.current)
    else:
        b.plates[0]["slope"] = math.radians(FIRST_SLOPE)
        b.plates[0]["travel"] = 0.0
        _greedy_fences(model, b, classes, cands, fplans, MAX_FENCES_PER_PLATE - 1,
                       MAX_PLATE_LENGTH)
        from partfeeder.physics.plates import _random_rotation

        if population:
            got1 = _first_population(model, b, limits, population, mu, terminal_speed, ho)
            if got1 is None:
                raise NoDesignExists(f"no plate design found for {part.name!r}: the part sticks "
                                     "on or falls off the first plate in MuJoCo")
            pop_runs = got1
            _log.debug("plate 1: model %d poses %s, the population's %s", n_classes(
                classes, b.current), b.current, _by_count(got1.exits, classes, got1.in_pose()))
            _commit_population(b, got1, classes)
        else:
            rng = np.random.default_rng(0)
            starts = [_random_rotation(rng) for _ in range(FIRST_PLATE_DROPS)]
            got = _measure_plate(model, b, limits, starts, False, mu, terminal_speed)
            if got is None:
                raise NoDesignExists(f"no plate design found for {part.name!r}: the part "
                                     "sticks on or falls off the first plate in MuJoCo")
            # random drops may miss rare poses: keep the model's as well
            _log.debug("plate 1: model %d poses %s, measured %s",
                       n_classes(classes, b.current), b.current, got)
            _commit_measured(b, tuple(sorted(set(b.current) | set(got))))
    slopes = [math.radians(s) for s in HANDOVER_SLOPES
              if limits.min_slope < math.radians(s) < limits.max_slope]
    if not slopes:
        slopes = [0.5 * (limits.min_slope + limits.max_slope)]

    def screen_all(prev: dict[str, Any], cur: tuple[int, ...]) -> list[Any]:
        """Every candidate plate after the plate ``prev`` left in the poses
        ``cur``, with each first fence and the model's fences after it, from
        one measured landing per pose, in screening order."""
        reps = class_representatives(classes, cur)
        prev_slope = float(prev["slope"])
        side = str(prev["fences"][-1].side)
        h_prev = float(prev["heading"])
        n0 = n_classes(classes, cur)

        def screen(sl: float, dh: float) -> list[Any]:
            land = ho.measure(reps, prev_slope, side, sl, dh, 1)
            if progress is not None:
                progress(1)
            rots = [land[s][0] for s in reps]
            if any(R is None for R in rots):
                _log.debug("  slope %.0f turn %.0f: poses %s not at rest", math.degrees(sl),
                           math.degrees(dh), [s for s in reps if land[s][0] is None])
                return []  # a pose did not come to rest on the plate
            travel = ho.max_travel(reps, prev_slope, side, sl, dh)
            found: list[Any] = []
            rested = [R for R in rots if R is not None]
            for fside, fangle in _first_angles(b.fm):
                img: set[int] = set()
                margin = math.inf
                for R in rested:
                    t, mg = _landed_state(model, R, sl, dh, fside, fangle)
                    if t is None:
                        _log.debug("  slope %.0f turn %.0f: a landing settles on no stable "
                                   "facet in the model", math.degrees(sl), math.degrees(dh))
                        break
                    img.add(t)
                    margin = min(margin, mg)
                else:
                    trial = _PlateBuilder(model, limits, tol)
                    trial.plates = [dict(prev, fences=list(prev["fences"]))]
                    trial.new_plate(sl, h_prev + dh, fside, fangle, tuple(sorted(img)), margin)
                    trial.plates[-1]["travel"] = travel
                    _greedy_fences(model, trial, classes, cands, fplans,
                                   MAX_FENCES_PER_PLATE - 1, MAX_PLATE_LENGTH)
                    if plate_length(model, trial.plates[-1]["fences"], travel) > MAX_PLATE_LENGTH:
                        continue
                    # fewest poses, then a plate that changes the states over
                    # one that leaves them as they are, then one whose
                    # landings (screened once per pose) are all more than
                    # STEP_MARGIN from a step of the first fence's push
                    # function (a roll near a step goes either way), then the
                    # lowest plate (a smaller rise), then the fewest fences (a
                    # shorter plate), then the largest such distance
                    n = n_classes(classes, trial.current)
                    key = (n, n >= n0 and set(trial.current) == set(cur),
                           margin <= STEP_MARGIN, round(sl, 9),
                           len(trial.plates[-1]["fences"]), -margin)
                    found.append((key, sl, dh, trial.plates[-1], trial.current))
            return found

        # screen every candidate plate with one landing per pose and the
        # model's fences; the best few are then run, hand-over and fences as
        # laid out, in MuJoCo from every pose under every perturbation (the
        # measured plate exits are the transfer: set-valued, and a landing on
        # a nearly flat facet that a fence tips over deterministically is as
        # good as any)
        return sorted((x for sl in slopes for dh_deg in HANDOVER_HEADINGS
                       for x in screen(sl, math.radians(dh_deg))), key=lambda x: x[0])

    stalls = 0
    visited: set[tuple[int, ...]] = {tuple(b.current)}
    if start is not None:  # the states the earlier plates' runs left
        visited |= {tuple(p.fences[-1].possible or ()) for p in start[0]}
    def done() -> bool:
        if population:
            k, n = in_main_pose()
            return n - k <= n // POPULATION_SLACK
        return n_classes(classes, b.current) <= 1

    def in_main_pose() -> tuple[int, int]:
        """The population's drops in its most frequent pose, and its size."""
        n = len(pop_runs.exits)
        k = n - _minority(pop_runs.exits, classes, pop_runs.in_pose())
        return k, n + pop_runs.lost  # the lost drops are outside the main pose

    ran_pop: dict[int, PopulationRuns] = {}
    stop_note = ""
    while not done():
        if len(b.plates) >= max_plates:
            ho.save()
            if population:
                # short of the stop rule: the check of physical_design
                # judges it on other drops (and refuses it with that rate)
                k, n = in_main_pose()
                stop_note = (f"the search stopped at the limit of {max_plates} plates with "
                             f"{k} of the {n} drops that chose the plates in one pose")
                break
            raise NoDesignExists(
                f"no plate design found for {part.name!r} within {max_plates} plates: "
                f"{n_classes(classes, b.current)} poses remain after the measured hand-overs")
        cur = b.current
        reps = class_representatives(classes, cur)
        n0 = n_classes(classes, cur)
        screened = screen_all(b.plates[-1], cur)
        _log.debug("plate %d: %d poses; screened (poses, slope, turn, fences) %s",
                   len(b.plates) + 1, n0,
                   [(x[0][0], round(math.degrees(x[1])), round(math.degrees(x[2])), x[0][4])
                    for x in screened[:8]])
        ran: list[tuple[Any, list[int]]] = []

        def run(x: Any, reps: list[int] = reps, cur: tuple[int, ...] = cur,
                ran: list[tuple[Any, list[int]]] = ran,
                pop: list[Any] = pop_runs.checkpoints, lost: int = pop_runs.lost) -> Any:
            _key, sl, dh, plate, model_after = x
            b.plates.append(plate)
            b.current = model_after
            if population:
                got = _run_population(model, b, limits, pop, mu, terminal_speed, ho, lost)
                meas = None if got is None else got.exits
                if got is not None:
                    ran_pop[id(plate)] = got
            else:
                meas = _measure_segment(model, b, limits, reps, mu, terminal_speed, ho)
            b.plates.pop()
            b.current = cur
            ho.save()
            _log.debug("  measured slope %.0f turn %.0f, %d fences: model %s, MuJoCo %s%s",
                       math.degrees(sl), math.degrees(dh), len(plate["fences"]), model_after,
                       meas, "" if id(plate) not in ran_pop else
                       f" ({len(ran_pop[id(plate)].in_pose())} in their state's pose)")
            if meas is not None:
                ran.append((x, meas))
            return meas

        def _pop_minority(x: Any, exits: list[int]) -> int:
            r = ran_pop[id(x[3])]
            return _minority(r.exits, classes, r.in_pose()) + r.lost

        n_run = MAX_CONFIRMED if population else max(MAX_CONFIRMED, CONFIRM_POSES // len(reps))
        n_pert = 1 if population else N_PERTURBATIONS
        best = choose_measured(screened[:n_run], run, classes, cur, n_pert,
                               minority=_pop_minority if population else None)
        # a population's drops also progress when fewer end outside the main pose
        k0, size = in_main_pose()
        m0 = size - k0 if population else 0

        def stalled(best: Any, n0: int = n0, m0: int = m0) -> bool:
            return best is not None and best[0][0] >= n0 and not (
                population and best[0][0] == n0 and best[0][1] < m0)

        if stalled(best):
            # a stall: look one plate ahead.  The hand-over chosen is kept
            # when some next plate's screening reduces its exits (and no
            # earlier plate left them: that would cycle); else the
            # one whose measured (deterministic) exits some next plate's
            # screening reduces is taken (the two poses a plate leaves may
            # land on facets no fence merges, while other exits of the same
            # poses do)
            nxt = [] if best[2] in visited else screen_all(best[1], best[2])
            if not (nxt and nxt[0][0][0] < best[0][0]):
                la = _lookahead([r for r in ran if tuple(sorted(set(r[1]))) != best[2]],
                                classes, n0, screen_all, n_pert,
                                visited=frozenset(visited | {best[2]}))
                if la is not None:
                    best = la
        stalls += stalled(best)
        if population and (best is None or stalls > 2):
            k, n = in_main_pose()
            stop_note = (f"the search stopped after {len(b.plates)} plates (no candidate "
                         f"plate reduced the poses) with {k} of the {n} drops that chose "
                         "the plates in one pose")
            break  # as at the plate limit
        if best is None or stalls > 2:
            ho.save()
            raise NoDesignExists(
                f"no plate design found for {part.name!r}: {n0} poses remain and no measured "
                "hand-over (slopes " + ", ".join(f"{s:g}°" for s in HANDOVER_SLOPES)
                + ") reduces them")
        _, plate, meas, sl, dh = best
        b.plates.append(plate)
        _log.debug("plate %d (slope %.0f, turn %.0f, %d fences, %.1f D): measured %s",
                   len(b.plates), math.degrees(sl), math.degrees(dh), len(plate["fences"]),
                   plate_length(model, plate["fences"], float(plate["travel"])), meas)
        if population:
            pop_runs = ran_pop[id(plate)]
            _commit_population(b, pop_runs, classes)
        else:
            _commit_measured(b, meas)
        visited.add(meas)
    ho.save()
    specs = tuple(
        PlateSpec(p["slope"], math.remainder(p["heading"], 2 * math.pi), tuple(p["fences"]),
                  p["landing_margin"], float(p.get("travel", 0.0)))
        for p in b.plates
    )
    k_main, n_pop = in_main_pose()
    if population and not stop_note:
        stop_note = (f"{k_main} of the {n_pop} drops that chose the plates end in the "
                     "predicted pose")
    return PlateDesign(model, specs, "pose", limits, classes, "measured-handover",
                       mu_plate=mu, handover_runs=ho.runs,
                       final_pose=pop_runs.pose if population else None,
                       notes=(stop_note,) if stop_note else (),
                       own_rate=k_main / n_pop if population and n_pop else None)


MEASURED_MODEL = (
    "cascade of tilted plates with fences: fences by spec 5.4's frictionless planar push "
    "(checked in MuJoCo), each plate-to-plate hand-over (slide over the curved tip, fall, "
    "landing, settling) and the next plate's fences measured in MuJoCo from every possible "
    "pose under three perturbations, the whole cascade then dropped through in MuJoCo from "
    "random orientations"
)
POPULATION_MODEL = (
    "cascade of tilted plates with fences: fences by spec 5.4's frictionless planar push, "
    "each plate chosen by running it in MuJoCo (hand-over from the plate before and its "
    "fences) from the states seeded random drops reach at the end of the plate before; the "
    "whole cascade then dropped through in MuJoCo from other random orientations"
)


def handover_cache_file(part: Polyhedron) -> Path | None:
    """Where measured hand-overs of ``part`` are cached:
    ``$PARTFEEDER_CACHE`` or ``~/.cache/partfeeder``, ``handover-<name>.json``
    (the file holds a key of the hull, friction and speed; a different part
    of the same name just re-measures)."""
    import os
    import re

    root = os.environ.get("PARTFEEDER_CACHE") or os.path.join(
        os.path.expanduser("~"), ".cache", "partfeeder")
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", part.name)[:60] or "part"
    return Path(root) / f"handover-{name}.json"


#: the drops of a measured design that falls short may end in at most this
#: many pose classes for the search to continue from them
DROP_STATES_MAX = 6


def drop_states(design: PlateDesign, data: dict[str, Any],
                rotations: Sequence[NDArray[np.float64] | None]) -> tuple[int, ...]:
    """The model states the drops' final rotations (world, at the last
    plate's lower edge: :func:`partfeeder.physics.plates.run_drops`) are in,
    as the plate runs map them (the last fence's jaw frame, settled by the
    model); drops that did not reach the edge or settle on no stable facet
    are left out."""
    F = np.asarray(data["plates"][-1]["frame_matrix"], dtype=np.float64)
    side = str(design.plates[-1].fences[-1].side)
    out: set[int] = set()
    for R in rotations:
        if R is None:
            continue
        t, _ = design.model.settle(rot_z(-_beta_exit(side)) @ F.T @ np.asarray(R))
        if t is not None:
            out.add(int(t))
    return tuple(sorted(out))


def close_loop(
    design: Any,
    check: Callable[[Any], tuple[dict[str, Any], dict[str, Any], tuple[int, ...]]],
    extend: Callable[[Any, tuple[int, ...]], Any],
    classes: NDArray[np.int64],
    max_plates: int = MAX_PLATES,
    max_states: int = DROP_STATES_MAX,
) -> tuple[Any, dict[str, Any], list[str]]:
    """Continue a measured design from where its drops end (docs/plates.md,
    "Physics before printing", step 5).

    ``check(design)`` drops the part through the design's cascade and returns
    ``(data, physics, states)``: the design JSON, its ``physics`` record
    (``successes``, ``recommended``) and the model states the drops ended in;
    ``extend(design, states)`` continues the search after the design's last
    plate from ``states`` (raises :class:`NoDesignExists` when it cannot).
    While the drops fall short of ``recommended``, end in at most
    ``max_states`` pose classes other than the predicted set alone, and
    plates remain (one class needs no plate), the design is extended and
    dropped again; the loop stops at the first extension whose drops do
    not succeed more often, and the design whose drops succeeded most is
    returned with its JSON and one note per round.  A design recommended at
    the first check is returned as it is (no extension is tried).
    """
    data, phys, states = check(design)
    notes: list[str] = []
    while not phys["recommended"]:
        n = n_classes(classes, states)
        if n == 0 or n > max_states:
            break
        if n > 1 and len(design.plates) >= max_plates:
            break
        if {int(classes[t]) for t in states} == {int(classes[design.final_state])}:
            break  # the failures did not reach the end: no plate fixes that
        try:
            nxt = extend(design, states)
        except NoDesignExists as exc:
            notes.append(f"continued from the drops' {n} final poses {list(states)}: {exc}")
            break
        d2, p2, s2 = check(nxt)
        notes.append(f"continued from the drops' {n} final poses {list(states)}: "
                     f"{len(design.plates)} -> {len(nxt.plates)} plates, "
                     f"{phys['successes']} -> {p2['successes']}/{p2['drops']} drops")
        if p2["successes"] <= phys["successes"]:
            break
        design, data, phys, states = nxt, d2, p2, s2
    return design, data, notes


def physical_design(
    part: Polyhedron,
    limits: PlateLimits,
    *,
    drops: int = 30,
    seed: int = 0,
    mu_plate: float = 0.1,
    mesh_file: str | None = None,
    cache: bool = True,
    require: bool = True,
    population: int = POPULATION,
) -> tuple[PlateDesign, dict[str, Any]]:
    """The design the ``plates`` command prints when MuJoCo is installed:
    :func:`design_plates_measured` with ``mu_plate`` (the limits' friction is
    raised to it) and ``population`` (default :data:`POPULATION` seeded drops
    choose the plates; 0: every pose under three perturbations, then the
    loop of :func:`close_loop`), its JSON, and ``drops`` seeded MuJoCo drops
    (``seed``) through the laid-out cascade (``physics``: rate and Wilson
    interval).

    Raises
    ------
    NoDesignExists
        No measured design, or one whose MuJoCo success rate is below
        :data:`partfeeder.physics.plates.REQUIRED_RATE` (the message holds the
        measured rate): plates do not feed this part reliably.  With
        ``require=False`` such a design is returned, ``verified`` false.
    """
    import dataclasses

    from partfeeder.physics.plates import REQUIRED_RATE, physics_check

    if limits.friction < mu_plate:
        limits = dataclasses.replace(limits, friction=mu_plate)
    why = ""
    try:
        design = design_plates_measured(part, limits, mu_plate=mu_plate,
                                        cache_file=handover_cache_file(part) if cache else None,
                                        population=population)
        model_text = POPULATION_MODEL if population else MEASURED_MODEL
    except NoDesignExists as exc:
        # no measured design: check spec 5.4's design in MuJoCo instead, so
        # that the refusal states a measured rate
        why = f"{exc}; "
        design = design_plates(part, limits)
        model_text = MODEL
    def check(d: PlateDesign, s: int = seed
              ) -> tuple[dict[str, Any], dict[str, Any], tuple[int, ...]]:
        js = plate_design_json(d, False, 0, mesh_file)
        rots: list[NDArray[np.float64] | None] = []
        ph = physics_check(js, drops, s, mu_plate=mu_plate, rotations=rots)
        js["physics"] = ph
        st = drop_states(d, js, rots)
        _log.debug("%d plates: %d/%d drops, ending in states %s", len(d.plates),
                   ph["successes"], drops, st)
        return js, ph, st

    def extend(d: PlateDesign, states: tuple[int, ...]) -> PlateDesign:
        return design_plates_measured(
            part, limits, mu_plate=mu_plate, start=(d.plates, states),
            cache_file=handover_cache_file(part) if cache else None)

    if why or population:  # the spec 5.4 design: nothing measured to continue from;
        # a population design: its drops already chose every plate
        data, phys, _ = check(design)
        loop_notes: list[str] = []
    else:
        first = len(design.plates)
        design, data, loop_notes = close_loop(design, check, extend, design.classes)
        if len(design.plates) > first:
            # an extension was kept because these drops succeeded more often:
            # its rate is measured again on drops that did not choose it
            data, _, _ = check(design, seed + 1)
            loop_notes.append(f"the extended design re-dropped with seed {seed + 1}: "
                              f"{data['physics']['successes']}/{drops}")
        phys = data["physics"]
    phys["notes"] = [*design.notes, *phys.get("notes", []), *loop_notes]
    if design.own_rate is not None and design.own_rate < REQUIRED_RATE and phys["recommended"]:
        # the drops that chose the plates fell short: two samples of one
        # design, and the one that chose it is if anything the kinder
        phys["recommended"] = False
        phys["notes"].append(f"not recommended: only {design.own_rate:.0%} of the drops that "
                             f"chose the plates end in one pose ({REQUIRED_RATE:.0%} needed)")
    if why:  # why no measured design was found (the spec 5.4 design was dropped)
        phys["notes"] = [f"no measured design: {why[:-2]}", *phys.get("notes", [])]
    data["model"] = model_text
    data["verified"] = bool(phys["recommended"])
    data["verified_initial_orientations"] = drops
    if require and not phys["recommended"]:
        lo, hi = phys["interval"]
        raise NoDesignExists(
            f"plates do not feed {part.name!r} reliably: {why}the {design.method} design "
            f"({len(design.plates)} plates, {design.n_fences} fences) ends in the predicted "
            f"orientation in {phys['successes']}/{drops} MuJoCo drops ({phys['rate']:.0%}, "
            f"95% Wilson {lo:.0%}-{hi:.0%}; {REQUIRED_RATE:.0%} needed); not recommended")
    return design, data
