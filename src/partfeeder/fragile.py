"""Warnings for designs that are verified but fragile to build.

A design is verified in its idealised model; a user still builds it with
angle and length errors.  Two thresholds say when the printed design is
fragile: a smallest margin (half the admissible interval of the tightest
action, R.-P. Berretty, *Geometric design of part feeders*, PhD thesis,
Utrecht University, 2000, §3.5) under one degree, and a trap that tolerates
a change of its size under 5 % of the part's diameter (§6.4).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

__all__ = ["MIN_MARGIN_DEG", "MIN_TRAP_TOLERANCE", "margin_warning", "trap_tolerance_warning"]

#: a smallest margin below this many degrees is fragile
MIN_MARGIN_DEG = 1.0
#: a trap tolerance below this share of the part's diameter is fragile
MIN_TRAP_TOLERANCE = 0.05


def margin_warning(margin: float | None, robust_option: str = "--robust") -> str | None:
    """A sentence when the smallest margin ``margin`` (radians) is under
    :data:`MIN_MARGIN_DEG`, else ``None``.

    >>> margin_warning(math.radians(0.4))
    'smallest margin 0.40° is under 1°: an angle error that small changes where the part ends; try --robust or a longer plan (--robust-extra K)'
    >>> margin_warning(math.radians(5)) is None
    True
    """  # noqa: E501
    if margin is None or not math.isfinite(margin) or math.degrees(margin) >= MIN_MARGIN_DEG:
        return None
    return (f"smallest margin {max(math.degrees(margin), 0.0):.2f}° is under "
            f"{MIN_MARGIN_DEG:g}°: an angle error that small changes where the part ends; try "
            f"{robust_option} or a longer plan (--robust-extra K)")


def trap_tolerance_warning(tol: Mapping[str, float | None], diameter: float,
                           units: str = "mm") -> str | None:
    """A sentence when a trap's tolerance (``grow``, ``shrink``, ``shift_up``,
    ``shift_down`` in the part's units) is under :data:`MIN_TRAP_TOLERANCE`
    part diameters in some direction, else ``None``.

    >>> trap_tolerance_warning({"grow": 2.0, "shrink": 0.02}, 60.0)
    'the trap tolerates only 0.02 mm (0.00033 part diameters) of shrink: cut it to better than that, or choose another (--choose margin, --kind any)'
    """  # noqa: E501
    vals = {k: v for k, v in tol.items() if v is not None and math.isfinite(v)}
    if not vals or not diameter > 0:
        return None
    k, v = min(vals.items(), key=lambda kv: kv[1])
    if v >= MIN_TRAP_TOLERANCE * diameter:
        return None
    what = {"shift_up": "shift away from the railing",
            "shift_down": "shift towards the railing"}.get(k, k)
    return (f"the trap tolerates only {v:.3g} {units} ({v / diameter:.2g} part diameters) of "
            f"{what}: cut it to better than that, or choose another (--choose margin, --kind any)")
