"""Angles: the constants and the wrapping every module shares.

Angles are radians, counter-clockwise (docs/formats.md); orientations live
on the circle ``[0, 2*pi)`` (R.-P. Berretty, *Geometric design of part
feeders*, PhD thesis, Utrecht University, 2000, §2.1).

Examples
--------
>>> round(TWO_PI, 6), wrap_angle(-math.pi), round(wrap_angle(3 * math.pi / 2), 6)
(6.283185, 3.141592653589793, -1.570796)
>>> round(wrap_positive(-HALF_PI), 6)
4.712389
"""

from __future__ import annotations

import math

__all__ = ["TWO_PI", "HALF_PI", "wrap_angle", "wrap_positive"]

#: a full turn
TWO_PI = 2.0 * math.pi
#: a quarter turn
HALF_PI = 0.5 * math.pi


def wrap_angle(a: float) -> float:
    """Angle in ``(-pi, pi]`` (``math.remainder``, exact)."""
    r = math.remainder(a, TWO_PI)
    return math.pi if r == -math.pi else r


def wrap_positive(a: float) -> float:
    """Angle in ``[0, 2*pi)``."""
    r = a % TWO_PI
    return 0.0 if r == TWO_PI else r
