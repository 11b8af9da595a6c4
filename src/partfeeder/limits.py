"""Explicit limits on input sizes and option values.

Every command refuses an input beyond one of these limits with one line
(:class:`~partfeeder.errors.InvalidInput` or
:class:`~partfeeder.errors.InvalidPart`, exit status 2) instead of running
for hours or overflowing.  They are generous for real parts: a polygon of
100,000 vertices (a finely discretised outline) is accepted and planned in
seconds; see ``docs/reliability.md`` for the measurements behind them.

Sizes are relative where that is what matters: a part's size must lie in
``[min_size, coordinate]`` part units, so that products of three coordinates
(areas times lengths in the planners) neither overflow nor underflow.

Examples
--------
>>> from partfeeder.limits import LIMITS
>>> LIMITS.check_int("--seed", 7, 0, LIMITS.seed)
7
>>> LIMITS.check_int("--seed", -1, 0, LIMITS.seed)
Traceback (most recent call last):
...
partfeeder.errors.InvalidInput: --seed must be an integer in [0, 4294967295], not -1
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from partfeeder.errors import InvalidInput, InvalidPart

__all__ = ["Limits", "LIMITS"]


@dataclass(frozen=True)
class Limits:
    """The limits (see module docstring); one instance, :data:`LIMITS`."""

    #: vertices of a planar part (after reading, before cleaning)
    polygon_vertices: int = 100_000
    #: vertices and faces of a mesh (a polyhedral part)
    mesh_vertices: int = 50_000
    mesh_faces: int = 100_000
    #: largest absolute coordinate, and smallest part size (part units)
    coordinate: float = 1e60
    min_size: float = 1e-60
    #: reorientations (actions) in a design file given to ``simulate``/``validate``
    plan_length: int = 10_000
    #: ``--robust-extra``: actions beyond the shortest plan (the search grows
    #: exponentially with it)
    robust_extra: int = 8
    #: ``--trials``, ``--random`` and other Monte-Carlo counts
    trials: int = 1_000_000
    #: ``--seed`` (numpy's SeedSequence accepts any integer >= 0; 32 bits suffice)
    seed: int = 2**32 - 1
    #: segments per part outline when discretising arcs (``--chord-tolerance``)
    arc_points: int = 100_000
    #: largest belt width, in part diameters
    belt_width: float = 10_000.0
    #: nesting depth of JSON files
    json_depth: int = 64

    # ----------------------------------------------------------------- checks
    @staticmethod
    def check_int(what: str, value: object, lo: int, hi: int) -> int:
        """``value`` as an int in ``[lo, hi]``, else :class:`InvalidInput`."""
        ok = isinstance(value, int) and not isinstance(value, bool) and lo <= value <= hi
        if not ok:
            raise InvalidInput(f"{what} must be an integer in [{lo}, {hi}], not {value!r}")
        return int(value)  # type: ignore[arg-type]

    @staticmethod
    def check_float(what: str, value: object, lo: float, hi: float, *,
                    open_lo: bool = False) -> float:
        """``value`` as a finite float in ``[lo, hi]`` (``(lo, hi]`` with
        ``open_lo``), else :class:`InvalidInput`."""
        try:
            x = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            x = math.nan
        ok = math.isfinite(x) and (x > lo if open_lo else x >= lo) and x <= hi
        if not ok:
            br = "(" if open_lo else "["
            raise InvalidInput(f"{what} must be a number in {br}{lo:g}, {hi:g}], not {value!r}")
        return x

    @staticmethod
    def check_count(kind: str, name: str, what: str, count: int, limit: int) -> None:
        """Refuse a part with more than ``limit`` ``what`` (vertices, faces)."""
        if count > limit:
            err = InvalidPart if kind == "part" else InvalidInput
            raise err(f"{kind} {name!r} has {count} {what}; the limit is {limit}")


LIMITS = Limits()
