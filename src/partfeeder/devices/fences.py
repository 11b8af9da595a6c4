"""Fences over a conveyor belt (R.-P. Berretty, *Geometric design of part
feeders*, PhD thesis, Utrecht University, 2000, ch. 3): shortest fence
designs, verified in the exact model and laid out on the belt."""

from __future__ import annotations

import math
from typing import Any

from pydantic import Field, model_validator

from partfeeder.devices.record import Design, Device, FeedRateOptions, Verification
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


class FenceOptions(FeedRateOptions):
    """Options of ``partfeeder fences`` (angles in degrees, lengths in part units)."""

    friction: float = Field(0.0, description="Coulomb friction coefficient mu between part "
                            "and fences (dimensionless, >= 0).")
    angles: str | tuple[float, ...] | None = Field(
        None, description="Modular fences: the only available angles, degrees (a list, or "
        "comma-separated text); negative = left fence, positive = right fence.")
    alternate: bool = Field(False, description="Prefer alternating belt sides (fewest "
                            "same-side successions, then fewest fences).")
    min_angle: float | None = Field(None, description="Smallest |fence angle|, degrees "
                                    "(default 10°, or arctan mu + 10° with friction; "
                                    "shortest: 0).")
    max_angle: float | None = Field(None, description="Largest |fence angle|, degrees "
                                    "(default 80°; shortest: 90).")
    min_margin: float = Field(2.5, description="Every fence margin at least this, degrees "
                              "(fences are added where the shortest design cannot reach it).")
    shortest: bool = Field(False, description="The shortest design (fewest fences, angles "
                           "0-90°), as the spec's algorithm computes it, instead of the design "
                           "to build.")
    physics_trials: int | None = Field(None, description="Pymunk traversals of the laid-out "
                                       "design before it is printed (default 24; 0: skip the "
                                       "physics check).")
    seed: int = Field(0, description="Seed of the physics check.")
    max_same_side: int | None = Field(None, description="At most this many consecutive fences "
                                      "on one side (a count, >= 1).")
    belt_width: float | None = Field(None, description="Belt width, part units; refused if "
                                     "too small.")
    algorithm: str | None = Field(None, description="graph | output-sensitive | bfs: the "
                                  "shortest design by this algorithm (implies shortest; all "
                                  "give designs of equal length).")
    exit_angle: str | float | tuple[float, float] = Field(
        "0", description="Measured direction of the part's edge leaving a fence tip, degrees "
        "ccw from the belt direction (0: the ideal tip): one value, (LEFT, RIGHT) per belt "
        "side, or 'measured' (the pymunk residual of ideal tractrix tips, which the layout "
        "then builds).")
    robust: bool = Field(False, description="The most robust among the shortest designs "
                         "(largest smallest margin).")
    robust_extra: int = Field(0, description="Most robust design with this many more fences "
                              "than the shortest (implies robust); a count, >= 0.")
    tradeoff_table: bool = Field(True, description="Lay out every candidate design for the "
                                 "trade-off table of the JSON; false: only those the choice "
                                 "needs (the same design, faster; the table lists those).")

    @model_validator(mode="after")
    def _check(self) -> FenceOptions:
        for name, v in (("--min-angle", self.min_angle), ("--max-angle", self.max_angle),
                        ("--min-margin", self.min_margin)):
            if v is not None and (not math.isfinite(v) or not 0 <= v <= 90):
                raise InvalidInput(f"{name} must be in [0°, 90°], not {v:g}")
        if self.physics_trials is not None and self.physics_trials < 0:
            raise InvalidInput(f"--physics-trials must be >= 0, not {self.physics_trials}")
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

    @property
    def is_shortest(self) -> bool:
        """Whether today's shortest design is asked for (``shortest`` or an
        explicit ``algorithm``)."""
        return self.shortest or self.algorithm is not None

    def fence_model(self) -> Any:
        """The :class:`~partfeeder.feeders.fences.model.FenceModel` of these
        options: practical angle bounds by default
        (:func:`partfeeder.feeders.fences.tradeoff.practical_model`), the
        whole range for the shortest design."""
        from partfeeder.feeders.fences.tradeoff import practical_model

        lo, hi = self.min_angle, self.max_angle
        if self.is_shortest:  # today's shortest design: the whole range of angles
            lo = 0.0 if lo is None else lo
            hi = 90.0 if hi is None else hi
        measured = isinstance(self.exit_angle, str) and \
            self.exit_angle.strip().lower() == "measured"
        return practical_model(
            self.friction,
            min_angle=None if lo is None else math.radians(lo),
            max_angle=None if hi is None else math.radians(hi),
            angles=parse_angles(_text(self.angles)) if self.angles is not None else None,
            exit_angle=parse_exit_angle(_text(self.exit_angle)),
            # the measured residual is that of ideal tips: build them ideal
            tip_exit_angle=0.0 if measured else None,
        )


def _build(part: Any, opts: Any, source: str | None) -> Design:
    """The design to build (:func:`~partfeeder.feeders.fences.tradeoff.design_to_build`:
    margins, practical angles, compact belt, checked in pymunk), or the
    shortest design, verified in the exact model and laid out."""
    from partfeeder.feeders.fences.design import belt_layout
    from partfeeder.feeders.fences.tradeoff import PHYSICS_TRIALS, design_to_build
    from partfeeder.io.jsonable import jsonable
    from partfeeder.throughput import orienting_feed_rate

    trials = PHYSICS_TRIALS if opts.physics_trials is None else opts.physics_trials
    design, sim, data, rec = design_to_build(
        part, opts.fence_model(), floor=math.radians(opts.min_margin),
        shortest=opts.is_shortest, algorithm=opts.algorithm or "output-sensitive",
        belt_width=opts.belt_width, alternate=opts.alternate,
        max_same_side=opts.max_same_side, robust=opts.robust,
        robust_extra=opts.robust_extra, physics_trials=trials, seed=opts.seed,
        tradeoff_table=opts.tradeoff_table)
    data = jsonable(data)
    data["feed_rate"] = orienting_feed_rate(data, opts.speed, opts.spacing).to_dict()
    layout = getattr(rec.chosen, "layout", None) or belt_layout(design, opts.belt_width)
    return Design("fences", part, opts,
                  Verification(len(sim.initial), sim.success_rate, data["model"]),
                  design, data, {"simulation": sim, "layout": layout, "recommendation": rec})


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
