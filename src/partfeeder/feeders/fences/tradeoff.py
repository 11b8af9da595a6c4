"""The fence design to build: the trade-off a practitioner makes, checked in physics.

Spec 3.2-3.3 compute a *shortest* fence design and pick the midpoint of each
admissible interval; spec 3.8 notes that quality requirements (steep and
shallow fences, cascades of fences on one side that need a wide belt) can be
added to the same graph.  A shortest design is often not the one to build:
its smallest margin (how far a fence angle may be off and still act as
planned) can be a fraction of a degree, and physics leaves the quasi-static
model within about a degree of an unstable equilibrium (docs/validation.md).
This module designs over the same transfer system
(:func:`~partfeeder.feeders.fences.model.fence_system`, spec Theorem 3.5) with
the objectives traded off when a feeder is built:

- the number of fences;
- the smallest margin (the DP below maximises it, leximin, spec 3.2's edge
  intervals);
- fence angles within practical bounds (:func:`practical_model`), and with
  friction a clearance above the friction angle ``arctan mu`` (spec 3.6);
- belt width and length of the built layout
  (:func:`~partfeeder.feeders.fences.layout.layout_fences`): the number of
  same-side successions drives the width, because every further fence on the
  same side must reach past the part's band after the previous tip.

:func:`candidate_designs` returns, for each number of fences from the
shortest up to ``max_extra`` more, the most robust design and the narrowest
design whose margins all reach the floor; :func:`recommend` orders them
(:func:`order`: margin floor first, then a width tier -- compact, within
:data:`WIDTH_SLACK` of the narrowest, the rest --, then fewest fences, then
the narrowest belt), runs each in the pymunk belt
(:func:`~partfeeder.physics.conveyor.run_trials`, seeded) until one passes,
and reports the Pareto table.  A design that fails physics is never
recommended.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from partfeeder.errors import InvalidInput, NoDesignExists
from partfeeder.feeders.fences.design import FenceDesign, design_fences, fences_from_plan
from partfeeder.feeders.fences.model import FenceModel, fence_system
from partfeeder.geometry.part import Part
from partfeeder.planning import Plan, TransferSystem, find_plan
from partfeeder.planning.robust import longest_run as _longest_run
from partfeeder.tolerance import DEFAULT_TOLERANCE, ROUNDING, Tolerance

__all__ = [
    "DEFAULT_MIN_ANGLE",
    "DEFAULT_MAX_ANGLE",
    "FRICTION_CLEARANCE",
    "DEFAULT_MIN_MARGIN",
    "COMPACT_WIDTH",
    "WIDTH_SLACK",
    "MAX_WIDTH",
    "PHYSICS_TRIALS",
    "PASS_RATE",
    "MAX_EXTRA",
    "TRADEOFF_MAX_STATES",
    "practical_model",
    "layered_plan",
    "Candidate",
    "PhysicsCheck",
    "Recommendation",
    "candidate_designs",
    "physics_check",
    "recommend",
    "design_to_build",
    "tradeoff_table_rows",
]

#: smallest ``|fence angle|`` by default (radians).  A frictionless part slides
#: along a fence at ``sin|angle|`` of the belt speed: at 10° it still moves off
#: at 17% of the belt speed; closer to 0° the fence stands almost across the
#: belt, parts dwell on it (a stream piles up) and a fence friction above
#: ``tan|angle|`` (0.18 at 10°) stalls them (spec 3.6).
DEFAULT_MIN_ANGLE = math.radians(10.0)
#: largest ``|fence angle|`` by default: the fence pushes the part at
#: ``cos|angle|`` of the belt speed, 17% at 80°, and the face needed to push it
#: a settling distance grows like ``1/cos|angle|`` (5.8x at 80°, 11x at 85°):
#: steeper fences make long, slow belts.  The symmetric bounds keep both
#: components of the part's motion on a fence at 17% of the belt speed or more.
DEFAULT_MAX_ANGLE = math.radians(80.0)
#: with friction, ``|fence angle|`` at least ``arctan mu`` plus this: the part
#: slides along the fence at ``sin(|angle| - arctan mu) / cos(arctan mu)`` of
#: the belt speed, 18% at 10° of clearance, and an error of 0.1 in mu moves
#: the friction angle by up to 5.7°.
FRICTION_CLEARANCE = math.radians(10.0)
#: the physical floor for every margin (radians).  Quasi-static pushing and
#: pymunk disagree only when a fence meets the part within about 0.8° of an
#: unstable equilibrium (docs/validation.md); the tractrix tips leave the edge
#: up to about 0.25° off the belt direction; fences are mounted to about
#: ±0.5°; 2.5° covers their sum with a reserve for the part's own tolerances.
DEFAULT_MIN_MARGIN = math.radians(2.5)
#: belts wider than this many part diameters are used only when no design
#: within ``MAX_EXTRA`` more fences is narrower (the output then says so)
COMPACT_WIDTH = 5.0
#: when no design is compact, designs whose belt is at most this many part
#: diameters wider than the narrowest (and at most :data:`MAX_WIDTH`) count as
#: equally narrow, and the fewest fences among them wins: taking the narrowest
#: belt at any cost once added two fences (and 21 diameters of belt length)
#: to save half a diameter of width (the demo bracket at mu = 0.3)
WIDTH_SLACK = 1.0
#: belts wider than this many part diameters are taken only when no design on
#: the trade-off is narrower
MAX_WIDTH = 8.0
#: pymunk traversals per design before it is printed (the environment variable
#: ``PARTFEEDER_FENCE_PHYSICS_TRIALS`` changes the default: the test suite
#: sets it low, since every CLI call would otherwise run the belt 24 times)
PHYSICS_TRIALS = int(os.environ.get("PARTFEEDER_FENCE_PHYSICS_TRIALS", "24"))
#: a design passes physics when at least this fraction of traversals ends in
#: the predicted orientation (24 trials: at most one failure)
PASS_RATE = 0.95
#: designs with up to this many fences more than the shortest are considered
MAX_EXTRA = 4
#: at most this many designs of the trade-off are run in physics
MAX_PHYSICS_TRIES = 6
#: after a design fails physics, the next designs tried have every margin at
#: least this much (radians) above its smallest margin: physics and the
#: quasi-static model part within about 0.8° of an unstable equilibrium
#: (docs/validation.md), and the designs next in line often share the failing
#: fence (a compact design with one more fence prepended)
FAILED_MARGIN_STEP = math.radians(1.0)
#: the trade-off's layered programme runs on systems of at most this many
#: states: its layers hold up to ``2 m^2`` interval nodes with ``O(m)`` edges
#: each, for up to ``k + 4`` layers (a random 20-gon, m = 3-18: 0.1 s; a
#: near-regular 32-gon, m = 33: 2.4 s; 48-gon: 9.3 s; a 300-gon: hours).
#: Above it the shortest design (spec 3.3, O(k m log m)) is the only
#: candidate, and the recommendation says so.
TRADEOFF_MAX_STATES = 40


def practical_model(
    friction: float = 0.0,
    *,
    min_angle: float | None = None,
    max_angle: float | None = None,
    angles: tuple[float, ...] | None = None,
    exit_angle: Any = 0.0,
    tip_exit_angle: Any = None,
) -> FenceModel:
    """A :class:`FenceModel` with the practical default angle bounds.

    ``min_angle`` defaults to ``max(DEFAULT_MIN_ANGLE, arctan(mu) +
    FRICTION_CLEARANCE)`` and ``max_angle`` to :data:`DEFAULT_MAX_ANGLE`
    (radians); given values are kept as they are (the user's bounds).

    Examples
    --------
    >>> m = practical_model(0.3)
    >>> round(math.degrees(m.min_angle), 2), round(math.degrees(m.max_angle), 1)
    (26.7, 80.0)
    >>> round(math.degrees(practical_model().min_angle), 1)
    10.0
    """
    if not (math.isfinite(friction) and friction >= 0):
        raise InvalidInput(f"friction must be a number >= 0, not {friction}")
    lo = (max(DEFAULT_MIN_ANGLE, math.atan(friction) + FRICTION_CLEARANCE)
          if min_angle is None else float(min_angle))
    hi = DEFAULT_MAX_ANGLE if max_angle is None else float(max_angle)
    return FenceModel(friction=friction, min_angle=lo, max_angle=hi, angles=angles,
                      exit_angle=exit_angle, tip_exit_angle=tip_exit_angle)




def layered_plan(
    system: TransferSystem,
    length: int,
    *,
    floor: float = 0.0,
    narrow: bool = False,
    max_run: int | None = None,
    tol: Tolerance = DEFAULT_TOLERANCE,
    _cache: dict[Any, list[Any]] | None = None,
) -> Plan | None:
    """A plan of exactly ``length`` actions over a monotonic system, best by
    (same-mode successions, leximin margins), every margin at least ``floor``.

    The robust option of the one planner,
    :func:`partfeeder.planning.find_plan` (``robust_plan``: a layered dynamic
    programme over the interval nodes of spec 3.2 whose edges are the
    admissible reorientation cells).  ``narrow``: fewest same-side
    successions first, then leximin-largest margins (``same_mode="fewest"``);
    else leximin first, fewer successions on ties (the most robust plan).
    ``max_run`` bounds consecutive actions of one mode (checked on the
    result; ``None`` if the best violates it).

    Returns ``None`` when no plan of that length meets the floor.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> sq = Part.from_vertices([[0, 0], [4, 0], [4, 1], [1, 2], [0, 1]])
    >>> sysm = fence_system(sq, practical_model())
    >>> p = layered_plan(sysm, 4, floor=math.radians(2.5), narrow=True)
    >>> p is not None and p.min_margin >= math.radians(2.5)
    True
    """
    del _cache  # the planner caches the edges per system
    if length < 1:
        return None
    try:
        return find_plan(system, tol=tol, length=length, min_margin=floor,
                         same_mode="fewest" if narrow else "tie-break", max_same_mode=max_run)
    except NoDesignExists:
        return None


def _successions(sides: Sequence[str]) -> int:
    return sum(a == b for a, b in zip(sides[:-1], sides[1:], strict=False))


_UNSET: Any = object()


@dataclass(eq=False)
class Candidate:
    """One design on the trade-off, laid out on demand.

    Attributes
    ----------
    design : FenceDesign
    label : str
        How it was found: ``"shortest"``, ``"most robust"``, ``"narrowest"``
        (fewest same-side successions with every margin at the floor), or an
        explicit choice.
    min_margin : float
        Smallest margin (radians; ``inf`` for a one-fence design).
    friction_clearance : float or None
        Smallest ``|angle| - arctan mu`` over the fences (``None`` without
        friction).
    diameter : float
        The part's diameter (belt sizes are also reported in diameters).
    note : str or None
        Why the design does not fit the requested belt (then ``fits`` is
        false).
    widths : LayoutWidths or None
        The first stage of its layout
        (:func:`~partfeeder.feeders.fences.layout.layout_widths`: the belt
        width, exactly that of the layout), ``None`` if it does not fit.
    layout : BeltLayout or None
        The belt layout (placed when first asked for: the ranking needs only
        the widths, and the belt length only to break ties of width);
        ``None`` if the design does not fit a requested belt width.
    """

    design: FenceDesign
    label: str
    min_margin: float
    friction_clearance: float | None
    diameter: float
    note: str | None = None
    widths: Any = None
    _layout: Any = field(default=_UNSET, repr=False)
    _floor: float | None = field(default=None, repr=False)
    _length: float | None = field(default=None, repr=False)

    @property
    def fits(self) -> bool:
        """Whether the design fits the belt (has a layout)."""
        return self.widths is not None

    @property
    def laid_out(self) -> bool:
        """Whether the layout has been placed, or its belt length asked for
        (or the design does not fit)."""
        return self._layout is not _UNSET or self._length is not None or self.widths is None

    @property
    def layout(self) -> Any:
        if self._layout is _UNSET:
            self._layout = None if self.widths is None else self.widths.place()
        return self._layout

    @property
    def n_fences(self) -> int:
        return self.design.length

    @property
    def belt_width(self) -> float:
        return math.inf if self.widths is None else float(self.widths.belt_width)

    @property
    def min_belt_width(self) -> float:
        return math.inf if self.widths is None else float(self.widths.min_belt_width)

    @property
    def belt_length(self) -> float:
        """The belt length of the layout: certified without placing it when
        that can be done exactly
        (:meth:`~partfeeder.feeders.fences.layout.LayoutWidths.unplaced_belt_length`),
        else from the placed layout."""
        if self.widths is None:
            return math.inf
        if self._length is None:
            got = None if self._layout is not _UNSET else self.widths.unplaced_belt_length()
            self._length = float(self.layout.belt_length) if got is None else got
        return self._length

    @property
    def belt_length_floor(self) -> float:
        """A lower bound on :attr:`belt_length` that places no fence
        (:meth:`~partfeeder.feeders.fences.layout.LayoutWidths.belt_length_floor`)."""
        if self.widths is None:
            return math.inf
        if self._floor is None:
            self._floor = float(self.widths.belt_length_floor())
        return self._floor

    @property
    def width_diameters(self) -> float:
        return self.min_belt_width / self.diameter

    def row(self) -> dict[str, Any]:
        """The trade-off table row (JSON; lengths in part units, angles in radians)."""
        d = self.design
        fits = self.fits
        return {
            "label": self.label,
            "n_fences": d.length,
            "sides": [f.side for f in d.fences],
            "angles": [f.angle for f in d.fences],
            "min_margin": None if math.isinf(self.min_margin) else self.min_margin,
            "friction_clearance": self.friction_clearance,
            "same_side_successions": _successions([f.side for f in d.fences]),
            "belt_width": self.belt_width if fits else None,
            "min_belt_width": self.min_belt_width if fits else None,
            "belt_length": self.belt_length if fits else None,
            "belt_width_diameters": self.width_diameters if fits else None,
            "belt_length_diameters": self.belt_length / self.diameter if fits else None,
            "note": self.note,
        }


def _widths(design: FenceDesign, belt_width: float | None) -> Any:
    """The first stage of the design's belt layout: the checks and arguments
    of :func:`~partfeeder.feeders.fences.design.belt_layout`, without placing
    the fences along the belt."""
    from partfeeder.feeders.fences.layout import COMPACT_FACE_RESERVE, layout_widths

    if belt_width is not None:
        from partfeeder.limits import LIMITS

        diam = 2.0 * design.part.scale
        LIMITS.check_float("--belt-width", belt_width, 0.0, LIMITS.belt_width * diam,
                           open_lo=True)
    return layout_widths(design.part, design.sides, belt_width=belt_width,
                         exit_angle=design.model.tip_exit,
                         possible=[f.possible for f in design.fences], period=design.period,
                         face_reserve=COMPACT_FACE_RESERVE)


def _candidate(design: FenceDesign, label: str, belt_width: float | None) -> Candidate:
    from partfeeder.feeders.fences.layout import part_widths

    diam = part_widths(design.part)[2]
    note = None
    try:
        widths = _widths(design, belt_width)
    except InvalidInput as exc:
        widths, note = None, str(exc)
    mm = design.plan.min_margin if design.length > 1 else math.inf
    fr = design.model.friction_angle
    clear = (min(abs(f.angle) for f in design.fences) - fr) if design.model.friction > 0 else None
    return Candidate(design, label, float(mm), clear, float(diam), note, widths)


def _design(part: Part, model: FenceModel, system: TransferSystem, plan: Plan,
            name: str) -> FenceDesign:
    return FenceDesign(part, model, system, plan, fences_from_plan(plan, model), name)


def candidate_designs(
    part: Part,
    model: FenceModel,
    *,
    floor: float = DEFAULT_MIN_MARGIN,
    max_extra: int = MAX_EXTRA,
    max_run: int | None = None,
    belt_width: float | None = None,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> list[Candidate]:
    """The designs on the trade-off, laid out (spec 3.2, 3.8).

    For each number of fences ``n`` from the shortest design's ``k`` to ``k
    + max_extra``: the most robust design of ``n`` fences and the design of
    ``n`` fences with the fewest same-side successions among those whose
    every margin reaches ``floor`` (the narrowest belt, found by
    :func:`layered_plan`), plus the shortest design itself.  Duplicates are
    dropped.  The search stops one length after the first design that
    reaches the floor with a compact belt (:data:`COMPACT_WIDTH`).  Systems
    of more than :data:`TRADEOFF_MAX_STATES` states get the shortest design
    only.

    Raises
    ------
    NoDesignExists
        If no fence design exists under ``model``.
    """
    system = fence_system(part, model, tol)
    shortest = design_fences(part, model, tol=tol)
    k = shortest.length
    out = [_candidate(shortest, "shortest", belt_width)]
    seen = {_signature(shortest)}
    if max_run is not None:
        try:
            capped = design_fences(part, model, max_same_side=max_run, tol=tol)
        except NoDesignExists:
            capped = None
        if capped is not None and _signature(capped) not in seen:
            seen.add(_signature(capped))
            out.append(_candidate(capped, f"shortest, at most {max_run} per side", belt_width))
    if system.m > TRADEOFF_MAX_STATES:
        return out
    stop_at: int | None = None
    searches = _searches(system, floor, k + max_extra, tol)
    for n in range(k, k + max_extra + 1):
        if stop_at is not None and n > stop_at:
            break
        for narrow, fl, label in ((False, 0.0, "most robust"), (True, floor, "narrowest")):
            plan = _layered(searches, system, n, fl, narrow, max_run, tol)
            if plan is None:
                continue
            d = _design(part, model, system, plan, label.replace(" ", "-"))
            sig = _signature(d)
            if sig in seen:
                continue
            seen.add(sig)
            c = _candidate(d, label, belt_width)
            out.append(c)
            if (stop_at is None and c.min_margin >= floor - tol.angle and c.fits
                    and c.width_diameters <= COMPACT_WIDTH):
                stop_at = n + 1
    return out


def _searches(system: TransferSystem, floor: float, longest: int,
              tol: Tolerance) -> dict[bool, Any] | None:
    """The two layered programmes of the trade-off (most robust: leximin, then
    fewest successions; narrowest: fewest successions at the floor), kept
    across the lengths (:class:`~partfeeder.planning.layered.RobustLayers`:
    the plans :func:`layered_plan` gives, from one pass); ``None`` for a
    system without interval nodes."""
    if not system.is_monotone:
        return None
    from partfeeder.planning.layered import RobustLayers

    return {False: RobustLayers(system, tol, same_mode="tie-break", max_length=longest),
            True: RobustLayers(system, tol, min_margin=floor, same_mode="fewest",
                               max_length=longest)}


def _layered(searches: dict[bool, Any] | None, system: TransferSystem, n: int, floor: float,
             narrow: bool, max_run: int | None, tol: Tolerance) -> Plan | None:
    """:func:`layered_plan` of ``n`` actions, from the kept layers."""
    if searches is None:
        return layered_plan(system, n, floor=floor, narrow=narrow, max_run=max_run, tol=tol)
    try:
        return searches[narrow].plan(n, max_same_mode=max_run)  # type: ignore[no-any-return]
    except NoDesignExists:
        return None


def _signature(d: FenceDesign) -> tuple[tuple[str, float], ...]:
    return tuple((f.side, round(f.angle, 9)) for f in d.fences)


def pareto(cands: Sequence[Candidate]) -> list[Candidate]:
    """The candidates not dominated in (fewer fences, larger smallest margin,
    narrower belt, shorter belt), sorted by number of fences then width."""
    ok = [c for c in cands if c.fits]

    def dominated(a: Candidate) -> bool:
        for b in ok:
            if b is a or not (b.n_fences <= a.n_fences and b.min_margin >= a.min_margin
                              and b.min_belt_width <= a.min_belt_width):
                continue  # b does not dominate a, whatever the belt lengths
            # a belt shorter than the floor of a's (a bound that needs no
            # placement) is shorter than a's: b dominates a, unplaced
            if b.belt_length < a.belt_length_floor:
                return True
            if b.belt_length <= a.belt_length and (
                    b.n_fences < a.n_fences or b.min_margin > a.min_margin
                    or b.min_belt_width < a.min_belt_width or b.belt_length < a.belt_length):
                return True
        return False

    return sorted((c for c in ok if not dominated(c)),
                  key=lambda c: (c.n_fences, c.min_belt_width, -c.min_margin))


def order(cands: Sequence[Candidate], floor: float, *, alternate: bool = False,
          tol: Tolerance = DEFAULT_TOLERANCE) -> list[Candidate]:
    """Candidates in the order they are offered.

    Every margin at the floor first; then the belt width in three tiers: a
    compact belt (at most :data:`COMPACT_WIDTH` diameters), else a belt at
    most :data:`WIDTH_SLACK` diameters wider than the narrowest non-compact
    design and at most :data:`MAX_WIDTH`, else the rest by width; within a
    tier (``alternate``: fewest same-side successions) fewest fences, then
    the narrowest belt, then the shortest belt, then the largest margin.
    Designs that do not fit the belt are left out.  Ranking fences before
    width inside a tier keeps the belt short: every fence adds about 8-12
    diameters of belt length (docs/layout.md)."""
    fit = [c for c in cands if c.fits]
    ok = [c for c in fit if c.min_margin >= floor - tol.angle] or fit
    wide = [c.width_diameters for c in ok if c.width_diameters > COMPACT_WIDTH + tol.length]
    slack = min(MAX_WIDTH, min(wide) + WIDTH_SLACK) if wide else math.inf

    def key(c: Candidate) -> tuple[Any, ...]:
        succ = _successions([f.side for f in c.design.fences])
        w = c.width_diameters
        tier = 0 if w <= COMPACT_WIDTH + tol.length else 1 if w <= slack + tol.length else 2
        return (c.min_margin < floor - tol.angle, tier, round(w, 9) if tier == 2 else 0,
                succ if alternate else 0, c.n_fences, round(c.min_belt_width, 9))

    # the belt length (which needs the placed layout) only breaks ties of
    # the key above: sorting each run of equal keys by it is sorting by the
    # whole key, and places only the layouts of tied designs
    out = sorted(fit, key=key)
    i = 0
    while i < len(out):
        j = i + 1
        while j < len(out) and key(out[j]) == key(out[i]):
            j += 1
        if j - i > 1:
            out[i:j] = sorted(out[i:j], key=lambda c: (round(c.belt_length, 9), -c.min_margin))
        i = j
    return out


@dataclass(frozen=True)
class PhysicsCheck:
    """Pymunk traversals of one laid-out design (:func:`physics_check`)."""

    trials: int
    successes: int
    seed: int
    mu_belt: float
    belt_speed: float
    engine: str
    confidence: float = 0.95

    @property
    def success_rate(self) -> float:
        return self.successes / self.trials if self.trials else math.nan

    @property
    def interval(self) -> tuple[float, float]:
        from partfeeder.stats import wilson_interval

        return wilson_interval(self.successes, self.trials, self.confidence)

    @property
    def passed(self) -> bool:
        return self.trials > 0 and self.success_rate >= PASS_RATE - ROUNDING

    def to_dict(self) -> dict[str, Any]:
        lo, hi = self.interval
        return {"engine": self.engine, "trials": self.trials, "successes": self.successes,
                "success_rate": self.success_rate, "interval": [lo, hi],
                "confidence": self.confidence, "pass_rate": PASS_RATE, "passed": self.passed,
                "seed": self.seed, "mu_belt": self.mu_belt, "belt_speed": self.belt_speed,
                "entry": "random rotation and position in the layout's entry zone"}

    def sentence(self) -> str:
        lo, hi = self.interval
        return (f"{self.successes}/{self.trials} pymunk traversals ({self.success_rate:.0%}, "
                f"{self.confidence:.0%} Wilson interval {lo:.0%}-{hi:.0%})")


def physics_check(design: FenceDesign, layout: Any, trials: int = PHYSICS_TRIALS,
                  seed: int = 0, *, mu_belt: float = 0.5,
                  belt_speed: float | None = None) -> PhysicsCheck:
    """Run the laid-out design ``trials`` times through the pymunk belt
    (:func:`~partfeeder.physics.conveyor.run_trials`: random rotation and
    position in the entry zone, seeded; part-fence friction the design's;
    belt speed and time step :func:`~partfeeder.physics.conveyor.scaled_speed`
    of the part's diameter unless ``belt_speed`` is given).

    Raises
    ------
    ImportError
        If pymunk is not installed.
    """
    import pymunk

    from partfeeder.feeders.fences.layout import part_widths
    from partfeeder.physics.conveyor import run_trials, scaled_speed

    v, dt = scaled_speed(part_widths(design.part)[2])
    if belt_speed is not None:
        v = float(belt_speed)
    r = run_trials(design.part, layout, trials, seed, expected=design.final_orientation,
                   period=design.period, mu_fence=design.model.friction, mu_belt=mu_belt,
                   belt_speed=v, dt=dt)
    belt_speed = v
    return PhysicsCheck(trials, int(r.ok.sum()), seed, mu_belt, belt_speed,
                        f"pymunk {pymunk.version}")


@dataclass(eq=False)
class Recommendation:
    """The result of :func:`recommend`."""

    chosen: Candidate
    physics: PhysicsCheck | None
    candidates: list[Candidate]
    floor: float
    tried: list[tuple[Candidate, PhysicsCheck]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    recommended: bool = True
    mode: str = "trade-off"
    #: the table covers every candidate (each laid out); else only those
    #: whose layout the ranking and the physics check placed
    full_table: bool = True

    def tradeoff_rows(self) -> list[dict[str, Any]]:
        """The Pareto rows (plus the chosen design if it is not on the front)."""
        pool = (self.candidates if self.full_table
                else [c for c in self.candidates if c.fits and c.laid_out])
        front = pareto(pool)
        if self.chosen not in front and self.chosen.fits:
            front.append(self.chosen)
        rows = []
        tried = {id(c): p for c, p in self.tried}
        for c in front:
            r = c.row()
            r["chosen"] = c is self.chosen
            p = tried.get(id(c))
            r["physics"] = None if p is None else {"trials": p.trials, "successes": p.successes,
                                                   "passed": p.passed}
            rows.append(r)
        return rows

    def json_fields(self) -> dict[str, Any]:
        """Fields added to the ``fence-design@1`` object."""
        return {
            "selection": self.mode,
            "min_margin_floor": self.floor,
            "recommended": self.recommended,
            "physics": None if self.physics is None else self.physics.to_dict(),
            "physics_tried": [{"label": c.label, "n_fences": c.n_fences,
                               **p.to_dict()} for c, p in self.tried],
            "tradeoff": self.tradeoff_rows(),
            "notes": list(self.notes),
            "belt_width_diameters": self.chosen.width_diameters,
            "belt_length_diameters": self.chosen.belt_length / self.chosen.diameter,
        }


def recommend(
    part: Part,
    model: FenceModel,
    *,
    floor: float = DEFAULT_MIN_MARGIN,
    belt_width: float | None = None,
    alternate: bool = False,
    max_same_side: int | None = None,
    explicit: FenceDesign | None = None,
    explicit_label: str = "shortest",
    physics_trials: int = PHYSICS_TRIALS,
    seed: int = 0,
    max_extra: int = MAX_EXTRA,
    progress: Callable[[str], None] | None = None,
    tol: Tolerance = DEFAULT_TOLERANCE,
    tradeoff_table: bool = True,
) -> Recommendation:
    """The fence design to build for ``part`` under ``model``.

    Parameters
    ----------
    part, model
        The part and the fence model (use :func:`practical_model` for the
        practical angle bounds).
    floor : float
        Every margin at least this (radians, :data:`DEFAULT_MIN_MARGIN`).
    belt_width : float, optional
        Lay out on this belt (designs that need more are left out).
    alternate : bool
        Fewest same-side successions first (spec 3.8's alternating designs).
    max_same_side : int, optional
        Only designs with at most this many consecutive fences on one side.
    explicit : FenceDesign, optional
        Check this design only (``--shortest``, ``--robust``, ...): it is
        laid out, run in physics and reported with the trade-off, but not
        replaced.
    physics_trials : int
        Pymunk traversals per design (0: no physics check); at most
        :data:`MAX_PHYSICS_TRIES` designs are run, in trade-off order, until
        one passes (:data:`PASS_RATE`); after a failure the trade-off is
        searched again with the floor :data:`FAILED_MARGIN_STEP` above the
        failed design's smallest margin.
    seed : int
        Seed of the physics runs.
    tradeoff_table : bool
        Lay out every candidate for the trade-off table (default); if false,
        only the designs the ranking and the physics check need are placed on
        the belt (the chosen design is the same: the ranking uses the exact
        belt widths, and belt lengths only to break ties of width) and the
        table lists those.

    Raises
    ------
    NoDesignExists
        If no design exists under the model, or none fits ``belt_width``.
    """
    if not (math.isfinite(floor) and floor >= 0):
        raise InvalidInput(f"the margin floor must be a number >= 0, not {floor}")
    if physics_trials < 0:
        raise InvalidInput(f"physics trials must be >= 0, not {physics_trials}")
    say = progress or (lambda _s: None)
    notes: list[str] = []
    cands = candidate_designs(part, model, floor=floor, max_extra=max_extra,
                              max_run=max_same_side, belt_width=belt_width, tol=tol)
    m = cands[0].design.system.m
    if m > TRADEOFF_MAX_STATES:
        notes.append(f"the part has {m} stable orientations on the belt: above "
                     f"{TRADEOFF_MAX_STATES} the trade-off's search over designs of more "
                     "fences is skipped (its cost grows like m^4), and the shortest design "
                     "is the candidate")
    if explicit is not None:
        ex = _candidate(explicit, explicit_label, belt_width)
        if not ex.fits:
            raise NoDesignExists(f"the {explicit_label} design does not fit: {ex.note}")
        cands = [ex, *[c for c in cands if _signature(c.design) != _signature(explicit)]]
        queue = [ex]
        mode = explicit_label
    else:
        queue = order(cands, floor, alternate=alternate, tol=tol)
        if max_same_side is not None:
            queue = [c for c in queue if _longest_run([f.side for f in c.design.fences])
                     <= max_same_side]
        if not queue:
            why = {c.note for c in cands if c.note}
            import re

            need = [float(g.group(1)) for n in why
                    if (g := re.search(r"too small: .* needs at least ([0-9.eE+-]+)", n))]
            if need and len(need) == len(why):  # every design is too wide for the belt
                raise NoDesignExists(
                    f"no fence design on the trade-off fits a belt {belt_width:g} {part.units} "
                    f"wide: the narrowest needs {min(need):.4g} {part.units} (--belt-width "
                    f"{math.ceil(min(need))} or more)")
            raise NoDesignExists("no fence design on the trade-off fits"
                                 + (f": {'; '.join(sorted(why))}" if why else ""))
        mode = "trade-off"
    first = queue[0]
    if explicit is None and first.min_margin < floor - tol.angle:
        best = max(c.min_margin for c in cands)
        what = ("the shortest design does not reach" if m > TRADEOFF_MAX_STATES else
                f"no design with up to {max_extra} fences more than the shortest reaches")
        notes.append(f"{what} the margin floor {math.degrees(floor):.2f}° (best "
                     f"{math.degrees(best):.2f}°)")
    tried: list[tuple[Candidate, PhysicsCheck]] = []
    chosen, phys, recommended = first, None, True
    if physics_trials > 0:
        try:
            pending = list(queue)
            budget = 1 if explicit is not None else MAX_PHYSICS_TRIES
            cur_floor = floor
            passed = False
            while pending and len(tried) < budget:
                c = pending.pop(0)
                say(f"pymunk: {c.label} design, {c.n_fences} fences")
                p = physics_check(c.design, c.layout, physics_trials, seed)
                tried.append((c, p))
                if p.passed:
                    chosen, phys, passed = c, p, True
                    break
                if explicit is None and math.isfinite(c.min_margin):
                    # its smallest margin did not hold in physics: the next design
                    # must clear it (the designs after it in the queue often share
                    # the failing fence, e.g. the same design with a fence prepended)
                    cur_floor = max(cur_floor, c.min_margin + FAILED_MARGIN_STEP)
                    seen = {_signature(x.design) for x in cands}
                    try:
                        more = candidate_designs(part, model, floor=cur_floor,
                                                 max_extra=max_extra, max_run=max_same_side,
                                                 belt_width=belt_width, tol=tol)
                    except NoDesignExists:
                        more = []
                    cands += [x for x in more if _signature(x.design) not in seen]
                    done = {id(x) for x, _ in tried}
                    pending = [x for x in order(cands, cur_floor, alternate=alternate, tol=tol)
                               if id(x) not in done and (max_same_side is None or _longest_run(
                                   [f.side for f in x.design.fences]) <= max_same_side)]
            if not passed:
                recommended = False
                chosen, phys = max(tried, key=lambda t: (t[1].successes, -t[0].n_fences))
                if explicit is not None:
                    notes.append(f"this {explicit_label} design FAILS physics: "
                                 f"{phys.sentence()}; the default design (no option) is checked "
                                 "in physics and passes or says why not")
                else:
                    notes.append(f"NO design on the trade-off passed physics: the best, "
                                 f"{chosen.n_fences} fences, reached {phys.sentence()}, below "
                                 f"{PASS_RATE:.0%}; this is not a design to build")
            if recommended and len(tried) > 1:
                notes.append("designs ahead on the trade-off failed physics: " + "; ".join(
                    f"{c.n_fences} fences ({c.label}) {p.successes}/{p.trials}"
                    for c, p in tried[:-1]))
        except ImportError as exc:
            notes.append(f"physics check not run ({exc}): install pymunk (a core dependency) "
                         "to check designs before building them")
    if chosen.width_diameters > COMPACT_WIDTH:
        narrow = min(c.width_diameters for c in cands if c.fits)
        notes.append(f"this request forces a wide belt: {chosen.width_diameters:.1f} part "
                     f"diameters (the narrowest design considered needs {narrow:.1f})")
    return Recommendation(chosen, phys, cands, floor, tried, notes, recommended, mode,
                          full_table=tradeoff_table)


def design_to_build(
    part: Part,
    model: FenceModel,
    *,
    floor: float = DEFAULT_MIN_MARGIN,
    shortest: bool = False,
    algorithm: str = "output-sensitive",
    alternate: bool = False,
    max_same_side: int | None = None,
    robust: bool = False,
    robust_extra: int = 0,
    belt_width: float | None = None,
    physics_trials: int = PHYSICS_TRIALS,
    seed: int = 0,
    n_random: int = 1000,
    progress: Callable[[str], None] | None = None,
    tradeoff_table: bool = True,
) -> tuple[FenceDesign, Any, dict[str, Any], Recommendation]:
    """Design, verify in the exact model, lay out and check in physics: what
    ``partfeeder fences`` prints.  Returns (design, exact simulation, JSON
    object, recommendation).

    By default the design comes from :func:`recommend` (the trade-off);
    ``shortest`` (today's shortest design, spec 3.3) and ``robust`` /
    ``robust_extra`` (the most robust of the shortest length plus K) choose
    one design explicitly, which is still laid out, checked in physics and
    reported with the trade-off.  ``tradeoff_table=False`` places only the
    layouts the choice needs (:func:`recommend`).  A design that does not
    verify in its exact model is an internal error (never printed).
    """
    from partfeeder.errors import PartfeederError
    from partfeeder.feeders.fences.design import fence_design_json, verify_design

    if (robust or robust_extra > 0) and (alternate or max_same_side is not None):
        raise InvalidInput("the most robust design cannot be combined with the quality costs "
                           "--alternate / --max-same-side (bound angles with --min-angle/"
                           "--max-angle instead)")
    explicit = None
    label = "shortest"
    if shortest or robust or robust_extra > 0:
        explicit = design_fences(part, model, algorithm=algorithm, robust=robust,
                                 robust_extra=robust_extra,
                                 alternate=alternate and not (robust or robust_extra > 0),
                                 max_same_side=max_same_side)
        label = ("shortest" if explicit.robust_extra is None else
                 "most robust" + (f" (+{robust_extra})" if robust_extra else ""))
    rec = recommend(part, model, floor=floor, belt_width=belt_width, alternate=alternate,
                    max_same_side=max_same_side, explicit=explicit, explicit_label=label,
                    physics_trials=physics_trials, seed=seed, progress=progress,
                    tradeoff_table=tradeoff_table)
    design = rec.chosen.design
    sim = verify_design(design, n_random=n_random, seed=seed)
    if not sim.verified:
        raise PartfeederError(
            f"internal check failed: the fence design for {part.name!r} did not verify "
            f"({sim.success_rate:.1%} of initial orientations) — please report this part")
    data = fence_design_json(design, True, belt_width=belt_width, layout=rec.chosen.layout)
    data.update(rec.json_fields())
    return design, sim, data, rec


def tradeoff_table_rows(rec: Recommendation) -> list[tuple[str, ...]]:
    """Rows (choice, fences, sides, smallest margin, belt width x length in
    part units and diameters, physics) of the Pareto table for people."""
    rows = []
    for r in rec.tradeoff_rows():
        mm = "—" if r["min_margin"] is None else f"{math.degrees(r['min_margin']):.2f}°"
        size = (f"{r['min_belt_width']:.4g} x {r['belt_length']:.4g} "
                f"({r['belt_width_diameters']:.1f} x {r['belt_length_diameters']:.1f} D)")
        ph = r["physics"]
        phys = "—" if ph is None else f"{ph['successes']}/{ph['trials']}"
        sides = "".join("L" if s == "left" else "R" for s in r["sides"])
        rows.append(("*" if r["chosen"] else "", str(r["n_fences"]), sides, mm, size, r["label"],
                     phys))
    return rows  # type: ignore[return-value]
