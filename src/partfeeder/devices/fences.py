"""Fences over a conveyor belt (R.-P. Berretty, *Geometric design of part
feeders*, PhD thesis, Utrecht University, 2000, ch. 3): shortest fence
designs, verified in the exact model and laid out on the belt."""

from __future__ import annotations

import math
from typing import Any

from pydantic import Field, model_validator

from partfeeder.devices.record import Design, Device, Options, Verification, unverified
from partfeeder.errors import InvalidInput

__all__ = ["FenceOptions", "design_fences", "parse_angles", "parse_exit_angle", "DEVICE"]


def parse_angles(text: str) -> tuple[float, ...]:
    """Modular fence angles from ``"A,B,..."`` in degrees (signed: negative for
    left fences, positive for right fences) to radians.

    Examples
    --------
    >>> [round(a, 4) for a in parse_angles("-45, 45")]
    [-0.7854, 0.7854]
    """
    out = []
    for tok in text.split(","):
        tok = tok.strip()
        if not tok:
            continue
        try:
            v = float(tok)
        except ValueError as exc:
            raise InvalidInput(f"--angles: {tok!r} is not a number (degrees)") from exc
        if not math.isfinite(v) or not 0 < abs(v) < 90:
            raise InvalidInput(f"--angles: {tok}° is not in (-90°, 0) or (0, 90°) "
                               "(negative: left fence, positive: right fence)")
        out.append(math.radians(v))
    if not out:
        raise InvalidInput("--angles needs at least one angle")
    return tuple(out)


def parse_exit_angle(text: str) -> float | tuple[float, float]:
    """``--exit-angle``: ``"DEG"`` (both sides), ``"LEFT,RIGHT"`` (degrees) or
    ``"measured"`` (:data:`partfeeder.feeders.fences.model.MEASURED_EXIT_ANGLES`),
    to radians.

    Examples
    --------
    >>> parse_exit_angle("3") == math.radians(3)
    True
    >>> [round(a, 4) for a in parse_exit_angle("0.25, -0.25")]
    [0.0044, -0.0044]
    >>> parse_exit_angle("measured")
    (0.004, -0.004)
    """
    from partfeeder.feeders.fences.model import MEASURED_EXIT_ANGLES

    t = text.strip().lower()
    if t == "measured":
        return MEASURED_EXIT_ANGLES
    toks = [x.strip() for x in t.split(",")]
    if len(toks) not in (1, 2):
        raise InvalidInput(f"--exit-angle: {text!r} is not DEG, LEFT,RIGHT or 'measured'")
    vals = []
    for tok in toks:
        try:
            v = float(tok)
        except ValueError as exc:
            raise InvalidInput(f"--exit-angle: {tok!r} is not a number (degrees)") from exc
        if not math.isfinite(v) or not -90 < v < 90:
            raise InvalidInput(f"--exit-angle must be in (-90°, 90°), not {tok}")
        vals.append(math.radians(v))
    return vals[0] if len(vals) == 1 else (vals[0], vals[1])


def _text(v: str | float | tuple[float, ...]) -> str:
    """An angles option given as numbers (degrees), as the CLI's text."""
    if isinstance(v, str):
        return v
    if isinstance(v, int | float):
        return repr(float(v))
    return ",".join(repr(float(x)) for x in v)


class FenceOptions(Options):
    """Options of ``partfeeder fences`` (angles in degrees, lengths in part units)."""

    friction: float = Field(0.0, description="Coulomb friction coefficient mu between part "
                            "and fences (dimensionless, >= 0).")
    angles: str | tuple[float, ...] | None = Field(
        None, description="Modular fences: the only available angles, degrees (a list, or "
        "comma-separated text); negative = left fence, positive = right fence.")
    alternate: bool = Field(False, description="Prefer alternating belt sides (fewest "
                            "same-side successions, then fewest fences).")
    min_angle: float = Field(0.0, description="Smallest |fence angle|, degrees.")
    max_angle: float = Field(90.0, description="Largest |fence angle|, degrees.")
    max_same_side: int | None = Field(None, description="At most this many consecutive fences "
                                      "on one side (a count, >= 1).")
    belt_width: float | None = Field(None, description="Belt width, part units; refused if "
                                     "too small.")
    algorithm: str = Field("output-sensitive", description="graph | output-sensitive | bfs "
                           "(all give shortest designs).")
    exit_angle: str | float | tuple[float, float] = Field(
        "0", description="Measured direction of the part's edge leaving a fence tip, degrees "
        "ccw from the belt direction (0: the ideal tip): one value, (LEFT, RIGHT) per belt "
        "side, or 'measured' (the pymunk residual of ideal tractrix tips, which the layout "
        "then builds).")
    robust: bool = Field(False, description="The most robust among the shortest designs "
                         "(largest smallest margin).")
    robust_extra: int = Field(0, description="Most robust design with this many more fences "
                              "than the shortest (implies robust); a count, >= 0.")

    @model_validator(mode="after")
    def _check(self) -> FenceOptions:
        for name, v in (("--min-angle", self.min_angle), ("--max-angle", self.max_angle)):
            if not math.isfinite(v) or not 0 <= v <= 90:
                raise InvalidInput(f"{name} must be in [0°, 90°], not {v:g}")
        parse_exit_angle(_text(self.exit_angle))
        if self.robust_extra < 0:
            raise InvalidInput(f"--robust-extra must be >= 0, not {self.robust_extra}")
        if not math.isfinite(self.friction) or self.friction < 0:
            raise InvalidInput(f"--friction must be a number >= 0, not {self.friction:g}")
        if self.max_same_side is not None and self.max_same_side < 1:
            raise InvalidInput("--max-same-side must be at least 1")
        bw = self.belt_width
        if bw is not None and not (math.isfinite(bw) and bw > 0):
            raise InvalidInput("--belt-width must be a positive number")
        self.fence_model()  # angles, and the model's own checks
        return self

    def fence_model(self) -> Any:
        """The :class:`~partfeeder.feeders.fences.model.FenceModel` of these options."""
        from partfeeder.feeders.fences.model import FenceModel

        measured = isinstance(self.exit_angle, str) and \
            self.exit_angle.strip().lower() == "measured"
        return FenceModel(
            friction=self.friction,
            min_angle=math.radians(self.min_angle),
            max_angle=math.radians(self.max_angle),
            angles=parse_angles(_text(self.angles)) if self.angles is not None else None,
            exit_angle=parse_exit_angle(_text(self.exit_angle)),
            # the measured residual is that of ideal tips: build them ideal
            tip_exit_angle=0.0 if measured else None,
        )


def _build(part: Any, opts: Any, source: str | None) -> Design:
    from partfeeder.feeders.fences.design import (
        belt_layout,
        fence_design_json,
        verify_design,
    )
    from partfeeder.feeders.fences.design import design_fences as plan_fences
    from partfeeder.io.jsonable import jsonable

    design = plan_fences(part, opts.fence_model(), algorithm=opts.algorithm,
                         alternate=opts.alternate, max_same_side=opts.max_same_side,
                         robust=opts.robust, robust_extra=opts.robust_extra)
    sim = verify_design(design, n_random=1000, seed=0)
    if not sim.verified:
        raise unverified("fence design", part.name, sim.success_rate)
    layout = belt_layout(design, opts.belt_width)
    data = jsonable(fence_design_json(design, True, belt_width=opts.belt_width, layout=layout))
    return Design("fences", part, opts,
                  Verification(len(sim.initial), sim.success_rate, data["model"]),
                  design, data, {"simulation": sim, "layout": layout})


def design_fences(part: Any, **options: Any) -> Design:
    """A shortest fence design for a conveyor belt, verified in the exact
    model (spec ch. 3) and laid out on the belt; ``options`` are those of
    :class:`FenceOptions` (e.g. ``friction=0.3, alternate=True``).

    (:func:`partfeeder.feeders.fences.design.design_fences` is the planner
    alone, without verification and layout.)

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> d = design_fences(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))
    >>> d.to_json()["schema"], d.verification.verified
    ('partfeeder/fence-design@1', True)
    """
    return DEVICE.design(part, **options)


DEVICE = Device(
    name="fences",
    part_kind="planar",
    summary="Shortest fence design for a conveyor belt: orients the part up to symmetry.",
    schema="partfeeder/fence-design@1",
    options=FenceOptions,
    build=_build,
    resimulate="partfeeder.feeders.fences:resimulate",
    section="ch. 3",
)
