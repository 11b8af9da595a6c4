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
partfeeder.errors.InvalidInput: --seed must be >= 0 (at least 0, at most 4294967295), not -1
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from partfeeder.errors import InvalidInput, InvalidPart

__all__ = ["Limits", "LIMITS", "LENGTH_UNITS", "check_options"]


@dataclass(frozen=True)
class Limits:
    """The limits (see module docstring); one instance, :data:`LIMITS`."""

    #: vertices of a planar part (after reading, before cleaning)
    polygon_vertices: int = 100_000
    #: vertices and faces of a mesh (a polyhedral part)
    mesh_vertices: int = 50_000
    mesh_faces: int = 50_000
    #: largest absolute coordinate, and smallest part size (part units)
    coordinate: float = 1e60
    min_size: float = 1e-60
    #: reorientations (actions) in a design file given to ``simulate``/``validate``
    plan_length: int = 1_000
    #: ``--robust-extra``: actions beyond the shortest plan (the search grows
    #: exponentially with it)
    robust_extra: int = 8
    #: ``--trials``, ``--random`` and other Monte-Carlo counts
    trials: int = 1_000_000
    #: ``--seed`` (numpy's SeedSequence accepts any integer >= 0; 32 bits suffice)
    seed: int = 2**32 - 1
    #: segments per part outline when discretising arcs (``--chord-tolerance``)
    arc_points: int = 100_000
    #: Monte-Carlo trials in physics engines (seconds each, not microseconds)
    physics_trials: int = 100_000
    #: largest belt width, in part diameters
    belt_width: float = 10_000.0
    #: smallest chord tolerance for arcs, relative to the outline's size
    min_chord: float = 1e-9
    #: nesting depth of JSON files
    json_depth: int = 64
    #: worker processes (``serve --workers``, ``batch --jobs``, ``--dask-local``)
    workers: int = 1024

    # ----------------------------------------------------------------- checks
    @staticmethod
    def check_int(what: str, value: object, lo: int, hi: int) -> int:
        """``value`` as an int in ``[lo, hi]``, else :class:`InvalidInput`."""
        if not (isinstance(value, int) and not isinstance(value, bool)):
            raise InvalidInput(f"{what} must be an integer in [{lo}, {hi}], not {value!r}")
        if value < lo:
            raise InvalidInput(f"{what} must be >= {lo} (at least {lo}, at most {hi}), "
                               f"not {value!r}")
        if value > hi:
            raise InvalidInput(f"{what} must be at most {hi}, not {value!r}")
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


#: the length units partfeeder knows (those of DXF's $INSUNITS it reads)
LENGTH_UNITS = ("mm", "cm", "dm", "m", "um", "in", "ft", "yd", "mil", "microinch")


def check_options(options: dict[str, object]) -> None:
    """Range checks of the command-line options every command shares, by
    name (``seed``, ``trials``, ``robust_extra``, ``chord_tolerance``,
    ``belt_width``, ``track_width``, ``friction``, ...): one line
    (:class:`InvalidInput`) for a value out of range, before any work.

    Options that depend on the part (a belt width in part diameters, a chord
    tolerance relative to the outline) are checked again where the part is
    known.

    Examples
    --------
    >>> check_options({"trials": 10**20})
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidInput: --trials must be at most 1000000, not 100000000000000000000
    >>> check_options({"units": "furlong"})
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidInput: --units 'furlong' is not a supported unit; use one of mm, cm, dm, m, um, in, ft, yd, mil, microinch
    """  # noqa: E501
    L = LIMITS

    def opt(name: str) -> str:
        flag = "--" + name.replace("_", "-")
        return f"{flag} (the chord tolerance)" if name == "chord_tolerance" else flag

    ints = {
        "seed": (0, L.seed),
        "trials": (1, L.physics_trials if options.get("physics") else L.trials),
        "robust_extra": (0, L.robust_extra),
        "max_same_side": (1, L.plan_length),
        "vertices": (3, 1000),
        "max_nodes": (1, 10**8),
        # physics runs (seconds each) and STEP face indices
        "physics_trials": (0, L.physics_trials),
        "drops": (1, L.physics_trials),
        "jam_check": (0, L.physics_trials),
        "face": (0, L.mesh_faces),
        # worker processes (serve, batch)
        "workers": (1, L.workers),
        "jobs": (1, L.workers),
        "dask_local": (1, L.workers),
        "retries": (0, 100),
    }
    for name, (lo, hi) in ints.items():
        v = options.get(name)
        if v is None:
            continue
        if name == "trials" and isinstance(v, int) and v < 1:
            continue  # each command states its own smallest count
        L.check_int(opt(name), v, lo, hi)
    runs = options.get("physics")
    if isinstance(runs, int) and not isinstance(runs, bool):  # batch: physics runs per design
        L.check_int("--physics", runs, 0, L.physics_trials)
    positive = ("chord_tolerance", "belt_width", "track_width", "speed", "spacing")
    for name in positive:
        if options.get(name) is not None:
            L.check_float(opt(name), options[name], 0.0, L.coordinate, open_lo=True)
    finite = {"friction": (0.0, 10.0), "feed": (-360.0, 360.0), "min_angle": (-90.0, 90.0),
              "max_angle": (-90.0, 90.0), "min_slope": (0.0, 90.0), "max_slope": (0.0, 90.0),
              "min_fence": (0.0, 90.0), "max_fence": (0.0, 90.0)}
    for name, (lo, hi) in finite.items():  # type: ignore[assignment]
        if options.get(name) is not None:
            L.check_float(opt(name), options[name], lo, hi)
    plane = options.get("plane")
    if isinstance(plane, str) and plane not in ("xy", "yz", "zx"):
        raise InvalidInput(f"--plane: unknown plane {plane[:40]!r}: use one of xy, yz, zx")
    for name in ("tolerance", "angles", "exit_angle", "units", "grasp", "kind", "algorithm"):
        v = options.get(name)
        if isinstance(v, str) and len(v) > 10_000:
            raise InvalidInput(f"{opt(name)} is too long ({len(v)} characters)")
    units = options.get("units")
    if isinstance(units, str) and units not in LENGTH_UNITS:
        raise InvalidInput(f"--units {units[:40]!r} is not a supported unit; use one of "
                           f"{', '.join(LENGTH_UNITS)}")
