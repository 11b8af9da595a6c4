"""The geometry of one push by a fence over a conveyor belt (spec 3.1).

A fence on the ``left`` or ``right`` side of the belt at angle ``theta``
(radians, docs/formats.md "Fences") pushes the part that the belt carries
into it; the *reorientation* of the push direction between two successive
fences is what the fence planner chooses (R.-P. Berretty, *Geometric design
of part feeders*, PhD thesis, Utrecht University, 2000, §3.1).  With Coulomb
friction ``mu`` on the fence, the effective push direction turns by
``arctan(mu)`` (spec 3.6): :func:`side_offset`.  The exact fence simulation
(:mod:`partfeeder.simulation.fences`) and the fence planner
(:mod:`partfeeder.feeders.fences.model`) share these definitions.
"""

from __future__ import annotations

import math

from partfeeder.angles import HALF_PI
from partfeeder.errors import InvalidInput

__all__ = ["SIDES", "HALF_PI", "ExitAngle", "check_side", "exit_angle_of", "reorientation",
           "fence_angle", "side_offset"]

SIDES: tuple[str, str] = ("left", "right")


def check_side(side: str) -> None:
    """Raise :class:`~partfeeder.errors.InvalidInput` unless ``side`` is a fence side."""
    if side not in SIDES:
        raise InvalidInput(f"fence side must be 'left' or 'right', not {side!r}")


#: an exit angle: one value for both sides, or ``(left, right)``
ExitAngle = float | tuple[float, float]


def exit_angle_of(exit_angle: ExitAngle, side: str) -> float:
    """The exit angle of a fence on ``side``: ``exit_angle`` itself if it is
    one number, else its ``left`` or ``right`` entry.

    Examples
    --------
    >>> exit_angle_of(0.01, "right"), exit_angle_of((0.004, -0.004), "right")
    (0.01, -0.004)
    """
    if side != "left" and side != "right":
        check_side(side)  # raises
    if type(exit_angle) is float:  # the common case first: float() of it is itself
        return exit_angle
    if isinstance(exit_angle, tuple | list):
        return float(exit_angle[0] if side == "left" else exit_angle[1])
    return float(exit_angle)


def reorientation(prev_side: str, angle: float, exit_angle: ExitAngle = 0.0) -> float:
    """Reorientation of the push direction into a fence of ``angle`` (radians)
    that follows a fence on ``prev_side`` (spec 3.1, docs/formats.md); the exit
    angle (one value, or ``(left, right)``) is that of ``prev_side``.

    Examples
    --------
    >>> round(reorientation("left", -math.pi / 4), 6), round(reorientation("right", 0.5), 6)
    (0.785398, -1.070796)
    >>> round(reorientation("right", 0.5, (0.004, -0.004)), 6)
    -1.066796
    """
    check_side(prev_side)
    base = HALF_PI if prev_side == "left" else -HALF_PI
    return angle + base - exit_angle_of(exit_angle, prev_side)


def fence_angle(prev_side: str, alpha: float, exit_angle: ExitAngle = 0.0) -> float:
    """The fence angle that realises reorientation ``alpha`` after a fence on
    ``prev_side``: the inverse of :func:`reorientation`.

    Examples
    --------
    >>> a = reorientation("right", -0.3, (0.004, -0.004))
    >>> round(fence_angle("right", a, (0.004, -0.004)), 12)
    -0.3
    """
    if prev_side == "left":
        base = HALF_PI
    elif prev_side == "right":
        base = -HALF_PI
    else:
        check_side(prev_side)  # raises
    return alpha - base + exit_angle_of(exit_angle, prev_side)


def side_offset(side: str, friction: float) -> float:
    """Rotation of the effective push direction on a fence of ``side`` with
    friction coefficient ``friction``: ``+arctan(mu)`` on a left fence,
    ``-arctan(mu)`` on a right fence (module docstring)."""
    check_side(side)
    phi = math.atan(friction)
    return phi if side == "left" else -phi
