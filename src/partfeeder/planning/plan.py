"""Plans returned by the generic planners."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from partfeeder.planning.system import TransferSystem

__all__ = ["PlanStep", "Plan", "OrientingPlan"]


@dataclass(frozen=True)
class PlanStep:
    """One action of a plan.

    Attributes
    ----------
    mode : str
        The type of the action (``"push"``, ``"left"``, ...).
    reorientation : float or None
        The chosen reorientation (radians), the midpoint of ``interval``;
        ``None`` for the first action, which meets an unknown state.
    interval : (float, float) or None
        The open interval of reorientations that all map the possible states
        before this action into the states the plan expects after it.
    margin : float
        Distance of ``reorientation`` to the interval's ends (half its width);
        ``inf`` for the first action.
    possible : tuple of int
        State indices possible after this action (exact, from the model).
    """

    mode: str
    reorientation: float | None
    interval: tuple[float, float] | None
    margin: float
    possible: tuple[int, ...]


@dataclass(frozen=True)
class Plan:
    """A sequence of actions that brings every state to one state (up to the
    system's symmetry).  ``planner`` names the algorithm that found it (set by
    :func:`partfeeder.planning.find_plan`; empty when built directly)."""

    system: TransferSystem
    steps: tuple[PlanStep, ...]
    planner: str = ""

    @property
    def length(self) -> int:
        """Number of actions (pushes, fences, pulls)."""
        return len(self.steps)

    @property
    def reorientations(self) -> list[float]:
        """The ``length - 1`` reorientations (docs/formats.md)."""
        return [float(s.reorientation) for s in self.steps[1:] if s.reorientation is not None]

    @property
    def final_state(self) -> int:
        return self.steps[-1].possible[0]

    @property
    def min_margin(self) -> float:
        return min((s.margin for s in self.steps[1:]), default=float("inf"))

    def run(self, states: np.ndarray | None = None) -> np.ndarray:
        """Apply the plan's chosen reorientations in the discrete model to every
        state possible after the first action (or the given ones); returns
        final states."""
        sysm = self.system
        s = np.asarray(self.steps[0].possible) if states is None else np.asarray(states)
        for st in self.steps[1:]:
            assert st.reorientation is not None
            s = sysm.apply(s, st.mode, st.reorientation)
        return s


class OrientingPlan:
    """Mixin for a device's plan object that wraps a :class:`Plan` whose states
    are orientations: the period, reorientations and final orientation every
    one-mode device reports (docs/formats.md).  The subclass has a ``plan`` field."""

    plan: Plan

    @property
    def period(self) -> float:
        """Period of the transfer function: orientations are known up to it."""
        return float(self.plan.system.circumference)

    @property
    def reorientations(self) -> list[float]:
        """The ``k - 1`` reorientations of a ``k``-action plan (radians)."""
        return self.plan.reorientations

    @property
    def final_orientation(self) -> float:
        """The orientation every part ends in, in ``[0, period)``."""
        return float(self.plan.system.positions[self.plan.final_state])
