"""Push plans for a pushing jaw (spec 2.2.2, Definition 2.4).

A basic push action reorients the jaw by ``alpha`` and pushes: a part in
stable orientation ``s`` ends in ``push(s + alpha)`` (docs/formats.md).  Every
reorientation is admissible, so the transfer system has one mode and one
transition over the whole circle; the generic planner does the rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from partfeeder.geometry.part import Part
from partfeeder.mechanics.push import push_function
from partfeeder.mechanics.steps import StepFunction
from partfeeder.planning import Plan, ShiftResponse, TransferSystem, Transition, find_plan
from partfeeder.planning.plan import OrientingPlan
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "quotient", "quotient_tolerance", "step_system", "plan_step_function", "jaw_system",
    "PushPlan", "plan_push",
]


def quotient(f: StepFunction, tol: Tolerance = DEFAULT_TOLERANCE) -> tuple[StepFunction, int]:
    """The step function reduced to one period, and the symmetry order ``q``.

    A part can only be oriented up to the period of its push function (spec
    2.2.1); planning on the quotient circle of circumference ``period`` makes
    "oriented up to symmetry" the same as "one state".
    """
    q = f.symmetry_order(tol)
    if q == 1:
        return f, 1
    m = f.n_stable // q
    # one period of the function as it is: no merging of half-steps (the
    # push function's steps are decided exactly; merging here once dropped
    # a stable orientation whose half-step is 1e-13 wide, and the plan with it)
    fq = StepFunction.from_steps(
        f.stable[:m], f.lower[:m], circumference=f.circumference / q, tol=tol, merge=False
    )
    return fq, q


def quotient_tolerance(f: StepFunction, q: int, tol: Tolerance = DEFAULT_TOLERANCE) -> Tolerance:
    """The tolerance to plan with on the quotient of ``f`` by its ``q``-fold
    symmetry: the margin grows by the function's deviation from that period
    (at most ``tol.symmetry``), so that a plan made on one period keeps
    ``tol.margin`` on every period of the real, nearly symmetric part."""
    if q <= 1:
        return tol
    from dataclasses import replace

    return replace(tol, margin=tol.margin + f.symmetry_deviation(q))


def step_system(
    f: StepFunction,
    *,
    name: str,
    mode: str = "push",
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> TransferSystem:
    """One-mode transfer system of a step function with every reorientation
    admissible (a jaw or a gripper)."""
    fq, q = quotient(f, tol)
    resp = ShiftResponse.of(fq, fq.stable)
    full = f.circumference
    return TransferSystem(
        positions=np.asarray(fq.stable),
        circumference=fq.circumference,
        modes=(mode,),
        responses={mode: resp},
        # every reorientation is admissible: the transition covers the whole
        # circle (with a hair of overlap, so the planners see it as "wide")
        transitions=(
            Transition(mode, mode, -full / 2 - 2 * tol.margin, full / 2 + 2 * tol.margin),
        ),
        symmetry=q,
        name=name,
    )


def plan_step_function(
    f: StepFunction, *, name: str, mode: str, tol: Tolerance = DEFAULT_TOLERANCE,
    method: str | None = None,
) -> tuple[StepFunction, TransferSystem, Tolerance, Plan]:
    """A shortest plan of the one-mode system of ``f`` (a jaw or a gripper):
    ``(function planned on, system, planning tolerance, plan)``.

    On the quotient by the symmetry ``f`` has within ``tol.symmetry``, with
    the margin grown by the deviation (:func:`quotient_tolerance`).  When no
    plan exists, the part is near-symmetric (its differences from a period
    are below what a margin can resolve): it is planned on the quotient by
    the symmetry found within ``tol.near_symmetry``
    (:meth:`~partfeeder.tolerance.Tolerance.near_symmetric`), after removing
    steps narrower than that (:meth:`StepFunction.without_narrow_steps`, the
    margin grown by their width), and so oriented up to that symmetry (spec
    2.2.1).  Any other failure is re-raised.
    """
    from dataclasses import replace

    from partfeeder.errors import NoDesignExists

    system = step_system(f, name=name, mode=mode, tol=tol)
    ptol = quotient_tolerance(f, system.symmetry, tol)
    try:
        return f, system, ptol, find_plan(system, method, ptol)
    except NoDesignExists:
        wide = tol.near_symmetric()
        if wide is None:
            raise
        # steps narrower than near_symmetry are features no action resolves
        g, merged = f.without_narrow_steps(wide.near_symmetry)
        if g.symmetry_order(wide) <= system.symmetry:
            raise
    system = step_system(g, name=name, mode=mode, tol=wide)
    ptol = quotient_tolerance(g, system.symmetry, tol)
    ptol = replace(ptol, margin=ptol.margin + merged)
    return g, system, ptol, find_plan(system, method, ptol)


def jaw_system(part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> TransferSystem:
    """The pushing jaw as a transfer system on the part's stable orientations."""
    return step_system(push_function(part, tol), name="push", tol=tol)


@dataclass(frozen=True)
class PushPlan(OrientingPlan):
    """A push plan for a jaw together with the part and its push function."""

    part: Part
    function: StepFunction
    plan: Plan

    @property
    def symmetric(self) -> bool:
        return self.plan.system.symmetry > 1


def plan_push(
    part: Part,
    tol: Tolerance = DEFAULT_TOLERANCE,
    method: str | None = None,
    *,
    robust: bool = False,
    robust_extra: int = 0,
) -> PushPlan:
    """A shortest push plan that orients ``part`` up to symmetry (spec 2.2.2).

    ``method`` picks the planner (see :func:`partfeeder.planning.find_plan`);
    the default is the output-sensitive algorithm of spec 3.3, O(k m log m)
    for k pushes and m stable orientations.  With ``robust`` the plan is,
    among those of the shortest length plus ``robust_extra`` (which implies
    ``robust``), one whose smallest margin (half-width of spec 3.2's edge
    interval) is largest: :func:`partfeeder.planning.most_robust_plan`
    on the same transfer system.

    Raises
    ------
    InvalidInput
        If ``robust_extra`` is not an integer >= 0.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> p = plan_push(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))
    >>> p.plan.length, round(p.period, 6)
    (2, 3.141593)
    >>> L = Part.from_vertices([[0, 0], [60, 0], [60, 12], [24, 12], [24, 40], [8, 40], [0, 28]])
    >>> r = plan_push(L, robust_extra=1)
    >>> r.plan.length == plan_push(L).plan.length + 1, r.plan.min_margin > 0.1
    (True, True)
    """
    from partfeeder.errors import InvalidInput

    if isinstance(robust_extra, bool) or not isinstance(robust_extra, int) or robust_extra < 0:
        raise InvalidInput(f"robust_extra must be an integer >= 0, not {robust_extra!r}")
    f = push_function(part, tol)
    f, system, ptol, plan = plan_step_function(f, name="push", mode="push", tol=tol,
                                               method=method)
    if robust or robust_extra > 0:
        plan = find_plan(system, method, ptol, robust=True, extra=robust_extra)
    return PushPlan(part, f, plan)


def degrees(a: float) -> float:
    return a * 180.0 / math.pi


# ---------------------------------------------------------------- reporting
SCHEMA = "partfeeder/push-plan@1"


def plan_steps_json(
    plan: Plan, full_positions: np.ndarray | None = None
) -> list[dict[str, object]]:
    """Per-step detail shared by the one-mode devices: reorientation, its
    admissible open interval, margin, and the orientations possible after."""
    # tolist: the same Python floats as float() of each element
    pos: list[float] = np.asarray(plan.system.positions, dtype=np.float64).tolist()
    out: list[dict[str, object]] = []
    for k, st in enumerate(plan.steps):
        out.append(
            {
                "step": k + 1,
                "mode": st.mode,
                "reorientation": st.reorientation,
                "interval": list(st.interval) if st.interval else None,
                "margin": None if st.reorientation is None else st.margin,
                "possible_orientations": [pos[i] for i in st.possible],
            }
        )
    return out


def push_plan_json(pp: PushPlan, verified: bool, model: str) -> dict[str, object]:
    """The ``partfeeder/push-plan@1`` object (docs/formats.md)."""
    from partfeeder.io.design_json import common_fields

    d = common_fields(SCHEMA, pp.part, pp.function.stable, pp.period, pp.final_orientation,
                      verified, model)
    d.update(
        {
            "reorientations": pp.reorientations,
            "pushes": pp.plan.length,
            "symmetry_order": pp.plan.system.symmetry,
            "oriented_up_to_symmetry": pp.symmetric,
            "steps": plan_steps_json(pp.plan),
            "min_margin": pp.plan.min_margin if pp.plan.length > 1 else None,
            "planner": pp.plan.planner or None,
        }
    )
    return d


def resimulate(data: dict[str, object], n_random: int = 1000, seed: int = 0) -> dict[str, object]:
    """Re-run a saved push plan in the exact model (``partfeeder simulate``)."""
    from partfeeder.errors import InvalidDesign
    from partfeeder.io.design_json import part_from_design
    from partfeeder.simulation.push import simulate_push_plan

    part = part_from_design(data)
    try:
        reo = [float(a) for a in data["reorientations"]]  # type: ignore[union-attr,attr-defined]
        period = float(data["period"])  # type: ignore[arg-type]
        final = float(data["final_orientation"])  # type: ignore[arg-type]
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidDesign(f"push plan is missing or has a bad field: {exc}") from exc
    sim = simulate_push_plan(part, reo, period, final, n_random=n_random, seed=seed)
    return {
        "schema": "partfeeder/simulation@1",
        "design_schema": SCHEMA,
        "model": MODEL,
        "initial_orientations": sim.initial.tolist(),
        "final_orientations": sim.final.tolist(),
        "expected_final_orientation": final,
        "period": period,
        "success_rate": sim.success_rate,
        "verified": sim.verified,
    }


MODEL = "quasi-static frictionless pushing by a straight jaw (spec 2.1-2.2)"
