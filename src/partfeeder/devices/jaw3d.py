"""The generic two-plane jaw for polyhedral parts (R.-P. Berretty, *Geometric
design of part feeders*, PhD thesis, Utrecht University, 2000, §5.2-5.3):
push plans, verified from random orientations in the exact model."""

from __future__ import annotations

from typing import Any

from pydantic import Field, field_validator

from partfeeder.devices.record import Design, Device, Options, Verification, unverified
from partfeeder.errors import InvalidInput

__all__ = ["Jaw3DOptions", "check_trials", "design_jaw3d", "DEVICE"]


def check_trials(trials: int) -> int:
    """Every printed 3D plan is verified from at least 1000 random orientations."""
    if trials < 1000:
        raise InvalidInput(
            f"--trials must be at least 1000 (got {trials}): every printed plan "
            "is verified from at least 1000 random orientations"
        )
    return trials


class Jaw3DOptions(Options):
    """Options of ``partfeeder jaw3d``."""

    trials: int = Field(1000, description="Random initial orientations for verification (a "
                        "count, >= 1000).")
    seed: int = Field(0, description="Random seed of the verification.")

    @field_validator("trials")
    @classmethod
    def _trials(cls, v: int) -> int:
        return check_trials(v)


def _build(part: Any, opts: Any, source: str | None) -> Design:
    from partfeeder.feeders.jaw3d import MODEL, jaw3d_json, plan_jaw3d, verify_plan
    from partfeeder.io.jsonable import jsonable

    plan = plan_jaw3d(part)
    sim = verify_plan(plan, opts.trials, opts.seed)
    if not sim.verified:
        raise unverified("jaw plan", part.name, sim.success_rate)
    data = jsonable(jaw3d_json(plan, True, sim.n))
    return Design("jaw3d", part, opts, Verification(sim.n, sim.success_rate, MODEL),
                  plan, data, {"simulation": sim})


def design_jaw3d(part: Any, *, trials: int = 1000, seed: int = 0) -> Design:
    """A push plan for the generic two-plane jaw that orients the polyhedral
    ``part`` (spec §5.2-5.3), verified in the exact model from ``trials``
    uniform random orientations plus every stable orientation.

    Examples
    --------
    >>> from importlib.resources import files
    >>> from partfeeder.io.mesh import load_polyhedron
    >>> bracket = load_polyhedron(files("partfeeder") / "data" / "example_bracket.stl")
    >>> d = design_jaw3d(bracket)
    >>> d.to_json()["schema"], d.verification.starts >= 1000
    ('partfeeder/jaw3d-plan@1', True)
    """
    return DEVICE.design(part, trials=trials, seed=seed)


DEVICE = Device(
    name="jaw3d",
    part_kind="polyhedral",
    summary="Push plan for the generic two-plane jaw (polyhedral parts).",
    schema="partfeeder/jaw3d-plan@1",
    options=Jaw3DOptions,
    build=_build,
    resimulate="partfeeder.feeders.jaw3d:resimulate",
    section="§5.2-5.3",
)
