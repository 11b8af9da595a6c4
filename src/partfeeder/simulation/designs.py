"""Re-simulation of saved designs, by schema (``partfeeder simulate``).

Each device module provides ``resimulate(data, n_random, seed) -> dict``; this
table maps a design's ``schema`` to it.
"""

from __future__ import annotations

import importlib
from typing import Any

from partfeeder.errors import InvalidDesign

__all__ = ["SIMULATORS", "resimulate"]

SIMULATORS: dict[str, str] = {
    "partfeeder/push-plan@1": "partfeeder.feeders.jaw:resimulate",
    "partfeeder/squeeze-plan@1": "partfeeder.feeders.gripper:resimulate",
    "partfeeder/fence-design@1": "partfeeder.feeders.fences:resimulate",
    "partfeeder/pull-plan@1": "partfeeder.feeders.finger:resimulate",
    "partfeeder/trap-design@1": "partfeeder.traps:resimulate",
    "partfeeder/plate-design@1": "partfeeder.feeders.plates:resimulate",
    "partfeeder/jaw3d-plan@1": "partfeeder.feeders.jaw3d:resimulate",
}


def resimulate(data: dict[str, Any], n_random: int = 1000, seed: int = 0) -> dict[str, Any]:
    """Re-run a design in its exact model; returns a ``partfeeder/simulation@1`` report."""
    from partfeeder.io.schemas import validate_design

    validate_design(data)  # every field, before any is used
    schema = data.get("schema")
    target = SIMULATORS.get(str(schema))
    if target is None:
        raise InvalidDesign(f"unknown design schema {schema!r}")
    mod, fn = target.split(":")
    try:
        func = getattr(importlib.import_module(mod), fn)
    except (ImportError, AttributeError) as exc:
        raise InvalidDesign(
            f"designs of schema {schema!r} cannot be simulated by this version"
        ) from exc
    return func(data, n_random=n_random, seed=seed)  # type: ignore[no-any-return]
