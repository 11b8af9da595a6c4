"""Run a saved design in a rigid-body physics engine.

The spec's models are quasi-static; a physics engine adds inertia, friction
spread over the part's footprint and finite tip shapes.  This module only
dispatches, by design ``schema``, to the engine that can run that kind of
feeder, and summarises the runs the same way for all of them
(:class:`PhysicsResult`):

- ``partfeeder/fence-design@1``: the conveyor belt in pymunk,
  :func:`partfeeder.physics.conveyor.run_trials` on the layout of
  :func:`partfeeder.feeders.fences.layout.layout_fences` (spec 3.1);
- ``partfeeder/plate-design@1``: tilted plates with fences in MuJoCo 4.0.1,
  :func:`partfeeder.physics.plates.run_drops` (spec 5.4);
- ``partfeeder/trap-design@1``: a vibratory track section with the trap in
  MuJoCo 4.0.1, :func:`partfeeder.validation.traps.run_trap_physics`
  (spec 6.1).
- ``partfeeder/push-plan@1``, ``squeeze-plan@1`` (squeeze and push-grasp),
  ``pull-plan@1``: a jaw, a parallel-jaw gripper and the inside-out pulling
  finger on a table with footprint support friction in pymunk,
  :func:`partfeeder.physics.planar.run_planar_plan` (spec 2.2, 2.3, 4.1).

A run *succeeds* when the part leaves the feeder in the orientation the design
predicts (up to its period); for planar parts the final orientation is
classified by :func:`partfeeder.validation.tolerance.classify_final`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from partfeeder.errors import InvalidDesign, InvalidInput
from partfeeder.stats import PhysicsResult
from partfeeder.tolerance import ORIENTATION
from partfeeder.validation.tolerance import classify_final

__all__ = ["PhysicsResult", "ENGINES", "run_physics"]


def _fences(data: dict[str, Any], trials: int, seed: int,
            progress: Callable[[int], None] | None, **kw: Any) -> PhysicsResult:
    from partfeeder.validation.conveyor import run_fence_physics

    return run_fence_physics(data, trials, seed, progress=progress, **kw)


def _plates(data: dict[str, Any], trials: int, seed: int,
            progress: Callable[[int], None] | None, **kw: Any) -> PhysicsResult:
    from partfeeder.physics.plates import run_drops

    return run_drops(data, trials, seed, progress=progress, **kw)


def _traps(data: dict[str, Any], trials: int, seed: int,
           progress: Callable[[int], None] | None, **kw: Any) -> PhysicsResult:
    from partfeeder.validation.traps import run_trap_physics

    return run_trap_physics(data, trials, seed, progress=progress, **kw)


def _planar(data: dict[str, Any], trials: int, seed: int,
            progress: Callable[[int], None] | None, **kw: Any) -> PhysicsResult:
    """Push, squeeze / push-grasp and pull plans in pymunk
    (:func:`partfeeder.physics.planar.run_planar_plan`)."""
    import pymunk

    from partfeeder.physics.planar import run_planar_plan

    runs = run_planar_plan(data, trials, seed, progress=progress, **kw)
    if data.get("schema") == "partfeeder/push-plan@1":
        success = planar_success(list(runs.finals), data)
    else:
        # a squeeze can end with jaw 1 on a vertex (the flush edge on jaw 2),
        # a pull on a vertex: classify by the nearest stable orientation
        success = stable_success(list(runs.finals), data)
    notes = []
    mm = data.get("min_margin")
    fails = len(success) - sum(success)
    if fails and isinstance(mm, int | float):
        notes.append(
            f"{fails} of {len(success)} runs left the predicted orientation; the plan's smallest "
            f"margin is {math.degrees(mm):.2f}°: each action starts from the physical result of "
            "the previous one, whose residual misalignment (and, for large margins, the "
            "dynamics near unstable equilibria that quasi-static models ignore) adds up; plans "
            "with margins below about 1° are at risk (--robust-extra K)")
    if data.get("schema") == "partfeeder/squeeze-plan@1" and data.get("kind") == "push-grasp":
        from partfeeder.io.design_json import part_from_design

        narrow = narrow_squeeze_basins(part_from_design(data))
        if narrow:
            notes.append(
                "push-stable orientation(s) " + ", ".join(
                    f"{math.degrees(p):.2f}° ({math.degrees(d):.2f}° from a squeeze maximum)"
                    for p, d in narrow)
                + f" lie within {math.degrees(NARROW_SQUEEZE_BASIN):.1f}° of an unstable "
                "squeeze orientation: closing jaw 2 there carries the part over the maximum "
                "in pymunk (docs/validation.md), so a push-grasp through them ends elsewhere")
    return PhysicsResult(f"pymunk {pymunk.version}", runs.model, success, runs.finals,
                         tuple(notes), runs.extra)


#: a push-stable orientation closer than this (radians) to a local maximum of
#: the diameter function is not held by the squeeze that follows in physics
#: (docs/validation.md: 0 of 38 such squeezes ended as modelled)
NARROW_SQUEEZE_BASIN = math.radians(2.0)


def narrow_squeeze_basins(part: Any, limit: float = NARROW_SQUEEZE_BASIN
                          ) -> list[tuple[float, float]]:
    """Push-stable orientations (jaw-1 contact directions, spec 2.2.1) within
    ``limit`` of an unstable squeeze orientation (a local maximum of the
    diameter function, Goldberg 1993), with that distance.

    In the push-grasp ``H = S o P`` the part rests flush on jaw 1 in ``P``'s
    stable orientation before jaw 2 closes; when a maximum of the diameter
    function lies a degree away, the squeeze's basin on that side is a barrier
    of ``|D| (1 - cos delta)`` in jaw distance (0.02% of the chord at 1.2°),
    below any contact compliance, and physics crosses it.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> narrow_squeeze_basins(Part.from_vertices([[0, 0], [4, 0], [4, 1], [0, 1]]))
    []
    """
    from partfeeder.mechanics.push import push_function
    from partfeeder.mechanics.squeeze import on_full_circle, squeeze_function

    P = push_function(part)
    S2 = on_full_circle(squeeze_function(part))
    un = np.asarray(S2.unstable, dtype=np.float64)
    C = float(S2.circumference)
    out = []
    for p in np.asarray(P.stable, dtype=np.float64):
        if len(un) == 0:
            break
        d = float(np.min(np.abs((p - un + 0.5 * C) % C - 0.5 * C)))
        if d < limit:
            out.append((float(p), d))
    return out


def stable_success(finals: list[float | None], data: dict[str, Any]) -> tuple[bool, ...]:
    """Classify final orientations by the nearest of the plan's
    ``stable_orientations`` (squeeze: contact directions of jaw 1; pull:
    directions from the centre of mass to the stable vertex), against the
    plan's final orientation modulo its period.

    Examples
    --------
    >>> d = {"stable_orientations": [0.5, 2.0, 3.641592653589793], "final_orientation": 0.5,
    ...      "period": 3.141592653589793}
    >>> stable_success([0.51, 3.6, 2.1, None], d)
    (True, True, False, False)
    """
    dirs = np.asarray(data["stable_orientations"], dtype=np.float64)
    expected = float(data["final_orientation"])
    period = float(data.get("period", 2 * math.pi))
    out = []
    for f in finals:
        if f is None or not math.isfinite(f):
            out.append(False)
            continue
        d = np.abs(np.mod(dirs - f + math.pi, 2 * math.pi) - math.pi)
        v = float(dirs[int(np.argmin(d))])
        out.append(bool(abs((v - expected + period / 2) % period - period / 2) <= ORIENTATION))
    return tuple(out)


#: design schema -> physics runner ``(data, trials, seed, progress) -> PhysicsResult``
ENGINES: dict[str, Callable[..., PhysicsResult]] = {
    "partfeeder/fence-design@1": _fences,
    "partfeeder/plate-design@1": _plates,
    "partfeeder/trap-design@1": _traps,
    "partfeeder/push-plan@1": _planar,
    "partfeeder/squeeze-plan@1": _planar,
    "partfeeder/pull-plan@1": _planar,
}


def run_physics(
    data: dict[str, Any],
    trials: int,
    seed: int = 0,
    *,
    progress: Callable[[int], None] | None = None,
    **options: Any,
) -> PhysicsResult:
    """Run ``trials`` physics simulations of a design from random initial poses.

    Raises
    ------
    InvalidInput
        ``trials < 1``, or no physics engine models this kind of design.
    InvalidDesign
        The design's engine is not installed in this version.
    """
    if trials < 1:
        raise InvalidInput(f"--trials must be at least 1, not {trials}")
    schema = str(data.get("schema"))
    fn = ENGINES.get(schema)
    if fn is None:
        raise InvalidInput(
            f"no physics engine for designs of schema {schema!r}; --physics covers "
            + ", ".join(ENGINES))
    try:
        return fn(data, trials, seed, progress, **options)
    except ImportError as exc:
        raise InvalidDesign(f"physics for {schema!r} is not available: {exc}") from exc


def planar_success(finals: list[float | None], data: dict[str, Any]) -> tuple[bool, ...]:
    """Classify planar final orientations against the design's prediction."""
    hull = np.asarray(data["part"]["hull"], dtype=np.float64)
    expected = float(data["final_orientation"])
    period = float(data.get("period", 2 * math.pi))
    out = []
    for f in finals:
        if f is None or not math.isfinite(f):
            out.append(False)
        else:
            out.append(bool(classify_final(np.array([f]), hull, expected, period)[0]))
    return tuple(out)
