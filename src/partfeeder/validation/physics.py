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
  :func:`partfeeder.physics.plates.run_drops` (spec 5.4).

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


#: design schema -> physics runner ``(data, trials, seed, progress) -> PhysicsResult``
ENGINES: dict[str, Callable[..., PhysicsResult]] = {
    "partfeeder/fence-design@1": _fences,
    "partfeeder/plate-design@1": _plates,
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
        ``trials < 1``, or no physics engine models this kind of design
        (push plans: a jaw is the spec's idealisation itself; use the
        tolerance analysis).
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
