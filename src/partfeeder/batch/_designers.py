"""A thin stand-in for :mod:`partfeeder.devices` (same shape), used by the
batch runner until that module is available.

It calls the library the way the single-part commands in ``partfeeder.cli``
do: plan, verify in the exact model, build the ``--json`` object.  Option
names and units are those of the command-line options (degrees for angles).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from partfeeder.errors import InvalidInput, PartfeederError

__all__ = ["DEVICES", "Design", "Device", "Verification", "design", "get_device"]


class _Options(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PushOptions(_Options):
    robust: bool = Field(False, description="most robust among the shortest plans")
    robust_extra: int = Field(0, ge=0, description="pushes allowed over the shortest")


class SqueezeOptions(_Options):
    grasp: Literal["squeeze", "push-grasp"] = Field("squeeze", description="grasp kind")


class FencesOptions(_Options):
    friction: float = Field(0.0, ge=0.0, allow_inf_nan=False, description="Coulomb mu")
    angles: str | None = Field(None, description="modular fence angles, degrees, signed")
    alternate: bool = False
    min_angle: float = Field(0.0, ge=0.0, le=90.0, description="degrees")
    max_angle: float = Field(90.0, ge=0.0, le=90.0, description="degrees")
    max_same_side: int | None = Field(None, ge=1)
    belt_width: float | None = Field(None, gt=0.0, allow_inf_nan=False, description="part units")
    algorithm: str = "output-sensitive"
    exit_angle: str = Field("0", description="degrees, LEFT,RIGHT or 'measured'")
    robust: bool = False
    robust_extra: int = Field(0, ge=0)


class PullOptions(_Options):
    max_nodes: int = Field(200_000, ge=1)
    trials: int = Field(1000, ge=0, description="random initial configurations")


class TrapOptions(_Options):
    kind: str = Field(..., description="balcony | reverse-balcony | balcony-pair | gap | canyon "
                                       "| slot | polygon")
    track_width: float | None = Field(None, gt=0.0, allow_inf_nan=False, description="part units")
    feed: float | None = Field(None, description="orientation to feed, degrees")
    vertices: int = Field(4, ge=3)
    seed: int = 0


class Jaw3dOptions(_Options):
    trials: int = Field(1000, ge=1000, description="random initial orientations")
    seed: int = 0


class PlatesOptions(_Options):
    min_slope: float = Field(15.0, description="degrees")
    max_slope: float = Field(75.0, description="degrees")
    min_fence: float = Field(5.0, description="degrees")
    max_fence: float = Field(85.0, description="degrees")
    friction: float = Field(0.0, ge=0.0, allow_inf_nan=False)
    trials: int = Field(1000, ge=1000)
    seed: int = 0


@dataclass(frozen=True)
class Verification:
    """How a design was checked: starts tried, share that ended right, model."""

    starts: int
    success_rate: float
    model: str


@dataclass(frozen=True)
class Design:
    """A verified design: its device, part, options, JSON and raw object."""

    device: str
    part: Any
    options: dict[str, Any]
    verification: Verification
    raw: Any
    data: dict[str, Any]

    def to_json(self) -> dict[str, Any]:
        """The object ``partfeeder <command> PART --json`` prints."""
        return self.data


@dataclass(frozen=True)
class Device:
    """One feeder kind: name, the kind of part it takes, options, designer."""

    name: str
    part_kind: Literal["planar", "polyhedral"]
    summary: str
    schema: str
    options: type[BaseModel]
    _run: Callable[[Any, Any], tuple[Any, Verification, dict[str, Any]]]

    def design(self, part: Any, **options: Any) -> Design:
        """Validate ``options``, design, verify; see :func:`design`."""
        try:
            opts = self.options(**options)
        except ValidationError as exc:
            err = exc.errors()[0]
            loc = ".".join(str(x) for x in err.get("loc", ())) or "options"
            raise InvalidInput(f"{self.name} option {loc}: {err.get('msg')}") from None
        raw, ver, data = self._run(part, opts)
        return Design(self.name, part, opts.model_dump(), ver, raw, data)


def _unverified(what: str, name: str, rate: float) -> PartfeederError:
    return PartfeederError(f"internal check failed: the {what} for {name!r} did not verify "
                           f"({rate:.1%} of initial orientations) — please report this part")


def _push(part: Any, o: Any) -> tuple[Any, Verification, dict[str, Any]]:
    from partfeeder.feeders.jaw import MODEL, plan_push, push_plan_json
    from partfeeder.simulation.push import simulate_push_plan

    pp = plan_push(part, robust=o.robust or o.robust_extra > 0, robust_extra=o.robust_extra)
    sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                             unstable=pp.function.unstable)
    if not sim.verified:
        raise _unverified("push plan", part.name, sim.success_rate)
    return pp, Verification(len(sim.initial), sim.success_rate, MODEL), \
        push_plan_json(pp, True, MODEL)


def _squeeze(part: Any, o: Any) -> tuple[Any, Verification, dict[str, Any]]:
    from partfeeder.feeders.gripper import MODEL, plan_grasp, squeeze_plan_json, verify

    gp = plan_grasp(part, o.grasp)
    sim = verify(gp)
    if not sim.verified:
        raise _unverified(f"{o.grasp} plan", part.name, sim.success_rate)
    return gp, Verification(len(sim.initial), sim.success_rate, MODEL[o.grasp]), \
        squeeze_plan_json(gp, True)


def _fences(part: Any, o: Any) -> tuple[Any, Verification, dict[str, Any]]:
    from partfeeder.cli.fences import parse_angles, parse_exit_angle
    from partfeeder.feeders.fences.design import design_and_verify
    from partfeeder.feeders.fences.model import FenceModel

    model = FenceModel(
        friction=o.friction, min_angle=math.radians(o.min_angle),
        max_angle=math.radians(o.max_angle),
        angles=parse_angles(o.angles) if o.angles is not None else None,
        exit_angle=parse_exit_angle(o.exit_angle),
        tip_exit_angle=0.0 if o.exit_angle.strip().lower() == "measured" else None)
    d, sim, data = design_and_verify(
        part, model, belt_width=o.belt_width, algorithm=o.algorithm, alternate=o.alternate,
        max_same_side=o.max_same_side, robust=o.robust, robust_extra=o.robust_extra)
    return d, Verification(len(sim.initial), sim.success_rate, str(data["model"])), data


def _pull(part: Any, o: Any) -> tuple[Any, Verification, dict[str, Any]]:
    from partfeeder.feeders.finger import MODEL, plan_pull, pull_plan_json, verify

    pp = plan_pull(part, max_nodes=o.max_nodes)
    sim = verify(pp, n_random=o.trials)
    if not sim.verified:
        raise _unverified("pull plan", part.name, sim.success_rate)
    return pp, Verification(len(sim.final), sim.success_rate, MODEL), \
        pull_plan_json(pp, True, MODEL)


def _trap(part: Any, o: Any) -> tuple[Any, Verification, dict[str, Any]]:
    from partfeeder.traps import KINDS, trap_json
    from partfeeder.traps.design import design_trap
    from partfeeder.traps.model import MODEL
    from partfeeder.traps.tolerance import trap_tolerance

    if o.kind not in KINDS:
        raise InvalidInput(f"unknown trap kind {o.kind!r}; use one of {', '.join(KINDS)}")
    d = design_trap(part, o.kind, o.track_width, seed=o.seed, vertices=o.vertices,
                    feed=None if o.feed is None else math.radians(o.feed))
    if not d.verified:
        raise PartfeederError("internal check failed: design did not verify")
    i = [v.fed for v in d.verdicts].index(True)
    tt = trap_tolerance(d.trap, d.placements, i).to_dict()
    if d.kind == "gap":
        tt["shift_up"] = tt["shift_down"] = None
    return d, Verification(len(d.verdicts), 1.0, MODEL), trap_json(d, tt)


def _jaw3d(part: Any, o: Any) -> tuple[Any, Verification, dict[str, Any]]:
    from partfeeder.feeders.jaw3d import MODEL, jaw3d_json, plan_jaw3d, verify_plan

    plan = plan_jaw3d(part)
    sim = verify_plan(plan, o.trials, o.seed)
    if not sim.verified:
        raise _unverified("jaw plan", part.name, sim.success_rate)
    return plan, Verification(sim.n, sim.success_rate, MODEL), jaw3d_json(plan, True, sim.n)


def _plates(part: Any, o: Any) -> tuple[Any, Verification, dict[str, Any]]:
    from partfeeder.feeders.plates import (
        MODEL,
        PlateLimits,
        design_plates,
        plate_design_json,
        verify_design,
    )

    vals = (o.min_slope, o.max_slope, o.min_fence, o.max_fence)
    if not all(math.isfinite(v) for v in vals):
        raise InvalidInput("slope and fence limits must be finite numbers of degrees")
    d = design_plates(part, PlateLimits(*(math.radians(v) for v in vals), friction=o.friction))
    sim = verify_design(d, o.trials, o.seed)
    if not sim.verified:
        raise _unverified("plate design", part.name, sim.success_rate)
    return d, Verification(sim.n, sim.success_rate, MODEL), plate_design_json(d, True, sim.n)


DEVICES: Mapping[str, Device] = {
    d.name: d for d in (
        Device("push", "planar", "shortest push plan for a jaw (spec 2.2)",
               "partfeeder/push-plan@1", PushOptions, _push),
        Device("squeeze", "planar", "squeeze or push-grasp plan for a gripper",
               "partfeeder/squeeze-plan@1", SqueezeOptions, _squeeze),
        Device("fences", "planar", "fences over a conveyor belt (spec ch. 3)",
               "partfeeder/fence-design@1", FencesOptions, _fences),
        Device("pull", "planar", "pull plan for an inside-out finger (spec ch. 4)",
               "partfeeder/pull-plan@1", PullOptions, _pull),
        Device("trap", "planar", "a bowl-feeder trap (spec ch. 6)",
               "partfeeder/trap-design@1", TrapOptions, _trap),
        Device("jaw3d", "polyhedral", "push plan for the two-plane jaw (spec 5.2-5.3)",
               "partfeeder/jaw3d-plan@1", Jaw3dOptions, _jaw3d),
        Device("plates", "polyhedral", "plates with fences (spec 5.4)",
               "partfeeder/plate-design@1", PlatesOptions, _plates),
    )
}


def get_device(name: str) -> Device:
    """The device called ``name``; unknown names raise InvalidInput."""
    try:
        return DEVICES[name]
    except KeyError:
        raise InvalidInput(f"unknown device {name!r}; choose from {', '.join(DEVICES)}") \
            from None


def design(name: str, part: Any, **options: Any) -> Design:
    """Design, verify and describe a feeder of device ``name`` for ``part``."""
    return get_device(name).design(part, **options)
