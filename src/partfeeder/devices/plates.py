"""Plates with fences for polyhedral parts (R.-P. Berretty, *Geometric design
of part feeders*, PhD thesis, Utrecht University, 2000, §5.4): plate-and-fence
designs, verified from random orientations in the exact model."""

from __future__ import annotations

import math
from typing import Any

from pydantic import Field, field_validator, model_validator

from partfeeder.devices.jaw3d import check_trials
from partfeeder.devices.record import Design, Device, FeedRateOptions, Verification, unverified
from partfeeder.errors import InvalidInput

__all__ = ["PlateOptions", "design_plates", "DEVICE"]


class PlateOptions(FeedRateOptions):
    """Options of ``partfeeder plates`` (angles in degrees)."""

    min_slope: float = Field(15.0, description="Smallest plate slope, degrees.")
    max_slope: float = Field(75.0, description="Largest plate slope, degrees.")
    min_fence: float = Field(5.0, description="Smallest |fence angle|, degrees.")
    max_fence: float = Field(85.0, description="Largest |fence angle|, degrees.")
    friction: float = Field(0.0, description="Part-plate friction coefficient the design must "
                            "slide with (dimensionless): every fence keeps 1.5 mu < tan(slope) "
                            "sin|angle| (docs/plates.md, Friction).")
    trials: int = Field(1000, description="Random initial orientations for verification (a "
                        "count, >= 1000).")
    seed: int = Field(0, description="Random seed of the verification.")
    physics: bool = Field(True, description="With MuJoCo installed: measure the hand-overs "
                          "in MuJoCo, drop the part `drops` times through the design and "
                          "return it only if >= 90% end in the predicted orientation "
                          "(docs/plates.md); false: spec 5.4's model only.")
    drops: int = Field(30, description="Seeded MuJoCo drops of the physics check (a count, "
                       ">= 10).")
    population: int | None = Field(None, description="Seeded MuJoCo drops that choose the "
                                   "plates: every candidate plate is run from the states they "
                                   "reach (a count, >= 10; default 60); 0: from every pose "
                                   "under three perturbations (docs/plates.md).")

    @field_validator("trials")
    @classmethod
    def _trials(cls, v: int) -> int:
        return check_trials(v)

    @model_validator(mode="after")
    def _check(self) -> PlateOptions:
        vals = (self.min_slope, self.max_slope, self.min_fence, self.max_fence)
        if not all(math.isfinite(v) for v in vals):
            raise InvalidInput("slope and fence limits must be finite numbers of degrees")
        if self.drops < 10:
            raise InvalidInput(f"--drops must be at least 10, not {self.drops}")
        if self.population is not None and (self.population < 0 or 0 < self.population < 10):
            raise InvalidInput(f"--population must be 0 or at least 10, not {self.population}")
        return self

    def limits(self) -> Any:
        """The :class:`~partfeeder.feeders.plates.PlateLimits` of these options."""
        from partfeeder.feeders.plates import PlateLimits

        return PlateLimits(math.radians(self.min_slope), math.radians(self.max_slope),
                           math.radians(self.min_fence), math.radians(self.max_fence),
                           friction=self.friction)


def _build(part: Any, opts: Any, source: str | None) -> Design:
    from partfeeder.feeders.plates import MODEL, plate_design_json, verify_design
    from partfeeder.feeders.plates import design_plates as plan_plates
    from partfeeder.io.jsonable import jsonable

    limits = opts.limits()
    if opts.physics and _have_mujoco():
        from partfeeder.feeders.plates import POPULATION, physical_design

        design, data = physical_design(
            part, limits, drops=opts.drops, seed=opts.seed, mesh_file=source,
            population=POPULATION if opts.population is None else opts.population)
        data = jsonable(data)
        from partfeeder.throughput import orienting_feed_rate

        data["feed_rate"] = orienting_feed_rate(data, opts.speed, opts.spacing).to_dict()
        ph = data["physics"]
        return Design("plates", part, opts,
                      Verification(int(ph["drops"]), float(ph["rate"]), data["model"]),
                      design, data, {"physics": ph})
    design = plan_plates(part, limits)
    sim = verify_design(design, opts.trials, opts.seed)
    if not sim.verified:
        raise unverified("plate design", part.name, sim.success_rate)
    data = jsonable(plate_design_json(design, True, sim.n, source))
    from partfeeder.throughput import orienting_feed_rate

    data["feed_rate"] = orienting_feed_rate(data, opts.speed, opts.spacing).to_dict()
    return Design("plates", part, opts, Verification(sim.n, sim.success_rate, MODEL),
                  design, data, {"simulation": sim})


def _have_mujoco() -> bool:
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return False
    return True


def design_plates(part: Any, *, source: str | None = None, **options: Any) -> Design:
    """A plate-and-fence design that orients the polyhedral ``part`` (spec
    §5.4), verified in the exact model from ``trials`` uniform random
    orientations plus every stable orientation; ``options`` are those of
    :class:`PlateOptions`, ``source`` the mesh file recorded in the JSON.

    (:func:`partfeeder.feeders.plates.design_plates` is the planner alone.)

    Examples
    --------
    >>> from importlib.resources import files
    >>> from partfeeder.io.mesh import load_polyhedron
    >>> bracket = load_polyhedron(files("partfeeder") / "data" / "example_bracket.stl")
    >>> d = design_plates(bracket, physics=False)  # spec 5.4's model only, no MuJoCo
    >>> d.to_json()["schema"], d.verification.verified
    ('partfeeder/plate-design@1', True)
    """
    return DEVICE.design(part, source=source, **options)


DEVICE = Device(
    name="plates",
    part_kind="polyhedral",
    summary="Plate-and-fence design for a polyhedral part.",
    schema="partfeeder/plate-design@1",
    options=PlateOptions,
    build=_build,
    resimulate="partfeeder.feeders.plates:resimulate",
    section="§5.4",
)
