"""The conveyor-fence model as a transfer system (spec 3.1, 3.6, 3.7).

Frames follow docs/formats.md: the belt moves towards -y, ``left`` fences are
mounted on the small-x rail, and the *fence angle* ``theta`` is the angle from
+y to the fence normal with a positive upstream component (left fences in
``(-pi/2, 0)``, right fences in ``(0, pi/2)``).  The fence pushes along that
normal, whose world direction is ``pi/2 + theta``.

Reorientations (spec Fig. 3.2(b))
---------------------------------
When the part leaves a fence, the curved tip has turned the stable edge parallel
to the belt (or to ``exit_angle`` from it, ccw positive, if a measured tip says
otherwise): the last contact direction in the world is ``exit_angle`` after a
left fence (the push points to +x) and ``pi + exit_angle`` after a right one.
The exit angle may differ per side (``(left, right)``; pymunk measures the
tractrix tips mirror-symmetric, about ``+0.004`` rad after a left and
``-0.004`` after a right fence, :data:`MEASURED_EXIT_ANGLES`); the one that
applies is that of the fence the part *leaves*.  The reorientation into the
next fence is the change of push direction::

    alpha = theta + pi/2 - exit_angle[left]    after a left fence
    alpha = theta - pi/2 - exit_angle[right]   after a right fence

so that a part resting in stable orientation ``s`` meets the next fence with
contact direction ``s + alpha`` (docs/formats.md).  :func:`reorientation` and
:func:`fence_angle` are the only two places that convert.

Friction (spec 3.6, derived from 2.1)
-------------------------------------
While the part slides along a fence, Coulomb friction opposes the sliding and
the contact force lies on an edge of the friction cone (half-angle
``phi = arctan(mu)``).  On a left fence the part slides downstream *and to the
right* (direction ``theta``); friction points back up the fence, so the force
is the fence normal rotated **counter-clockwise** by ``phi`` (world direction
``pi/2 + theta + phi``).  On a right fence the part slides to the left and the
force is the normal rotated **clockwise** by ``phi``.  This is Mason's rule
(spec Fig. 2.2): the line separating regions II and III is the left cone edge
on a left fence and the right cone edge on a right fence.  The part therefore
rotates as a frictionless part pushed along the rotated force direction:
:func:`partfeeder.mechanics.push.push_function` with ``offset = +phi`` (left)
and ``offset = -phi`` (right).  The edge that ends flush with the fence is
still an edge of the hull, so stable values stay contact directions of the
fence, but the set of stable edges differs per side: the states are the union
of both stable sets and each side's response maps into its own set.

A fence only lets the part slide off when the belt's drag (along -y) lies
outside the friction cone around the normal, i.e. ``|theta| > phi``; together
with user bounds ``min_angle <= |theta| <= max_angle`` this gives the open range
of admissible angles per side, and through :func:`reorientation` the
admissible reorientations of every transition.  (Spec 3.6's table mixes the
physical and the "shallower frictionless" angles; the ranges here are the
physical ones, for which the model above is exact.)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from partfeeder.errors import InvalidDesign, InvalidInput, NoDesignExists
from partfeeder.geometry.part import Part
from partfeeder.mechanics.fence import (
    HALF_PI,
    SIDES,
    ExitAngle,
    exit_angle_of,
    fence_angle,
    reorientation,
    side_offset,
)
from partfeeder.mechanics.fence import check_side as _check_side
from partfeeder.mechanics.push import push_function
from partfeeder.mechanics.steps import StepFunction
from partfeeder.planning import ShiftResponse, TransferSystem, Transition
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "SIDES",
    "ExitAngle",
    "MEASURED_EXIT_ANGLES",
    "exit_angle_of",
    "exit_angles_of",
    "FenceModel",
    "reorientation",
    "fence_angle",
    "side_offset",
    "fence_functions",
    "fence_system",
    "basin_boundaries",
]

#: the exit angles pymunk measures for the layout's tractrix tips (radians,
#: ccw from downstream; docs/layout.md "Exit direction for the planner"): the
#: part leaves a left tip turned ccw, a right tip turned cw, by about 0.004
MEASURED_EXIT_ANGLES: tuple[float, float] = (0.004, -0.004)


def _normalise_exit(value: object, error: type[Exception]) -> ExitAngle:
    """A float, a ``(left, right)`` pair or a ``{"left", "right"}`` mapping as
    an :data:`ExitAngle` (a pair with equal entries stays a pair)."""
    try:
        if isinstance(value, dict):
            pair = (float(value["left"]), float(value["right"]))
        elif isinstance(value, tuple | list):
            if len(value) != 2:
                raise ValueError("needs two values, (left, right)")
            pair = (float(value[0]), float(value[1]))
        else:
            v = float(value)  # type: ignore[arg-type]
            if not math.isfinite(v):
                raise ValueError("not finite")
            return v
    except (KeyError, TypeError, ValueError) as exc:
        raise error(f"exit_angle must be a number or (left, right) numbers: {exc}") from exc
    if not all(math.isfinite(x) for x in pair):
        raise error("exit_angle must be finite")
    return pair


def exit_angles_of(data: dict[str, object]) -> ExitAngle:
    """The exit angle of a saved ``fence-design@1`` object: its
    ``exit_angle`` field, a number or ``{"left": .., "right": ..}``
    (missing or null: 0, the spec's ideal tip).

    Raises
    ------
    InvalidDesign
        If the field is neither.

    Examples
    --------
    >>> exit_angles_of({"exit_angle": {"left": 0.004, "right": -0.004}})
    (0.004, -0.004)
    >>> exit_angles_of({})
    0.0
    """
    v = data.get("exit_angle")
    return 0.0 if v is None else _normalise_exit(v, InvalidDesign)


def exit_angle_json(exit_angle: ExitAngle) -> float | dict[str, float]:
    """The JSON form of an exit angle (inverse of :func:`exit_angles_of`)."""
    if isinstance(exit_angle, tuple | list):
        return {"left": float(exit_angle[0]), "right": float(exit_angle[1])}
    return float(exit_angle)


@dataclass(frozen=True)
class FenceModel:
    """Physical parameters of a fence design problem.

    Attributes
    ----------
    friction : float
        Coulomb coefficient ``mu`` between part and fences (0: frictionless).
    min_angle, max_angle : float
        Bounds on ``|fence angle|`` (radians); the admissible range is the open
        interval ``(max(min_angle, arctan mu), min(max_angle, pi/2))``.
    angles : tuple of float, optional
        Modular fences (spec 3.7): the only available fence angles, signed
        (negative: left fence, positive: right fence).
    exit_angle : float or (float, float)
        Direction of the part's stable edge as it leaves a fence tip, radians
        ccw from the belt direction (0: the spec's ideal tip); one value for
        both sides or ``(left, right)`` (a ``{"left", "right"}`` mapping is
        converted), e.g. :data:`MEASURED_EXIT_ANGLES`.
    tip_exit_angle : float or (float, float), optional
        The direction the layout's fence tips are *built* to end along
        (radians ccw from downstream, per side like ``exit_angle``); default
        ``None``: along ``exit_angle`` (docs/formats.md).  Set it when
        ``exit_angle`` is a measured residual of tips built otherwise: the
        measured values of ideal tips are ``exit_angle=MEASURED_EXIT_ANGLES,
        tip_exit_angle=0.0``.

    Examples
    --------
    >>> lo, hi = FenceModel(friction=0.5).angle_range("left")
    >>> round(lo, 4), round(hi, 4)
    (-1.5708, -0.4636)
    >>> FenceModel(exit_angle={"left": 0.004, "right": -0.004}).exit_angle_of("right")
    -0.004
    """

    friction: float = 0.0
    min_angle: float = 0.0
    max_angle: float = HALF_PI
    angles: tuple[float, ...] | None = None
    exit_angle: ExitAngle = 0.0
    tip_exit_angle: ExitAngle | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "exit_angle", _normalise_exit(self.exit_angle, InvalidInput))
        if self.tip_exit_angle is not None:
            tip = _normalise_exit(self.tip_exit_angle, InvalidInput)
            object.__setattr__(self, "tip_exit_angle", tip)
            if any(abs(exit_angle_of(tip, s)) >= HALF_PI for s in SIDES):
                raise InvalidInput("tip_exit_angle must lie in (-90°, 90°)")
        for name in ("friction", "min_angle", "max_angle"):
            if not math.isfinite(getattr(self, name)):
                raise InvalidInput(f"{name} must be a finite number")
        if self.friction < 0:
            raise InvalidInput(f"friction coefficient must be >= 0, not {self.friction:g}")
        if self.min_angle < 0 or self.max_angle <= 0:
            raise InvalidInput("fence angle bounds must be positive")
        if any(abs(self.exit_angle_of(s)) >= HALF_PI for s in SIDES):
            raise InvalidInput("exit_angle must lie in (-90°, 90°)")
        if self.angles is not None:
            for a in self.angles:
                if not math.isfinite(a) or not 0 < abs(a) < HALF_PI:
                    raise InvalidInput(
                        f"modular fence angle {math.degrees(a):g}° is not in (-90°, 0) or (0, 90°)"
                    )

    def exit_angle_of(self, side: str) -> float:
        """The exit angle after a fence on ``side`` (radians)."""
        return exit_angle_of(self.exit_angle, side)

    @property
    def tip_exit(self) -> ExitAngle:
        """The direction the tips are built along: ``tip_exit_angle``, or
        ``exit_angle`` when that is not set."""
        return self.exit_angle if self.tip_exit_angle is None else self.tip_exit_angle

    @property
    def friction_angle(self) -> float:
        """``arctan(mu)``, the half-angle of the friction cone."""
        return math.atan(self.friction)

    def magnitude_range(self) -> tuple[float, float]:
        """Open interval of admissible ``|fence angle|``.

        Raises
        ------
        NoDesignExists
            If the interval is empty (too much friction for the bounds).
        """
        lo = max(self.min_angle, self.friction_angle)
        hi = min(self.max_angle, HALF_PI)
        if not lo < hi:
            why = (f"friction mu={self.friction:g} needs |fence angle| > "
                   f"{math.degrees(self.friction_angle):.2f}°")
            raise NoDesignExists(
                f"no fence design exists: no fence angle is admissible: {why} and the bounds allow "
                f"[{math.degrees(self.min_angle):.2f}°, {math.degrees(self.max_angle):.2f}°]"
            )
        return lo, hi

    def angle_range(self, side: str) -> tuple[float, float]:
        """Open interval of admissible (signed) fence angles on ``side``."""
        memo = self.__dict__.get("_ranges")
        if memo is not None and side in memo:
            return memo[side]  # type: ignore[no-any-return]
        _check_side(side)
        lo, hi = self.magnitude_range()
        out = (-hi, -lo) if side == "left" else (lo, hi)
        if memo is None:  # the model is immutable: keep what it computed
            memo = {}
            object.__setattr__(self, "_ranges", memo)
        memo[side] = out
        return out

    def admissible(self, side: str, angle: float) -> bool:
        """Whether a fence of ``angle`` may be mounted on ``side``."""
        lo, hi = self.angle_range(side)
        return lo < angle < hi

    def modular_angles(self, side: str) -> tuple[float, ...] | None:
        """The modular angles usable on ``side`` (``None``: any angle)."""
        if self.angles is None:
            return None
        return tuple(sorted(a for a in set(self.angles) if self.admissible(side, a)))

    @classmethod
    def default(cls) -> FenceModel:
        """The frictionless ideal of spec 3.1 (``FenceModel()``), one shared
        instance (the model is immutable; what it computes is kept on it)."""
        global _DEFAULT_MODEL
        if _DEFAULT_MODEL is None:
            _DEFAULT_MODEL = cls()
        return _DEFAULT_MODEL

    def transitions(self) -> tuple[Transition, ...]:
        """The four transitions of spec Fig. 3.2(b) under this model (computed
        once per model: it is immutable)."""
        hit = self.__dict__.get("_transitions")
        if hit is None:
            hit = self._transitions()
            object.__setattr__(self, "_transitions", hit)
        return hit  # type: ignore[no-any-return]

    def _transitions(self) -> tuple[Transition, ...]:
        out = []
        for src in SIDES:
            for dst in SIDES:
                lo, hi = self.angle_range(dst)
                mod = self.modular_angles(dst)
                angs = None if mod is None else tuple(
                    reorientation(src, a, self.exit_angle) for a in mod)
                out.append(Transition(src, dst, reorientation(src, lo, self.exit_angle),
                                      reorientation(src, hi, self.exit_angle), angs))
        return tuple(out)

    def describe(self) -> str:
        """The constraints in words, for messages."""
        lo, hi = self.magnitude_range()
        parts = [f"friction mu={self.friction:g}",
                 f"|fence angle| in ({math.degrees(lo):.2f}°, {math.degrees(hi):.2f}°)"]
        if self.angles is not None:
            parts.append("modular angles " + ", ".join(f"{math.degrees(a):g}°"
                                                      for a in sorted(self.angles)))
        return ", ".join(parts)

    def first_angle(self, side: str) -> float:
        """Angle of a first fence (it meets an unknown orientation, so only the
        layout cares): the middle of the admissible range, or the modular
        angle closest to it."""
        lo, hi = self.angle_range(side)
        mid = 0.5 * (lo + hi)
        mod = self.modular_angles(side)
        if mod is None:
            return mid
        if not mod:
            raise NoDesignExists(f"no modular fence angle is admissible on the {side} side")
        return min(mod, key=lambda a: abs(a - mid))


_DEFAULT_MODEL: FenceModel | None = None


def _reduce(f: StepFunction, q: int, tol: Tolerance) -> StepFunction:
    """``f`` restricted to one of ``q`` periods (as in ``feeders.jaw.quotient``)."""
    if q == 1:
        return f
    m = f.n_stable // q
    return StepFunction.from_steps(f.stable[:m], f.lower[:m], circumference=f.circumference / q,
                                   tol=tol, merge=False)


#: the last few parts' fence functions: the design and its verification (and
#: the trade-off's candidates) ask for the same ones.  Parts and step functions
#: are frozen; the part itself is kept in the entry, so its ``id`` stays valid.
_FUNCTIONS: dict[tuple[int, float, Tolerance], tuple[Part, dict[str, StepFunction]]] = {}
_FUNCTIONS_SIZE = 8


def fence_functions(
    part: Part, friction: float = 0.0, tol: Tolerance = DEFAULT_TOLERANCE
) -> dict[str, StepFunction]:
    """The push function of a left and of a right fence (full circle), in
    contact directions of the fence (module docstring, friction).  The last
    few parts' functions are remembered.

    Raises
    ------
    NoDesignExists
        If with this much friction the part has no stable edge on a fence: the
        contact force is so far from the normal that every edge rolls over
        (the model says the part never settles; spec 3.6 warns that fences
        with friction cannot orient every part).
    """
    key = (id(part), float(friction), tol)
    hit = _FUNCTIONS.get(key)
    if hit is not None and hit[0] is part:
        return dict(hit[1])
    out: dict[str, StepFunction] = {}
    for side in SIDES:
        off = side_offset(side, friction)
        if out and off == 0.0:
            # no friction: both sides push along the normal (offsets 0 and -0,
            # the same function to the bit), one function for both
            out[side] = out["left"]
            continue
        try:
            out[side] = push_function(part, tol, offset=off)
        except (ValueError, AssertionError) as exc:  # no maximum / no stable edge left
            raise NoDesignExists(
                f"with friction mu={friction:g} part {part.name!r} has no stable edge on a {side} "
                "fence (every edge rolls over), so no fence design exists") from exc
    if len(_FUNCTIONS) >= _FUNCTIONS_SIZE:
        _FUNCTIONS.pop(next(iter(_FUNCTIONS)))
    _FUNCTIONS[key] = (part, out)
    return dict(out)


def basin_boundaries(functions: Sequence[StepFunction], narrow: float) -> np.ndarray:
    """The sorted distinct step boundaries (unstable equilibria) of the given
    push functions, each with its steps narrower than ``narrow`` removed
    (:meth:`~partfeeder.mechanics.steps.StepFunction.without_narrow_steps`):
    where a verification starts its basins.  A function given twice (one
    object for both frictionless sides) is read once.

    Examples
    --------
    >>> f = StepFunction.from_steps([1.0, 4.0], [-1.0, 2.5])
    >>> basin_boundaries([f, f], 1e-7).tolist() == sorted(f.unstable.tolist())
    True
    """
    reduced = [f.without_narrow_steps(narrow)[0] for f in {id(f): f for f in functions}.values()]
    if sum(g.n_stable for g in reduced) <= 64:
        # Python floats (``%`` is numpy's ``mod``): the same sorted set as below
        return np.array(sorted({x % g.circumference for g in reduced for x in g.lower.tolist()}),
                        dtype=np.float64)
    return np.unique(np.concatenate([g.unstable for g in reduced]))


def merge_angles(
    groups: Sequence[Any], circumference: float, tol: Tolerance = DEFAULT_TOLERANCE
) -> np.ndarray:
    """The sorted union of groups of angles on a circle, with angles closer
    than ``tol.angle`` (cyclically) counted once: the states of both sides.

    Examples
    --------
    >>> merge_angles([[0.5, 2.0], [0.5 + 1e-12, 3.0]], 2 * math.pi).tolist()
    [0.5, 2.0, 3.0]
    """
    C = float(circumference)
    # Python floats (``%`` is numpy's ``mod`` on floats): the same sorted values
    allpos = sorted(x % C for g in groups for x in np.asarray(g, dtype=float).tolist())
    keep = [allpos[0]]
    for x in allpos[1:]:
        if x - keep[-1] > tol.angle:
            keep.append(x)
    if len(keep) > 1 and keep[0] + circumference - keep[-1] <= tol.angle:
        keep.pop()
    return np.array(keep)


def fence_system(
    part: Part, model: FenceModel | None = None, tol: Tolerance = DEFAULT_TOLERANCE,
    *, narrow: float = 0.0,
) -> TransferSystem:
    """Conveyor fences as a transfer system (spec 3.1-3.2, 3.6-3.7).

    Modes ``("left", "right")``; states are the stable orientations of either
    side's push function on the quotient circle (one period of both; with no
    friction both sides share one function and this is the jaw's quotient);
    each side's :class:`~partfeeder.planning.ShiftResponse` maps into its own
    stable set; transitions from :meth:`FenceModel.transitions`.  On a quotient
    circle shorter than a transition interval the interval simply covers every
    residue: the planners take reorientations modulo the circumference and keep
    the true lift (inside the interval), so fence angles stay physical.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> s = fence_system(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))
    >>> s.modes, s.m, s.symmetry, [round(t.lo, 4) for t in s.transitions]
    (('left', 'right'), 2, 2, [0.0, 1.5708, -3.1416, -1.5708])
    """
    model = model or FenceModel.default()
    model.magnitude_range()  # raises NoDesignExists when no angle is admissible
    key = (id(part), id(model), tol, float(narrow))
    hit = _SYSTEMS.get(key)
    if hit is not None and hit[0] is part and hit[1] is model:
        return hit[2]
    system = _fence_system(part, model, tol, narrow)
    if len(_SYSTEMS) >= _SYSTEMS_SIZE:
        _SYSTEMS.pop(next(iter(_SYSTEMS)))
    _SYSTEMS[key] = (part, model, system)
    return system


#: the last few fence systems (:func:`fence_system`), by part, model (both
#: kept in the entry, so their ``id`` stays valid), tolerance and ``narrow``:
#: the shortest design, the trade-off and the near-symmetry check ask for the
#: same ones.  Parts, models and systems are frozen.
_SYSTEMS: dict[tuple[int, int, Tolerance, float], tuple[Part, FenceModel, TransferSystem]] = {}
_SYSTEMS_SIZE = 8


def _fence_system(part: Part, model: FenceModel, tol: Tolerance,
                  narrow: float) -> TransferSystem:
    """:func:`fence_system`, computed."""
    fs = fence_functions(part, model.friction, tol)
    if narrow > 0:  # near-symmetric parts: features narrower than this removed
        fs = {side: f.without_narrow_steps(narrow)[0] for side, f in fs.items()}
    # without friction both sides have the same function (one object): its
    # symmetry, quotient and response are computed once and shared
    distinct = {id(f): f for f in fs.values()}
    q = math.gcd(*(f.symmetry_order(tol) for f in distinct.values()))
    reduced = {k: _reduce(f, q, tol) for k, f in distinct.items()}
    fq = {side: reduced[id(f)] for side, f in fs.items()}
    C = fq["left"].circumference
    pos = merge_angles([f.stable for f in reduced.values()], C, tol)
    shared = {k: ShiftResponse.of(f, pos) for k, f in reduced.items()}
    responses = {side: shared[id(f)] for side, f in fs.items()}
    initial_sets: dict[str, tuple[int, ...]] = {}
    for side in SIDES:
        if model.modular_angles(side) == ():
            initial_sets[side] = ()  # no modular fence for this side: never used
        elif model.friction > 0:
            initial_sets[side] = tuple(int(x) for x in responses[side].state_of_step)
    return TransferSystem(
        positions=pos,
        circumference=float(C),
        modes=SIDES,
        responses=responses,
        transitions=model.transitions(),
        symmetry=q,
        name="fence",
        initial_sets=initial_sets,
    )

