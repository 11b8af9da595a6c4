"""Exact simulation of a part travelling along a fence design (spec 3.1, 3.6).

Independent of the planner's data structures: the part meets the first fence
with a continuous initial contact direction, is pushed contact by contact by
:func:`partfeeder.simulation.push.simulate_push` (with the friction offset of
that fence's side), leaves the fence with its stable edge turned to the exit
direction, and meets the next fence with the contact direction shifted by the
reorientation that the fence angles imply
(:func:`partfeeder.feeders.fences.model.reorientation`).

:func:`simulate_fence_traversal` follows one part contact by contact (the
reference); :func:`simulate_fence_design` moves every initial orientation
through the design together with one
:class:`~partfeeder.simulation.push.PushSimulator` per belt side (O(log n) per
fence and start).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from partfeeder.errors import InvalidDesign
from partfeeder.geometry.part import Part
from partfeeder.mechanics.fence import reorientation, side_offset
from partfeeder.simulation.push import (
    VERIFY_RANDOM_STARTS,
    PushSimulation,
    PushSimulator,
    initial_orientations,
    simulate_push,
)
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["simulate_fence_traversal", "simulate_fence_design"]


def simulate_fence_traversal(
    part: Part,
    fences: Sequence[tuple[str, float]],
    phi: float,
    *,
    friction: float = 0.0,
    exit_angle: float | tuple[float, float] = 0.0,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> list[float]:
    """Contact directions of the part after each fence, for initial contact
    direction ``phi`` with the first fence.

    ``exit_angle`` is the direction of the part's stable edge leaving a tip
    (radians ccw from downstream), one value or ``(left, right)``; the value
    of the side of the fence the part leaves applies.

    Examples
    --------
    >>> sq = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> [round(o, 4) for o in simulate_fence_traversal(sq, [("left", -0.8)], 1.2)]
    [1.5708]
    >>> [round(o, 4) for o in simulate_fence_traversal(
    ...     sq, [("left", -0.8), ("right", 0.4)], 1.2, exit_angle=(0.004, -0.004))]
    [1.5708, 4.7124]
    """

    if not fences:
        raise InvalidDesign("a fence design needs at least one fence")
    out = []
    prev = None
    o = float(phi)
    for side, angle in fences:
        if side not in ("left", "right"):
            raise InvalidDesign(f"fence side must be 'left' or 'right', not {side!r}")
        if prev is not None:
            o = o + reorientation(prev, float(angle), exit_angle)
        o = simulate_push(part, o, tol, offset=side_offset(side, friction))
        out.append(o)
        prev = side
    return out


def simulate_fence_design(
    part: Part,
    fences: Sequence[tuple[str, float]],
    period: float,
    expected: float,
    *,
    friction: float = 0.0,
    exit_angle: float | tuple[float, float] = 0.0,
    n_random: int = VERIFY_RANDOM_STARTS,
    seed: int = 0,
    unstable: ArrayLike | None = None,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> PushSimulation:
    """Run a fence design from every basin of the first fence's push function
    (middle and both ends) and from ``n_random`` random initial orientations.

    The result's ``verified`` says whether every run ends in ``expected``
    (up to ``period``).
    """
    if unstable is None:
        from partfeeder.mechanics.push import push_function

        unstable = push_function(part, tol, offset=side_offset(fences[0][0], friction)).unstable

    if not fences:
        raise InvalidDesign("a fence design needs at least one fence")
    for side, _angle in fences:
        if side not in ("left", "right"):
            raise InvalidDesign(f"fence side must be 'left' or 'right', not {side!r}")
    init = initial_orientations(unstable, n_random, seed)
    # one simulator per distinct friction offset (without friction both sides
    # push along the normal: offsets 0 and -0, the same simulator)
    by_offset: dict[float, PushSimulator] = {}
    sims = {}
    for side in sorted({s for s, _ in fences}):
        off = side_offset(side, friction)
        if off not in by_offset:
            by_offset[off] = PushSimulator(part, tol, offset=off)
        sims[side] = by_offset[off]
    first = sims[fences[0][0]]
    rest = [(sims[side], reorientation(prev, float(angle), exit_angle))
            for (prev, _), (side, angle) in zip(fences[:-1], fences[1:], strict=True)]
    if first.n <= _SCALAR_DISTINCT and len(init) <= 4 * _SCALAR_DISTINCT:
        # a small part: every start on Python floats (:meth:`PushSimulator.one`,
        # the same operations as the array call, without its cost per call)
        push = first.pusher()
        vals = [push(x) for x in init.tolist()]
        o = None if rest else np.array(vals, dtype=np.float64)
    else:
        o = first(init)
        vals = o.tolist() if rest else []
    if rest:
        # after the first fence every part rests on a stable edge: a few distinct
        # orientations, each pushed once through the rest (on Python floats,
        # :meth:`PushSimulator.one`, the same operations as the array call)
        distinct = list(dict.fromkeys(vals))
        if len(distinct) <= _SCALAR_DISTINCT:
            ends = distinct
            for sim, alpha in rest:
                push = sim.pusher()
                ends = [push(x + alpha) for x in ends]
            where = dict(zip(distinct, ends, strict=True))
            o = np.array([where[x] for x in vals], dtype=np.float64)
        else:
            arr = np.array(vals, dtype=np.float64) if o is None else o
            for sim, alpha in rest:
                arr = sim(arr + alpha)
            o = arr
    return PushSimulation(init, np.asarray(o, dtype=np.float64), float(period), float(expected))


#: up to this many distinct orientations after the first fence, the rest of a
#: design is simulated per orientation on Python floats
_SCALAR_DISTINCT = 64
