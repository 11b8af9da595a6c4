"""The parallel-jaw gripper (Goldberg 1993; R.-P. Berretty, *Geometric design
of part feeders*, PhD thesis, Utrecht University, 2000, §2.2): shortest
squeeze and push-grasp plans, verified."""

from __future__ import annotations

from typing import Any

from pydantic import Field, field_validator

from partfeeder.devices.record import Design, Device, Options, Verification, unverified
from partfeeder.errors import InvalidInput

__all__ = ["SqueezeOptions", "design_squeeze", "DEVICE"]

GRASPS = ("squeeze", "push-grasp")


class SqueezeOptions(Options):
    """Options of ``partfeeder squeeze``."""

    grasp: str = Field("squeeze", description="'squeeze' (both jaws at once) or 'push-grasp' "
                       "(jaw 1 pushes first).")

    @field_validator("grasp")
    @classmethod
    def _grasp(cls, v: str) -> str:
        if v not in GRASPS:
            raise InvalidInput(f"unknown --grasp {v!r}; choose 'squeeze' or 'push-grasp'")
        return v


def _build(part: Any, opts: Any, source: str | None) -> Design:
    from partfeeder.feeders.gripper import MODEL, plan_grasp, squeeze_plan_json, verify
    from partfeeder.io.jsonable import jsonable

    gp = plan_grasp(part, opts.grasp)
    sim = verify(gp)
    if not sim.verified:
        raise unverified(f"{opts.grasp} plan", part.name, sim.success_rate)
    data = jsonable(squeeze_plan_json(gp, True))
    return Design("squeeze", part, opts,
                  Verification(len(sim.initial), sim.success_rate, MODEL[opts.grasp]),
                  gp, data, {"simulation": sim})


def design_squeeze(part: Any, *, grasp: str = "squeeze") -> Design:
    """A shortest squeeze (or push-grasp) plan for a parallel-jaw gripper,
    verified in the exact model: orients ``part`` up to the period of its
    squeeze function (at most 180°) or push-grasp function.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> d = design_squeeze(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))
    >>> d.to_json()["schema"], d.verification.verified
    ('partfeeder/squeeze-plan@1', True)
    """
    return DEVICE.design(part, grasp=grasp)


DEVICE = Device(
    name="squeeze",
    part_kind="planar",
    summary="Shortest squeeze or push-grasp plan for a parallel-jaw gripper.",
    schema="partfeeder/squeeze-plan@1",
    options=SqueezeOptions,
    build=_build,
    resimulate="partfeeder.feeders.gripper:resimulate",
    section="§2.2",
)
