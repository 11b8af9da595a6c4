"""Fence designs: plan, fences, verification and the ``--json`` object
(spec 3.1-3.8, docs/formats.md "Conveyor fences").

:func:`design_fences` builds the fence transfer system
(:func:`~partfeeder.feeders.fences.model.fence_system`), asks one of the
generic planners for a plan and turns each action into a fence: its side, its
angle (from the reorientation, :func:`~partfeeder.feeders.fences.model.fence_angle`)
and its margin (how far the angle may drift and still map every possible
orientation as planned).  :func:`fence_design_json` is the
``partfeeder/fence-design@1`` object; :func:`resimulate` re-runs a saved one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from partfeeder.angles import HALF_PI
from partfeeder.errors import InvalidDesign, InvalidInput, NoDesignExists
from partfeeder.feeders.fences.model import (
    SIDES,
    ExitAngle,
    FenceModel,
    basin_boundaries,
    exit_angle_json,
    exit_angle_of,
    exit_angles_of,
    fence_functions,
    fence_system,
    merge_angles,
)
from partfeeder.geometry.part import Part
from partfeeder.planning import Plan, TransferSystem, find_plan, shortest_plan
from partfeeder.planning.graph import graph_plan
from partfeeder.planning.output_sensitive import output_sensitive_plan
from partfeeder.simulation.push import VERIFY_RANDOM_STARTS
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "ALGORITHMS",
    "SCHEMA",
    "Fence",
    "FenceDesign",
    "design_fences",
    "design_and_verify",
    "fences_from_plan",
    "belt_layout",
    "saved_layout",
    "physical_traversals",
    "verify_design",
    "fence_design_json",
    "model_note",
    "resimulate",
]

SCHEMA = "partfeeder/fence-design@1"

#: planner per ``--algorithm`` name (all give shortest designs of equal length)
ALGORITHMS = {
    "output-sensitive": output_sensitive_plan,
    "graph": graph_plan,
    "bfs": shortest_plan,
}


def model_note(friction: float, exit_angle: ExitAngle = 0.0) -> str:
    """One sentence naming the idealised model a design is verified in.

    Examples
    --------
    >>> model_note(0.0, (0.004, -0.004)).split(", ")[2]
    'fence tips leaving the stable edge at 0.23° (left) and -0.23° (right) to the belt (spec 2.1'
    """
    fr = ("frictionless fences" if friction == 0 else
          f"Coulomb friction mu={friction:g} at the fences (contact force on the friction-cone "
          "edge while sliding, Mason's rule)")
    el, er = (exit_angle_of(exit_angle, s) for s in SIDES)
    if el == er == 0:
        tip = "ideal fence tips leaving the stable edge parallel to the belt"
    elif el == er:
        tip = f"fence tips leaving the stable edge at {math.degrees(el):.2f}° to the belt"
    else:
        tip = (f"fence tips leaving the stable edge at {math.degrees(el):.2f}° (left) and "
               f"{math.degrees(er):.2f}° (right) to the belt")
    return f"quasi-static pushing by conveyor fences, {fr}, {tip} (spec 2.1, 3.1, 3.6)"


@dataclass(frozen=True)
class Fence:
    """One fence of a design.

    Attributes
    ----------
    side : str
        ``"left"`` or ``"right"`` belt side.
    angle : float
        Fence angle (radians, docs/formats.md).
    reorientation : float or None
        Reorientation of the push direction into this fence (``None`` for the
        first, which meets an unknown orientation).
    margin : float or None
        How far (radians) the angle may drift either way with the same effect.
    interval : (float, float) or None
        The open interval of fence angles with the same effect.
    possible : tuple of float
        Orientations (contact directions on the quotient circle) possible
        after this fence.
    """

    side: str
    angle: float
    reorientation: float | None
    margin: float | None
    interval: tuple[float, float] | None
    possible: tuple[float, ...]


@dataclass(frozen=True)
class FenceDesign:
    """A fence design with the part, the model and the plan it came from."""

    part: Part
    model: FenceModel
    system: TransferSystem
    plan: Plan
    fences: tuple[Fence, ...]
    algorithm: str
    #: ``None`` for a shortest (or cheapest) design; for the most robust one,
    #: how many fences it has beyond the shortest
    robust_extra: int | None = None

    @property
    def period(self) -> float:
        """Period of the fences' transfer functions (radians)."""
        return float(self.system.circumference)

    @property
    def final_orientation(self) -> float:
        """The orientation every part ends in, in ``[0, period)``."""
        return float(self.system.positions[self.plan.final_state])

    @property
    def sides(self) -> list[tuple[str, float]]:
        """``(side, angle)`` per fence: what the simulation and layout need."""
        return [(f.side, f.angle) for f in self.fences]

    @property
    def length(self) -> int:
        """Number of fences."""
        return len(self.fences)


def fences_from_plan(plan: Plan, model: FenceModel) -> tuple[Fence, ...]:
    """The fences of a plan of :func:`~partfeeder.feeders.fences.model.fence_system`
    (spec 3.1): each action's side, its angle from the reorientation
    (:func:`~partfeeder.feeders.fences.model.fence_angle`, with the exit angle
    of the previous fence's side), margin and interval of angles with the same
    effect.  Works for a plan from any planner over that system (shortest,
    cheapest, most robust).

    Raises
    ------
    NoDesignExists
        If a planned angle is not admissible under ``model`` (a planner bug).

    Examples
    --------
    >>> from partfeeder.planning import find_plan
    >>> from partfeeder.feeders.fences.model import fence_system
    >>> sq = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> fs = fences_from_plan(find_plan(fence_system(sq)), FenceModel())
    >>> [f.side for f in fs], fs[0].reorientation is None
    (['left', 'left'], True)
    """
    pos: list[float] = np.asarray(plan.system.positions, dtype=np.float64).tolist()
    out: list[Fence] = []
    prev: str | None = None
    # fence_angle(prev, alpha, exit) is alpha - base + exit_angle_of(exit, prev):
    # the same two operations, with each side's base and exit angle looked up once
    shift = {side: (HALF_PI if side == "left" else -HALF_PI,
                    exit_angle_of(model.exit_angle, side)) for side in SIDES}
    for st in plan.steps:
        possible = tuple([pos[i] for i in st.possible])
        if prev is None:
            out.append(Fence(st.mode, model.first_angle(st.mode), None, None, None, possible))
        else:
            assert st.reorientation is not None and st.interval is not None
            base, ex = shift[prev]
            angle = st.reorientation - base + ex
            iv = (st.interval[0] - base + ex, st.interval[1] - base + ex)
            if not model.admissible(st.mode, angle):  # pragma: no cover - planner invariant
                raise NoDesignExists(f"internal error: planned {st.mode} fence angle "
                                     f"{math.degrees(angle):.3f}° is not admissible")
            out.append(Fence(st.mode, angle, st.reorientation, st.margin, iv, possible))
        prev = st.mode
    return tuple(out)


def design_fences(
    part: Part,
    model: FenceModel | None = None,
    *,
    algorithm: str = "output-sensitive",
    alternate: bool = False,
    max_same_side: int | None = None,
    robust: bool = False,
    robust_extra: int = 0,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> FenceDesign:
    """A fence design that orients ``part`` up to symmetry (spec 3.2-3.8).

    Parameters
    ----------
    part : Part
    model : FenceModel, optional
        Friction, angle bounds, modular angles, exit angle (default: the
        frictionless ideal of spec 3.1, any angle).
    algorithm : {"output-sensitive", "graph", "bfs"}
        Planner for a shortest design (spec 3.3, 3.2, 3.3.1); all agree on the
        length.  Ignored when a quality cost is set.
    alternate : bool
        Prefer alternating sides: minimise the number of consecutive fences on
        one side first, then the number of fences (spec 3.8, Dijkstra).
    max_same_side : int, optional
        At most this many consecutive fences on one side (spec 3.8, Dijkstra).
    robust : bool
        Among the designs of the shortest length (plus ``robust_extra``), the
        one whose smallest margin is largest (leximin: then the second
        smallest, ...): :func:`partfeeder.planning.most_robust_plan`
        on the same transfer system (spec 3.2's edge intervals; Thm 3.5).
        Physics (docs/validation.md) fails near unstable equilibria, within
        about 0.8° of them, so margins matter more than one fence.
    robust_extra : int
        Allow this many fences more than the shortest design (implies
        ``robust``).

    Raises
    ------
    NoDesignExists
        If no design exists under the model (friction, modular angles, bounds).
    InvalidInput
        An unknown algorithm, a negative ``robust_extra``, or ``robust``
        combined with a quality cost (``alternate``, ``max_same_side``).

    Examples
    --------
    >>> p = Part.from_vertices([[0, 0], [4, 0], [4, 1], [1, 2], [0, 1]])
    >>> d = design_fences(p)
    >>> d.length, d.algorithm
    (4, 'output-sensitive')
    >>> all(f.margin > 0 for f in d.fences[1:])
    True
    >>> r = design_fences(p, robust=True)
    >>> r.length, r.algorithm, r.plan.min_margin >= d.plan.min_margin
    (4, 'most-robust', True)
    """
    model = model or FenceModel.default()
    if algorithm not in ALGORITHMS:
        raise InvalidInput(f"unknown algorithm {algorithm!r}; use one of {', '.join(ALGORITHMS)}")
    if isinstance(robust_extra, bool) or not isinstance(robust_extra, int) or robust_extra < 0:
        raise InvalidInput(f"robust_extra must be an integer >= 0, not {robust_extra!r}")
    robust = robust or robust_extra > 0
    if robust and (alternate or max_same_side is not None):
        raise InvalidInput("the most robust design cannot be combined with the quality costs "
                           "--alternate / --max-same-side (bound angles with --min-angle/"
                           "--max-angle instead)")
    def attempt(stol: Tolerance, narrow: float = 0.0) -> tuple[TransferSystem, Plan, str]:
        system = fence_system(part, model, stol, narrow=narrow)
        ptol = _quotient_tolerance(part, model, system.symmetry, tol, narrow)
        if robust:
            return system, _robust_plan(system, algorithm, robust_extra, ptol), "most-robust"
        return system, *_plan(system, algorithm, alternate, max_same_side, ptol)

    try:
        try:
            system, plan, name = attempt(tol)
        except NoDesignExists:
            # near-symmetric: plan on the quotient found within
            # tol.near_symmetry (oriented up to that symmetry), as the jaw does
            wide = tol.near_symmetric()
            if wide is None or fence_system(part, model, wide, narrow=wide.near_symmetry
                                            ).symmetry <= fence_system(part, model, tol).symmetry:
                raise
            system, plan, name = attempt(wide, wide.near_symmetry)
    except NoDesignExists as exc:
        extra = []
        if robust_extra:
            extra.append(f"the most robust of {robust_extra} more fence(s) than the shortest")
        if alternate:
            extra.append("alternating sides preferred")
        if max_same_side is not None:
            extra.append(f"at most {max_same_side} consecutive fences on one side")
        raise NoDesignExists(f"no fence design orients part {part.name!r} with "
                             f"{', '.join([model.describe(), *extra])}") from exc
    return FenceDesign(part, model, system, plan, fences_from_plan(plan, model), name,
                       robust_extra if robust else None)


def _quotient_tolerance(part: Part, model: FenceModel, q: int, tol: Tolerance,
                        narrow: float = 0.0) -> Tolerance:
    """The margin grown by the fence functions' deviation from period
    ``C / q`` (as :func:`partfeeder.feeders.jaw.quotient_tolerance`), and by
    the steps narrower than ``narrow`` removed from them, so that a design
    made on one period keeps ``tol.margin`` on every period."""
    if q <= 1 and narrow <= 0:
        return tol
    from dataclasses import replace

    fs = fence_functions(part, model.friction, tol)
    grow = 0.0
    for f in fs.values():
        g, merged = f.without_narrow_steps(narrow) if narrow > 0 else (f, 0.0)
        dev = g.symmetry_deviation(q) if q > 1 else 0.0
        grow = max(grow, merged + (dev if math.isfinite(dev) else 0.0))
    return replace(tol, margin=tol.margin + grow)


def _robust_plan(system: TransferSystem, algorithm: str, extra: int, tol: Tolerance) -> Plan:
    """The most robust plan of the shortest length plus ``extra`` (the length
    from the chosen shortest-plan algorithm)."""
    k = ALGORITHMS[algorithm](system, tol).length
    return find_plan(system, tol=tol, robust=True, length=k + extra)


def _plan(
    system: TransferSystem, algorithm: str, alternate: bool, max_same_side: int | None,
    tol: Tolerance,
) -> tuple[Plan, str]:
    if alternate or max_same_side is not None:
        big = float(2 * system.m * system.m * len(SIDES) + 2)

        def cost(src: str, dst: str, lo: np.ndarray, hi: np.ndarray) -> float:
            del lo, hi
            return 1.0 + (big if alternate and src == dst else 0.0)

        return find_plan(system, tol=tol, cost=cost, max_same_mode=max_same_side), "dijkstra"
    return ALGORITHMS[algorithm](system, tol), algorithm


def verify_design(design: FenceDesign, n_random: int = VERIFY_RANDOM_STARTS, seed: int = 0):  # type: ignore[no-untyped-def]
    """Simulate ``design`` in its exact model (every basin + random starts).

    Basins narrower than two margins (``2 * tol.margin``: a corner chamfered
    by a hair) are not starting states, as in the exact judge
    (:meth:`partfeeder.simulation.exact.ExactPart.judge_plan`): they lie
    within a margin of their unstable equilibria, which no design resolves.
    """
    from partfeeder.simulation.fences import simulate_fence_design

    fs = fence_functions(design.part, design.model.friction)
    two_margins = 2 * DEFAULT_TOLERANCE.margin
    # without friction both sides share their boundaries: once each (a
    # repeated boundary made a zero-width "basin" whose middle is the boundary)
    unstable = basin_boundaries(list(fs.values()), two_margins)
    return simulate_fence_design(
        design.part, design.sides, design.period, design.final_orientation,
        friction=design.model.friction, exit_angle=design.model.exit_angle,
        n_random=n_random, seed=seed, unstable=unstable,
    )


def belt_layout(design: FenceDesign, belt_width: float | None = None) -> Any:
    """The design's belt layout (``feeders.fences.layout.layout_fences``), or
    ``None`` if this installation has no layout module.

    Raises
    ------
    InvalidInput
        If ``belt_width`` is too small for the design (from the layout), or
        wider than ``LIMITS.belt_width`` part diameters.
    """
    if belt_width is not None:
        from partfeeder.limits import LIMITS

        diam = 2.0 * design.part.scale
        LIMITS.check_float("--belt-width", belt_width, 0.0, LIMITS.belt_width * diam,
                           open_lo=True)
    try:
        from partfeeder.feeders.fences.layout import layout_fences
    except ImportError:  # pragma: no cover - the layout module ships with fences
        return None
    from partfeeder.feeders.fences.layout import COMPACT_FACE_RESERVE

    return layout_fences(design.part, design.sides, belt_width=belt_width,
                         exit_angle=design.model.tip_exit,
                         possible=[f.possible for f in design.fences], period=design.period,
                         face_reserve=COMPACT_FACE_RESERVE)


def saved_layout(data: dict[str, Any], part: Part | None = None) -> Any:
    """The belt layout of a saved ``fence-design@1`` object, as the design
    command built it: its fences, tip exit direction, the orientations
    possible after each fence (``possible_orientations``, when present) and
    its belt width (or the smallest that works).

    Raises
    ------
    InvalidDesign
        If a field is missing or bad.
    """
    from partfeeder.feeders.fences.layout import FACE_RESERVE, layout_fences
    from partfeeder.io.design_json import part_from_design

    part = part_from_design(data) if part is None else part
    fences = _fences_of(data)
    try:
        tip_exit = exit_angles_of({"exit_angle": data.get("tip_exit_angle",
                                                          data.get("exit_angle"))})
        period = float(data.get("period", 2 * math.pi))
        poss = [f.get("possible_orientations") for f in data["fences"]]
        possible = ([[float(x) for x in p] for p in poss]
                    if all(isinstance(p, list) for p in poss) else None)
        bw = data.get("belt_width")
        bw = None if bw is None else float(bw)
        # designs saved before the compact layout carry no face_reserve
        fr = data.get("face_reserve")
        reserve = FACE_RESERVE if fr is None else float(fr)
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise InvalidDesign(f"fence design is missing or has a bad field: {exc}") from exc
    kw = {"exit_angle": tip_exit, "possible": possible, "period": period,
          "face_reserve": reserve}
    lay = layout_fences(part, fences, **kw)  # type: ignore[arg-type]
    if bw is not None and bw > lay.min_belt_width:
        lay = layout_fences(part, fences, belt_width=bw, **kw)  # type: ignore[arg-type]
    return lay


def physical_traversals(
    design: FenceDesign, layout: Any, angles: Sequence[float] = (0.3, 2.2, 4.4),
    *, mu_belt: float = 0.3,
) -> list[Any]:
    """Pymunk traversals of the laid-out belt (``physics.conveyor``), one per
    initial rotation, entering in the layout's entry zone; for figures (spec
    Fig. 3.1), not for verification (that is the exact model's job)."""
    from partfeeder.feeders.fences.layout import part_widths
    from partfeeder.physics.conveyor import scaled_speed, simulate_layout

    v, dt = scaled_speed(part_widths(design.part)[2])
    first_left = design.fences[0].side == "left"
    runs = []
    for k, angle in enumerate(angles):
        x = layout.entry_width * (0.3 + 0.4 * k / max(1, len(angles) - 1))
        x = x if first_left else layout.belt_width - x
        y = layout.entry_y + 1.5 * layout.part_radius
        runs.append(simulate_layout(design.part, layout, mu_fence=design.model.friction,
                                    mu_belt=mu_belt, initial_pose=(x, y, float(angle)),
                                    belt_speed=v, dt=dt))
    return runs


def fence_design_json(
    design: FenceDesign, verified: bool, *, belt_width: float | None = None, layout: Any = None
) -> dict[str, Any]:
    """The ``partfeeder/fence-design@1`` object (docs/formats.md).

    ``layout`` is a ``BeltLayout`` (from ``feeders.fences.layout``) or
    ``None``; without one ``position`` and ``length`` are ``None``.
    """
    from partfeeder.io.design_json import common_fields

    fs = fence_functions(design.part, design.model.friction)
    stable = merge_angles([f.stable for f in fs.values()], 2 * math.pi)
    d = common_fields(SCHEMA, design.part, stable, design.period, design.final_orientation,
                      verified, model_note(design.model.friction, design.model.exit_angle))
    fences = []
    for k, f in enumerate(design.fences):
        lf = layout.fences[k] if layout is not None else None
        fences.append({
            "side": f.side,
            "angle": f.angle,
            "reorientation": f.reorientation,
            "margin": f.margin,
            "admissible_angles": list(f.interval) if f.interval else None,
            "position": None if lf is None else float(lf.position),
            "length": None if lf is None else float(lf.length),
            "tip_radius": None if lf is None else float(getattr(lf, "tip_radius", math.nan)),
            "possible_orientations": list(f.possible),
        })
    m = design.model
    lo, hi = m.magnitude_range()
    d.update({
        "fences": fences,
        "n_fences": design.length,
        "friction": m.friction,
        "friction_angle": m.friction_angle,
        "angle_bounds": [lo, hi],
        "modular_angles": None if m.angles is None else sorted(m.angles),
        "exit_angle": exit_angle_json(m.exit_angle),
        "tip_exit_angle": exit_angle_json(m.tip_exit),
        "stable_orientations_left": sorted(float(x) for x in fs["left"].stable),
        "stable_orientations_right": sorted(float(x) for x in fs["right"].stable),
        "symmetry_order": design.system.symmetry,
        "oriented_up_to_symmetry": design.system.symmetry > 1,
        "algorithm": design.algorithm,
        "robust_extra": design.robust_extra,
        "min_margin": design.plan.min_margin if design.length > 1 else None,
        "belt_width": belt_width if layout is None else float(layout.belt_width),
        "belt_length": None if layout is None else float(layout.belt_length),
        "min_belt_width": None if layout is None else float(layout.min_belt_width),
        "face_reserve": None if layout is None else float(layout.face_reserve),
    })
    return d


def design_and_verify(
    part: Part,
    model: FenceModel | None = None,
    *,
    belt_width: float | None = None,
    n_random: int = VERIFY_RANDOM_STARTS,
    seed: int = 0,
    **kwargs: Any,
) -> tuple[FenceDesign, Any, dict[str, Any]]:
    """Design, verify in the exact model and lay out; returns (design,
    simulation, JSON object).  A design that does not verify is an internal
    error (never printed)."""
    from partfeeder.errors import InternalCheckFailed

    design = design_fences(part, model, **kwargs)
    sim = verify_design(design, n_random=n_random, seed=seed)
    if not sim.verified:
        raise InternalCheckFailed(
            f"internal check failed: the fence design for {part.name!r} did not verify "
            f"({sim.success_rate:.1%} of initial orientations) — please report this part")
    layout = belt_layout(design, belt_width)
    return design, sim, fence_design_json(design, True, belt_width=belt_width, layout=layout)


def _fences_of(data: dict[str, Any]) -> list[tuple[str, float]]:
    try:
        fences = [(str(f["side"]), float(f["angle"])) for f in data["fences"]]
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidDesign(f"fence design is missing or has a bad field: {exc}") from exc
    if not fences:
        raise InvalidDesign("fence design has no fences")
    for side, a in fences:
        if side not in SIDES:
            raise InvalidDesign(f"fence side must be 'left' or 'right', not {side!r}")
        lo, hi = (-math.pi / 2, 0.0) if side == "left" else (0.0, math.pi / 2)
        if not lo < a < hi:
            raise InvalidDesign(f"{side} fence angle {math.degrees(a):.3f}° is outside "
                                f"({math.degrees(lo):.0f}°, {math.degrees(hi):.0f}°)")
    return fences


def resimulate(data: dict[str, Any], n_random: int = 1000, seed: int = 0) -> dict[str, Any]:
    """Re-run a saved fence design in the exact model (``partfeeder simulate``)."""
    from partfeeder.io.design_json import part_from_design
    from partfeeder.simulation.fences import simulate_fence_design

    part = part_from_design(data)
    fences = _fences_of(data)
    try:
        period = float(data["period"])
        final = float(data["final_orientation"])
        friction = float(data.get("friction", 0.0) or 0.0)
        exit_angle = exit_angles_of(data)
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidDesign(f"fence design is missing or has a bad field: {exc}") from exc
    if not (period > 0 and math.isfinite(period)) or friction < 0:
        raise InvalidDesign("fence design has a bad period or friction")
    fs = fence_functions(part, friction)
    unstable = np.concatenate([f.unstable for f in fs.values()])
    sim = simulate_fence_design(part, fences, period, final, friction=friction,
                                exit_angle=exit_angle, n_random=n_random, seed=seed,
                                unstable=unstable)
    return {
        "schema": "partfeeder/simulation@1",
        "design_schema": SCHEMA,
        "model": model_note(friction, exit_angle),
        "initial_orientations": sim.initial.tolist(),
        "final_orientations": sim.final.tolist(),
        "expected_final_orientation": final,
        "period": period,
        "success_rate": sim.success_rate,
        "verified": sim.verified,
    }


def _names(names: list[str], most: int = 8) -> str:
    """Comma-separated; a longer list as its count, first and last few."""
    if len(names) <= most:
        return ", ".join(names)
    return f"{len(names)} states: {', '.join(names[:4])}, …, {', '.join(names[-3:])}"


def fences_table_rows(design: FenceDesign) -> Sequence[tuple[str, ...]]:
    """Rows (fence, side, angle, reorientation, margin, possible after) for people."""
    def deg(a: float | None) -> str:
        return "—" if a is None else f"{math.degrees(a):.2f}°"

    rows = []
    for k, f in enumerate(design.fences):
        rows.append((str(k + 1), f.side, deg(f.angle),
                     "— (unknown start)" if f.reorientation is None else deg(f.reorientation),
                     deg(f.margin), _names([deg(p) for p in f.possible])))
    return rows
