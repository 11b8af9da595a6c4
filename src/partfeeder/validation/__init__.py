"""Validation of designs beyond their idealised models.

- :mod:`partfeeder.validation.tolerance`: Monte Carlo over manufacturing
  tolerances (part shape, centre of mass, action angles, fence positions,
  friction), re-simulating every perturbed design in its exact model.
- the most robust plans are planned by :mod:`partfeeder.planning.robust`
  (``find_plan(system, robust=True)``); :mod:`partfeeder.validation.robust`
  re-exports its names.
- :mod:`partfeeder.validation.physics`: runs a design in a rigid-body physics
  engine (pymunk for conveyor fences, MuJoCo for plates).
- :mod:`partfeeder.validation.report`: the ``partfeeder/validation@1`` object.
"""

from partfeeder.validation.tolerance import (
    DEFAULT_SPEC,
    ToleranceResult,
    ToleranceSpec,
    monte_carlo,
    wilson_interval,
)

__all__ = [
    "DEFAULT_SPEC",
    "ToleranceResult",
    "ToleranceSpec",
    "monte_carlo",
    "wilson_interval",
]
