"""The pushing jaw (R.-P. Berretty, *Geometric design of part feeders*, PhD
thesis, Utrecht University, 2000, §2.2): shortest push plans, verified."""

from __future__ import annotations

from typing import Any

from pydantic import Field, field_validator

from partfeeder.devices.record import Design, Device, Options, Verification, unverified
from partfeeder.errors import InvalidInput

__all__ = ["PushOptions", "design_push", "DEVICE"]


class PushOptions(Options):
    """Options of ``partfeeder push``."""

    robust: bool = Field(False, description="The most robust among the shortest plans "
                         "(largest smallest margin).")
    robust_extra: int = Field(0, description="Most robust plan with this many more pushes than "
                              "the shortest (implies robust); a count of pushes, >= 0.")

    @field_validator("robust_extra")
    @classmethod
    def _extra(cls, v: int) -> int:
        if v < 0:
            raise InvalidInput(f"--robust-extra must be >= 0, not {v}")
        return v


def _build(part: Any, opts: Any, source: str | None) -> Design:
    from partfeeder.feeders.jaw import MODEL, plan_push, push_plan_json
    from partfeeder.io.jsonable import jsonable
    from partfeeder.simulation.push import simulate_push_plan

    robust = opts.robust or opts.robust_extra > 0
    pp = plan_push(part, robust=robust, robust_extra=opts.robust_extra)
    sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                             unstable=pp.function.unstable)
    if not sim.verified:
        raise unverified("push plan", part.name, sim.success_rate)
    data = jsonable(push_plan_json(pp, True, MODEL))
    return Design("push", part, opts, Verification(len(sim.initial), sim.success_rate, MODEL),
                  pp, data, {"simulation": sim})


def design_push(part: Any, *, robust: bool = False, robust_extra: int = 0) -> Design:
    """A shortest push plan for a pushing jaw, verified in the exact model
    (spec §2.2.2): orients ``part`` up to symmetry.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> d = design_push(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))
    >>> d.to_json()["pushes"], d.verification.verified
    (2, True)
    """
    return DEVICE.design(part, robust=robust, robust_extra=robust_extra)


DEVICE = Device(
    name="push",
    part_kind="planar",
    summary="Shortest push plan for a pushing jaw: orients the part up to symmetry.",
    schema="partfeeder/push-plan@1",
    options=PushOptions,
    build=_build,
    resimulate="partfeeder.feeders.jaw:resimulate",
    section="§2.2",
)
