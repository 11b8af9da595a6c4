"""The inside-out pulling finger (R.-P. Berretty, *Geometric design of part
feeders*, PhD thesis, Utrecht University, 2000, ch. 4): shortest pull plans,
verified."""

from __future__ import annotations

from typing import Any

from pydantic import Field, model_validator

from partfeeder.devices.record import Design, Device, Options, Verification, unverified
from partfeeder.errors import InvalidInput

__all__ = ["PullOptions", "design_pull", "DEVICE"]


class PullOptions(Options):
    """Options of ``partfeeder pull``."""

    max_nodes: int = Field(200_000, description="Effort bound of the search for non-monotonic "
                           "parts (a count of sets of stable vertices visited, >= 1).")
    trials: int = Field(1000, description="Random initial configurations simulated (besides "
                        "every basin); a count, >= 0.")

    @model_validator(mode="after")
    def _check(self) -> PullOptions:
        if self.max_nodes < 1:
            raise InvalidInput("--max-nodes must be at least 1")
        if self.trials < 0:
            raise InvalidInput("--trials must be non-negative")
        return self


def _build(part: Any, opts: Any, source: str | None) -> Design:
    from partfeeder.feeders.finger import MODEL, plan_pull, pull_plan_json, verify
    from partfeeder.io.jsonable import jsonable

    pp = plan_pull(part, max_nodes=opts.max_nodes)
    sim = verify(pp, n_random=opts.trials)
    if not sim.verified:
        raise unverified("pull plan", part.name, sim.success_rate, "initial configurations")
    data = jsonable(pull_plan_json(pp, True, MODEL))
    return Design("pull", part, opts, Verification(len(sim.final), sim.success_rate, MODEL),
                  pp, data, {"simulation": sim})


def design_pull(part: Any, *, max_nodes: int = 200_000, trials: int = 1000) -> Design:
    """A shortest pull plan for an inside-out pulling finger, verified in the
    exact model (spec §4.3-4.4): brings the finger to one stable vertex of
    ``part`` (up to symmetry) from any initial configuration.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> d = design_pull(Part.from_vertices([[0, 0], [4, 0], [1, 2]]), trials=100)
    >>> d.to_json()["schema"], d.verification.verified
    ('partfeeder/pull-plan@1', True)
    """
    return DEVICE.design(part, max_nodes=max_nodes, trials=trials)


DEVICE = Device(
    name="pull",
    part_kind="planar",
    summary="Shortest pull plan for an inside-out pulling finger.",
    schema="partfeeder/pull-plan@1",
    options=PullOptions,
    build=_build,
    resimulate="partfeeder.feeders.finger:resimulate",
    section="ch. 4",
)
