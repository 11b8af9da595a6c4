"""Exact quasi-static simulation of frictionless pushing (spec 2.1.2, 2.2.1).

Independent of :func:`partfeeder.mechanics.push.push_function`: it follows the
part's rotation contact by contact.  With a vertex in contact the part turns
away from the vertex's maximum of the radius function until an edge lies flush
on the jaw; Mason's rule (spec 2.1.2) then says the edge is stable when the
centre of mass projects strictly inside it, and otherwise the part keeps
rolling over the end point on the centre of mass's side.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.geometry.part import Part
from partfeeder.mechanics.push import edge_classes, edge_contact_directions
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "simulate_push", "SuccessRate", "PushSimulation", "simulate_action_plan",
    "simulate_push_plan", "initial_orientations",
]

TWO_PI = 2 * math.pi


def _in_ccw(a: float, lo: float, hi: float) -> bool:
    """Whether angle a is in the ccw arc (lo, hi]."""
    return 0 < (a - lo) % TWO_PI <= (hi - lo) % TWO_PI or (hi - lo) % TWO_PI == 0


def simulate_push(part: Part, phi: float, tol: Tolerance = DEFAULT_TOLERANCE,
                  offset: float = 0.0) -> float:
    """Final contact direction after pushing ``part`` with initial contact
    direction ``phi`` (quasi-static, frictionless; with ``offset`` the
    effective push direction is rotated by ``offset``, as for fences with
    friction)."""
    h = np.asarray(part.hull)
    c = np.asarray(part.center_of_mass)
    n = len(h)
    theta = edge_contact_directions(part)
    phi = phi % TWO_PI
    # edge flush already?
    for k in range(n):
        if abs(math.remainder(phi - theta[k], TWO_PI)) <= tol.angle:
            e = k
            break
    else:
        # vertex k in contact: theta[k-1] < phi < theta[k]
        k = next(k for k in range(n) if _in_ccw(phi, float(theta[k - 1]), float(theta[k])))
        beta = math.atan2(c[1] - h[k][1], c[0] - h[k][0]) - offset
        # radius ~ cos(phi - beta): decreases away from beta
        e = k if math.remainder(phi - beta, TWO_PI) > 0 else (k - 1) % n
    # the edge lies flush; Mason's rule with the shared meta-stable predicate
    # (an edge with a half-step below tol.angle is not a resting edge)
    cls = edge_classes(part, tol, offset=offset)
    for _ in range(n + 1):
        if cls[e] == 0:
            return float(theta[e])
        e = (e + int(cls[e])) % n
    raise RuntimeError("push simulation did not settle")  # pragma: no cover


def initial_orientations(unstable: ArrayLike, n_random: int = 1000, seed: int = 0,
                         eps: float = 1e-6) -> NDArray[np.float64]:
    """Initial contact directions for verification: the middle and both ends
    of every step (basin) between the given boundaries, plus random ones."""
    b = np.sort(np.mod(np.asarray(unstable, dtype=np.float64), TWO_PI))
    nxt = np.roll(b, -1)
    nxt[-1] += TWO_PI
    mids = 0.5 * (b + nxt)
    rng = np.random.default_rng(seed)
    return np.concatenate([mids, b + eps, nxt - eps, rng.uniform(0, TWO_PI, n_random)]) % TWO_PI


class SuccessRate:
    """``verified`` and ``success_rate`` of a simulation result from its
    per-run boolean array ``ok`` (a field or a property of the subclass)."""

    ok: NDArray[np.bool_]

    @property
    def verified(self) -> bool:
        """Whether every simulated run ended as the design says."""
        return bool(np.all(self.ok))

    @property
    def success_rate(self) -> float:
        """The fraction of simulated runs that ended as the design says."""
        return float(np.mean(self.ok))


@dataclass(frozen=True)
class PushSimulation(SuccessRate):
    """Where each initial orientation ends."""

    initial: NDArray[np.float64]
    final: NDArray[np.float64]
    period: float
    expected: float

    @property
    def ok(self) -> NDArray[np.bool_]:  # type: ignore[override]
        d = np.mod(self.final - self.expected + self.period / 2, self.period) - self.period / 2
        return np.abs(d) <= 1e-6


def simulate_action_plan(
    action: Callable[[Part, float, Tolerance], float],
    part: Part,
    reorientations: list[float],
    period: float,
    expected: float,
    unstable: ArrayLike,
    *,
    n_random: int = 1000,
    seed: int = 0,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> PushSimulation:
    """Run a plan of one planar action (``action(part, phi, tol)`` is the
    final contact direction from contact direction ``phi``: a push, a squeeze,
    a push-grasp) from every basin between the ``unstable`` boundaries and from
    ``n_random`` random initial orientations; the first action meets the
    unknown orientation, each reorientation is followed by one more action.

    Examples
    --------
    >>> sq = Part.from_vertices([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> sim = simulate_action_plan(simulate_push, sq, [], math.pi / 2, 0.0,
    ...                            [math.pi / 4], n_random=20)
    >>> sim.verified, len(sim.initial)
    (True, 23)
    """
    init = initial_orientations(unstable, n_random, seed)
    fin = np.empty_like(init)
    for i, phi in enumerate(init):
        o = action(part, float(phi), tol)
        for a in reorientations:
            o = action(part, o + a, tol)
        fin[i] = o
    return PushSimulation(init, fin, period, expected)


def simulate_push_plan(
    part: Part,
    reorientations: list[float],
    period: float,
    expected: float,
    *,
    n_random: int = 1000,
    seed: int = 0,
    tol: Tolerance = DEFAULT_TOLERANCE,
    unstable: ArrayLike | None = None,
) -> PushSimulation:
    """Run a push plan from every basin and from random initial orientations."""
    if unstable is None:
        from partfeeder.mechanics.push import push_function

        unstable = push_function(part, tol).unstable
    return simulate_action_plan(simulate_push, part, reorientations, period, expected,
                                unstable, n_random=n_random, seed=seed, tol=tol)
