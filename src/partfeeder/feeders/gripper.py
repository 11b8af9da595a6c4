"""Squeeze and push-grasp plans for a parallel-jaw gripper (Goldberg 1993;
spec 2.2.2 and Theorem 3.5).

A *basic grasp action* reorients the gripper by ``alpha`` relative to the part
and closes it: a part resting in stable orientation ``s`` (contact direction
of jaw 1) ends in ``S(s + alpha)`` for a squeeze and in ``H(s + alpha)``
for a push-grasp (:mod:`partfeeder.mechanics.squeeze`).  Every reorientation
is admissible, so each is a one-mode transfer system over the whole circle
and the generic planner (:func:`partfeeder.planning.find_plan`, the
output-sensitive algorithm of spec 3.3) finds a shortest plan:

* squeeze: :func:`partfeeder.feeders.jaw.step_system` of the squeeze
  function (circumference pi); orientations are known up to the squeeze
  function's period, at most pi;
* push-grasp: the push-grasp step map ``H = S o P`` on the 2*pi circle with
  the :class:`StepMapResponse` below (its values need not lie in their own
  steps, which :class:`~partfeeder.planning.ShiftResponse` assumes); the
  pushing jaw makes orientations known up to ``H``'s period, up to 2*pi.

:func:`greedy_plan` is Goldberg's greedy algorithm (one interval of possible
orientations, grown backwards by the widest interval whose image fits), used
as an independent cross-check of the plan lengths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.errors import InvalidDesign, InvalidInput, NoDesignExists
from partfeeder.feeders.jaw import plan_steps_json, quotient, step_system
from partfeeder.geometry.part import Part
from partfeeder.mechanics.push import push_function
from partfeeder.mechanics.squeeze import (
    StepMap,
    on_full_circle,
    push_grasp_function,
    squeeze_function,
)
from partfeeder.mechanics.steps import StepFunction
from partfeeder.planning import Plan, TransferSystem, Transition, find_plan
from partfeeder.planning.plan import OrientingPlan
from partfeeder.planning.system import nearest_on_circle
from partfeeder.simulation.push import VERIFY_RANDOM_STARTS, PushSimulation
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "KINDS",
    "StepMapResponse",
    "step_map_system",
    "squeeze_system",
    "push_grasp_system",
    "grasp_system",
    "GripperPlan",
    "plan_grasp",
    "plan_squeeze",
    "plan_push_grasp",
    "GreedyPlan",
    "greedy_plan",
    "goldberg_plan",
    "verify",
    "squeeze_plan_json",
    "resimulate",
    "SCHEMA",
    "MODEL",
]

KINDS = ("squeeze", "push-grasp")

SCHEMA = "partfeeder/squeeze-plan@1"

#: the idealised model each kind of plan is verified in
MODEL = {
    "squeeze": "quasi-static frictionless squeezing by a parallel-jaw gripper, both jaws "
    "touching at once (Goldberg 1993)",
    "push-grasp": "quasi-static frictionless push-grasp: jaw 1 pushes until the part settles "
    "(spec 2.1-2.2), then jaw 2 closes and squeezes (Goldberg 1993)",
}


# ------------------------------------------------------------------ response
@dataclass(frozen=True)
class StepMapResponse:
    """``G(s, alpha) = H(x_s + alpha)`` for a monotonic step map ``H``
    (:class:`~partfeeder.mechanics.squeeze.StepMap`), in the lifted form of
    :mod:`partfeeder.planning.system`.

    ``target[j]`` is the lifted state (index plus ``m`` times a winding) of
    step ``j``'s value; it is non-decreasing, so the response is monotone.

    Examples
    --------
    >>> from partfeeder.mechanics.steps import StepFunction
    >>> f = StepFunction.from_steps([1.0, 4.0], [-1.0, 2.5])
    >>> r = StepMapResponse.of(StepMap.from_step_function(f), f.stable)
    >>> r.lifted([0, 1], [2.0, 2.0]).tolist()     # 1+2 -> state 1; 4+2 -> next turn's state 0
    [1, 2]
    """

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    target: NDArray[np.int64]
    positions: NDArray[np.float64]
    circumference: float
    monotone: bool = True

    @classmethod
    def of(cls, H: StepMap, positions: ArrayLike) -> StepMapResponse:
        """Match every step's value to the nearest of ``positions`` (the
        states), O(m log m)."""
        pos = np.asarray(positions, dtype=np.float64)
        C = H.circumference
        v = np.asarray(H.value)
        idx = nearest_on_circle(v, pos, C)
        wind = np.rint((v - pos[idx]) / C).astype(np.int64)
        tgt = idx.astype(np.int64) + len(pos) * wind
        if np.any(np.diff(tgt) < 0) or tgt[-1] - tgt[0] > len(pos):
            raise InvalidInput("step-map values do not match the states in order")
        return cls(np.asarray(H.lower), np.asarray(H.upper), tgt, pos, float(C))

    def steps(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
        """``(lower, upper, lifted target)`` of every step, for the
        output-sensitive planner (:func:`partfeeder.planning.system.step_table`)."""
        return self.lower, self.upper, self.target

    def _x(self, s: NDArray[np.int64]) -> NDArray[np.float64]:
        m = len(self.positions)
        return self.positions[np.mod(s, m)] + self.circumference * np.floor_divide(s, m)

    def _step(self, phi: NDArray[np.float64]) -> NDArray[np.int64]:
        C = self.circumference
        w = np.floor((phi - self.lower[0]) / C)
        r = phi - w * C
        j = np.searchsorted(self.lower, r, side="right") - 1
        return (j + len(self.lower) * w).astype(np.int64)

    def _target(self, J: NDArray[np.int64]) -> NDArray[np.int64]:
        N = len(self.lower)
        return self.target[np.mod(J, N)] + len(self.positions) * np.floor_divide(J, N)

    def _first_step_at_least(self, t: NDArray[np.int64]) -> NDArray[np.int64]:
        """Smallest lifted step whose lifted target is ``>= t``."""
        m = len(self.positions)
        N = len(self.lower)
        w = np.floor_divide(t - self.target[0], m)
        r = t - m * w
        return np.searchsorted(self.target, r, side="left") + N * w

    def _bound(self, arr: NDArray[np.float64], J: NDArray[np.int64]) -> NDArray[np.float64]:
        N = len(self.lower)
        return arr[np.mod(J, N)] + self.circumference * np.floor_divide(J, N)

    def lifted(self, states: ArrayLike, alphas: ArrayLike) -> NDArray[np.int64]:
        s = np.asarray(states, dtype=np.int64)
        a = np.asarray(alphas, dtype=np.float64)
        return self._target(self._step(self._x(s) + a))

    def preimage(
        self, states: ArrayLike, lo_targets: ArrayLike, hi_targets: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        s = np.asarray(states, dtype=np.int64)
        jl = self._first_step_at_least(np.asarray(lo_targets, dtype=np.int64))
        jh = self._first_step_at_least(np.asarray(hi_targets, dtype=np.int64) + 1) - 1
        x = self._x(s)
        return self._bound(self.lower, jl) - x, self._bound(self.upper, jh) - x

    def breakpoints(self, state: int) -> NDArray[np.float64]:
        x = float(self._x(np.array([state]))[0])
        return np.sort(np.mod(self.lower - x, self.circumference))


# ------------------------------------------------------------------ systems
def step_map_system(
    H: StepMap, *, name: str, mode: str, tol: Tolerance = DEFAULT_TOLERANCE
) -> TransferSystem:
    """One-mode transfer system of a step map on its quotient circle, every
    reorientation admissible (the analogue of
    :func:`partfeeder.feeders.jaw.step_system` for a :class:`StepMap`)."""
    Hq, q = H.quotient(tol)
    pos = Hq.states
    full = H.circumference
    return TransferSystem(
        positions=pos,
        circumference=Hq.circumference,
        modes=(mode,),
        responses={mode: StepMapResponse.of(Hq, pos)},
        transitions=(Transition(mode, mode, -full / 2, full / 2),),
        symmetry=q,
        name=name,
    )


def squeeze_system(part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> TransferSystem:
    """The squeezing gripper as a transfer system (states: squeeze-stable
    orientations on the quotient of the pi circle)."""
    return step_system(squeeze_function(part, tol), name="squeeze", mode="squeeze", tol=tol)


def push_grasp_system(part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> TransferSystem:
    """The push-grasping gripper as a transfer system (states: the values of
    the push-grasp function on the quotient of the 2*pi circle)."""
    return step_map_system(push_grasp_function(part, tol), name="push-grasp",
                           mode="push-grasp", tol=tol)


def grasp_system(part: Part, kind: str, tol: Tolerance = DEFAULT_TOLERANCE) -> TransferSystem:
    """:func:`squeeze_system` or :func:`push_grasp_system` by ``kind``."""
    _check_kind(kind)
    return squeeze_system(part, tol) if kind == "squeeze" else push_grasp_system(part, tol)


def _check_kind(kind: str) -> None:
    if kind not in KINDS:
        raise InvalidInput(f"unknown grasp {kind!r}; choose 'squeeze' or 'push-grasp'")


# ------------------------------------------------------------------- plans
@dataclass(frozen=True)
class GripperPlan(OrientingPlan):
    """A squeeze or push-grasp plan with the part and its transfer functions.

    Attributes
    ----------
    part : Part
    kind : str
        ``"squeeze"`` or ``"push-grasp"``.
    squeeze : StepFunction
        The squeeze function (circumference pi).
    transfer : StepMap
        The transfer function of one action on the 2*pi circle of jaw-1
        contact directions: the squeeze function lifted to 2*pi, or the
        push-grasp function.
    plan : Plan
        The generic planner's plan.
    """

    part: Part
    kind: str
    squeeze: StepFunction
    transfer: StepMap
    plan: Plan

    @property
    def symmetric(self) -> bool:
        """Whether the part is oriented only up to a period shorter than 2*pi
        (always for a squeeze: the squeeze function has period pi at most)."""
        return self.kind == "squeeze" or self.plan.system.symmetry > 1

    @property
    def stable_orientations(self) -> NDArray[np.float64]:
        """Orientations a part can rest in after one action, in ``[0, 2*pi)``."""
        return self.transfer.states

    @property
    def basin_boundaries(self) -> NDArray[np.float64]:
        """Boundaries of the first action's basins on the 2*pi circle (for
        verification)."""
        return self.transfer.unstable


def plan_grasp(
    part: Part, kind: str = "squeeze", tol: Tolerance = DEFAULT_TOLERANCE,
    method: str | None = None,
) -> GripperPlan:
    """A shortest squeeze or push-grasp plan orienting ``part`` up to the
    period of its transfer function (generic planner, spec Theorem 3.5).

    ``method`` picks the planner (:func:`partfeeder.planning.find_plan`); by
    default the output-sensitive algorithm of spec 3.3, O(k m log m), which
    applies to both kinds (their responses are step maps of winding 1).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> r = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> g = plan_grasp(r, "squeeze")
    >>> g.plan.length, round(g.period, 6), round(g.final_orientation, 6)
    (2, 3.141593, 1.570796)
    >>> plan_grasp(r, "pull")
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidInput: unknown grasp 'pull'; choose 'squeeze' or 'push-grasp'
    """
    _check_kind(kind)
    S = squeeze_function(part, tol)
    if kind == "squeeze":
        from partfeeder.feeders.jaw import plan_step_function

        S, _, _, plan = plan_step_function(S, name="squeeze", mode="squeeze", tol=tol,
                                           method=method)
        transfer = StepMap.from_step_function(on_full_circle(S))
        return GripperPlan(part, kind, S, transfer, plan)
    transfer = push_grasp_function(part, tol)
    system = step_map_system(transfer, name="push-grasp", mode="push-grasp", tol=tol)
    return GripperPlan(part, kind, S, transfer, find_plan(system, method, tol))


def plan_squeeze(part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> GripperPlan:
    """A shortest squeeze plan (:func:`plan_grasp` with ``kind="squeeze"``).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> sq = Part.from_vertices([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> g = plan_squeeze(sq)
    >>> g.plan.length, round(g.period, 6)
    (1, 1.570796)
    """
    return plan_grasp(part, "squeeze", tol)


def plan_push_grasp(part: Part, tol: Tolerance = DEFAULT_TOLERANCE) -> GripperPlan:
    """A shortest push-grasp plan (:func:`plan_grasp` with ``kind="push-grasp"``).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> sq = Part.from_vertices([[0, 0], [2, 0], [2, 2], [0, 2]], center_of_mass=[0.7, 0.9])
    >>> g = plan_push_grasp(sq)       # the pushing jaw sees the off-centre centre of mass
    >>> round(g.period, 6), round(plan_squeeze(sq).period, 6)
    (6.283185, 1.570796)
    """
    return plan_grasp(part, "push-grasp", tol)


# ----------------------------------------------------------- Goldberg greedy
@dataclass(frozen=True)
class GreedyPlan:
    """A plan from Goldberg's greedy algorithm.

    Attributes
    ----------
    reorientations : list of float
        ``length - 1`` reorientations (radians).
    widths : list of float
        The widths ``w_1 < w_2 < ...`` of the intervals grown backwards: a
        set of orientations spread over less than ``w_i`` is collapsed by
        ``i`` actions.
    final_orientation : float
        In ``[0, circumference)`` of the map it was planned on.
    """

    reorientations: list[float]
    widths: list[float]
    final_orientation: float

    @property
    def length(self) -> int:
        return len(self.reorientations) + 1


def greedy_plan(H: StepMap, tol: Tolerance = DEFAULT_TOLERANCE) -> GreedyPlan:
    """Goldberg's greedy plan for a monotonic step map on its own circle.

    Backward phase: ``w_1`` is the widest step; ``w_{i+1}`` is the widest
    union of consecutive steps ``j..k`` whose image spread
    ``value[k] - value[j]`` is less than ``w_i - tol.margin`` (the margin the
    generic planner keeps).  The plan length is ``1 + i`` for the first ``i``
    with ``w_i`` exceeding the spread of all states (after a first action on
    an unknown orientation).  Forward phase: each reorientation centres the
    current arc of possible orientations in the next interval.  Apply it to
    a quotient map (:meth:`StepMap.quotient`) to orient up to symmetry.

    Raises
    ------
    NoDesignExists
        If the widths stop growing (only for a map with a period it was not
        reduced by).

    Examples
    --------
    >>> from partfeeder.mechanics.steps import StepFunction
    >>> f = StepFunction.from_steps([0.0, 1.5708], [-0.3218, 0.3218], circumference=np.pi)
    >>> g = greedy_plan(StepMap.from_step_function(f))
    >>> g.length, round(g.final_orientation, 4)
    (2, 1.5708)
    """
    C = H.circumference
    L = np.asarray(H.lower)
    U = np.asarray(H.upper)
    N = H.n_steps
    x = H.states
    m = len(x)
    if m == 1:
        return GreedyPlan([], [], float(x[0]))
    gaps = np.diff(np.append(x, x[0] + C))
    g = int(np.argmax(gaps))
    spread_all = C - float(gaps[g])
    J = np.arange(2 * N)
    VV = H.lifted_value(J)
    UU = U[np.mod(J, N)] + C * np.floor_divide(J, N)
    V = VV[:N]
    widths: list[float] = []
    ivals: list[tuple[float, float]] = []
    k0 = int(np.argmax(U - L))
    w = float(U[k0] - L[k0])
    widths.append(w)
    ivals.append((float(L[k0]), float(U[k0])))
    while not spread_all < w - tol.margin:
        k = np.searchsorted(VV, V + (w - tol.margin), side="left") - 1
        k = np.minimum(k, np.arange(N) + N - 1)
        width = UU[k] - L
        j = int(np.argmax(width))
        if width[j] <= w + tol.angle:
            raise NoDesignExists("greedy plan: the intervals stopped growing (periodic map)")
        w = float(width[j])
        widths.append(w)
        ivals.append((float(L[j]), float(UU[k[j]])))
    # forward phase
    pts = x[(g + 1) % m] + np.mod(x - x[(g + 1) % m], C)  # the states as one arc
    reo: list[float] = []
    for lo, hi in reversed(ivals):
        a, b = float(pts.min()), float(pts.max())
        alpha = 0.5 * (lo + hi) - 0.5 * (a + b)
        alpha = alpha - C * math.floor(alpha / C + 0.5)  # into [-C/2, C/2)
        reo.append(alpha)
        pts = np.unique(H.lifted_value(H.index(pts + alpha)))
    final = float(np.mod(pts[0], C))
    return GreedyPlan(reo, widths, final)


def goldberg_plan(
    part: Part, kind: str = "squeeze", tol: Tolerance = DEFAULT_TOLERANCE
) -> GreedyPlan:
    """Goldberg's greedy plan for ``part`` on the quotient circle of its
    transfer function (squeeze or push-grasp).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> r = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> goldberg_plan(r).length == plan_squeeze(r).plan.length
    True
    """
    _check_kind(kind)
    if kind == "squeeze":
        fq, _ = quotient(squeeze_function(part, tol), tol)
        Hq = StepMap.from_step_function(fq)
    else:
        Hq, _ = push_grasp_function(part, tol).quotient(tol)
    return greedy_plan(Hq, tol)


# --------------------------------------------------------------- reporting
def squeeze_plan_json(gp: GripperPlan, verified: bool, model: str | None = None) -> dict[str, Any]:
    """The ``partfeeder/squeeze-plan@1`` object (docs/formats.md): the common
    fields plus ``kind``, ``reorientations``, ``squeezes`` (plan length),
    per-step intervals and margins."""
    from partfeeder.io.design_json import common_fields

    d = common_fields(SCHEMA, gp.part, gp.stable_orientations, gp.period,
                      gp.final_orientation, verified, model or MODEL[gp.kind])
    d.update(
        {
            "kind": gp.kind,
            "reorientations": gp.reorientations,
            "squeezes": gp.plan.length,
            "symmetry_order": gp.plan.system.symmetry,
            "oriented_up_to_symmetry": gp.symmetric,
            "orientation": "contact direction of jaw 1"
            + (" (the pushing jaw)" if gp.kind == "push-grasp" else ""),
            "steps": plan_steps_json(gp.plan),
            "min_margin": gp.plan.min_margin if gp.plan.length > 1 else None,
            "planner": gp.plan.planner or None,
        }
    )
    return d


def verify(gp: GripperPlan, n_random: int = VERIFY_RANDOM_STARTS, seed: int = 0,
           tol: Tolerance = DEFAULT_TOLERANCE) -> PushSimulation:
    """Simulate a plan exactly (:mod:`partfeeder.simulation.squeeze`) from the
    middle and both ends of every basin of its first action (the steps of the
    transfer function and, for a push-grasp, of the push function) and from
    ``n_random`` random orientations; never from the step data of the plan.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> r = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> sim = verify(plan_grasp(r, "push-grasp"), n_random=50)
    >>> sim.verified, len(sim.initial) > 50
    (True, True)
    """
    from partfeeder.simulation.squeeze import simulate_grasp_plan

    b = [gp.basin_boundaries]
    if gp.kind == "push-grasp":
        b.append(push_function(gp.part, tol).unstable)
    return simulate_grasp_plan(gp.part, gp.kind, gp.reorientations, gp.period,
                               gp.final_orientation, n_random=n_random, seed=seed, tol=tol,
                               unstable=np.concatenate(b))


def resimulate(data: dict[str, Any], n_random: int = 1000, seed: int = 0) -> dict[str, Any]:
    """Re-run a saved squeeze or push-grasp plan in its exact model
    (``partfeeder simulate``)."""
    from partfeeder.io.design_json import part_from_design
    from partfeeder.simulation.squeeze import simulate_grasp_plan

    part = part_from_design(data)
    try:
        kind = str(data.get("kind", "squeeze"))
        reo = [float(a) for a in data["reorientations"]]
        period = float(data["period"])
        final = float(data["final_orientation"])
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidDesign(f"squeeze plan is missing or has a bad field: {exc}") from exc
    if kind not in KINDS:
        raise InvalidDesign(f"squeeze plan has unknown kind {kind!r}")
    if not (0 < period <= 2 * math.pi + DEFAULT_TOLERANCE.angle):
        raise InvalidDesign(f"squeeze plan has a bad period {period!r}")
    sim = simulate_grasp_plan(part, kind, reo, period, final, n_random=n_random, seed=seed)
    return {
        "schema": "partfeeder/simulation@1",
        "design_schema": SCHEMA,
        "kind": kind,
        "model": MODEL[kind],
        "initial_orientations": sim.initial.tolist(),
        "final_orientations": sim.final.tolist(),
        "expected_final_orientation": final,
        "period": period,
        "success_rate": sim.success_rate,
        "verified": sim.verified,
    }
