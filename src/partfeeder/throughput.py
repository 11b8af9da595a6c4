"""What a feeder delivers: yield, recirculation and parts per minute.

Feeders are sized by the sustained rate of parts delivered in the required
orientation.  For a stream of parts a distance ``spacing`` apart (centre to
centre) moving at ``speed``, ``60 * speed / spacing`` parts arrive per
minute; a feeder that delivers a share ``yield`` of them in the required
orientation delivers ``yield`` times that.

- **Sensorless orienting feeders** (fences over a belt, spec ch. 3; plates,
  spec ch. 5): every part leaves in the final orientation, ``yield = 1`` in
  the model (the physics validation measures the share that really does).
- **Traps** (spec ch. 6, R.-P. Berretty, *Geometric design of part
  feeders*, PhD thesis, Utrecht University, 2000, §6.3) are filters: only
  parts arriving in the fed orientation pass; the others fall back into the
  bowl (the *recirculation* ``1 - yield``) and each part makes ``1 / yield``
  passes on average.  The probability of each stable orientation is the
  quasi-static estimate of :func:`orientation_probabilities`: a part arriving
  at the railing in a uniformly random orientation is pushed by it into the
  stable orientation whose step of the push function contains its
  orientation (spec §2.2.1; the railing acts as a jaw, spec §6.1), so the
  probability is the step's length over ``2 pi`` (all steps congruent under
  the period counted together).  The track physics
  (:mod:`partfeeder.validation.traps`) measures it by dropping parts on the
  track.

Speeds and spacings are in part units (per second); the defaults are given
in millimetres and converted with the part's units: track
:data:`TRACK_SPEED_MM_S` (a bowl feeder's conveying speed, 20-100 mm/s; the
MuJoCo track of :mod:`partfeeder.physics.track` conveys the demo bracket at
about 50 mm/s with its default drive), belt :data:`BELT_SPEED_MM_S`
(the belt speed of the conveyor physics), spacing
:data:`SPACING_DIAMETERS` part diameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from partfeeder.errors import InvalidInput
from partfeeder.geometry.part import Part
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "FeedRate",
    "feed_rate",
    "orientation_probabilities",
    "trap_feed_rate",
    "orienting_feed_rate",
    "default_speed",
    "default_spacing",
    "TRACK_SPEED_MM_S",
    "BELT_SPEED_MM_S",
    "SPACING_DIAMETERS",
]

#: default conveying speed of a vibratory track, mm/s
TRACK_SPEED_MM_S = 50.0

#: default belt speed of a conveyor (fences, plates fed from a belt), mm/s
BELT_SPEED_MM_S = 150.0

#: default part spacing (centre to centre) in part diameters
SPACING_DIAMETERS = 2.0

_MM = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4, "um": 1e-3}



def _diameter(part: Part) -> float:
    h = np.asarray(part.hull, dtype=np.float64)
    return float(np.max(np.linalg.norm(h[:, None, :] - h[None, :, :], axis=2)))


def default_speed(units: str, device: str = "track") -> float:
    """Default speed in part units per second: :data:`TRACK_SPEED_MM_S`
    (``device="track"``) or :data:`BELT_SPEED_MM_S` (``"belt"``), converted
    from mm (unknown units are taken as mm).

    Examples
    --------
    >>> default_speed("mm"), default_speed("cm", "belt")
    (50.0, 15.0)
    """
    mm = TRACK_SPEED_MM_S if device == "track" else BELT_SPEED_MM_S
    return mm / _MM.get(units, 1.0)


def default_spacing(part: Part) -> float:
    """Default centre-to-centre spacing: :data:`SPACING_DIAMETERS` hull
    diameters (one diameter of clear track between parts, so that they meet
    traps and fences one at a time)."""
    return SPACING_DIAMETERS * _diameter(part)


@dataclass(frozen=True)
class FeedRate:
    """Parts per minute for a stream of parts.

    Attributes
    ----------
    speed : float
        Conveying (or belt) speed, part units per second.
    spacing : float
        Centre-to-centre distance of arriving parts, part units.
    yield_ : float
        Share of arriving parts delivered in the required orientation.
    basis : str
        Where the yield comes from (model, physics).
    """

    speed: float
    spacing: float
    yield_: float
    basis: str = "model"

    @property
    def arrivals_per_minute(self) -> float:
        return 60.0 * self.speed / self.spacing

    @property
    def parts_per_minute(self) -> float:
        """Parts delivered per minute in the required orientation."""
        return self.arrivals_per_minute * self.yield_

    @property
    def recirculation(self) -> float:
        """Share of arriving parts sent back (``1 - yield``)."""
        return 1.0 - self.yield_

    @property
    def passes(self) -> float:
        """Mean number of passes a part makes before it is delivered."""
        return math.inf if self.yield_ <= 0 else 1.0 / self.yield_

    def to_dict(self) -> dict[str, Any]:
        return {"speed": self.speed, "spacing": self.spacing, "yield": self.yield_,
                "recirculation": self.recirculation,
                "passes": None if math.isinf(self.passes) else self.passes,
                "arrivals_per_minute": self.arrivals_per_minute,
                "parts_per_minute": self.parts_per_minute, "basis": self.basis}

    def text(self, units: str) -> str:
        """One line for people."""
        return (f"feed rate: {self.parts_per_minute:.1f} parts/min in the required orientation "
                f"(yield {100 * self.yield_:.1f} %, recirculation "
                f"{100 * self.recirculation:.1f} %; {self.arrivals_per_minute:.1f} arriving/min "
                f"at {self.speed:.4g} {units}/s, spacing {self.spacing:.4g} {units}; "
                f"yield from the {self.basis})")


def feed_rate(speed: float, spacing: float, yield_: float = 1.0,
              basis: str = "model") -> FeedRate:
    """Parts per minute at ``speed`` (units/s) and ``spacing`` (units).

    Raises
    ------
    InvalidInput
        Non-positive or non-finite speed or spacing, yield outside [0, 1].

    Examples
    --------
    >>> r = feed_rate(50.0, 100.0, 0.25)
    >>> r.arrivals_per_minute, r.parts_per_minute, r.recirculation, r.passes
    (30.0, 7.5, 0.75, 4.0)
    """
    if not (math.isfinite(speed) and speed > 0):
        raise InvalidInput(f"speed must be a positive number, not {speed!r}")
    if not (math.isfinite(spacing) and spacing > 0):
        raise InvalidInput(f"spacing must be a positive number, not {spacing!r}")
    if not 0.0 <= yield_ <= 1.0:
        raise InvalidInput(f"yield must be in [0, 1], not {yield_!r}")
    return FeedRate(float(speed), float(spacing), float(yield_), basis)


def orientation_probabilities(part: Part, tol: Tolerance = DEFAULT_TOLERANCE
                              ) -> list[tuple[float, float]]:
    """Quasi-static probability of each stable orientation against the
    railing, for a part arriving in a uniformly random orientation: the
    length of its push-function step over ``2 pi`` (spec §2.2.1, §6.1),
    steps congruent under the period summed.  One ``(orientation,
    probability)`` per stable orientation in ``[0, period)``, as
    :func:`partfeeder.traps.model.stable_placements` lists them; the
    probabilities sum to 1.

    Examples
    --------
    >>> r = Part.from_vertices([[0, 0], [4, 0], [4, 2], [0, 2]])
    >>> [(round(o, 4), round(p, 4)) for o, p in orientation_probabilities(r)]
    [(0.0, 0.2952), (1.5708, 0.7048)]
    """
    from partfeeder.mechanics.push import push_function

    f = push_function(part, tol)
    period = float(f.period(tol))
    widths = np.asarray(f.upper - f.lower, dtype=np.float64)
    out: dict[int, float] = {}
    reps: list[float] = []
    for s, w in zip(np.asarray(f.stable), widths, strict=True):
        r = float(s) % period
        for k, o in enumerate(reps):
            if abs(math.remainder(o - r, period)) <= tol.angle:
                out[k] += float(w)
                break
        else:
            reps.append(r)
            out[len(reps) - 1] = float(w)
    total = sum(out.values())
    pairs = sorted((reps[k], out[k] / total) for k in out)
    return [(o, p) for o, p in pairs if o < period - tol.angle] or pairs


def trap_feed_rate(part: Part, fed_orientation: float | None, *, speed: float | None = None,
                   spacing: float | None = None, tol: Tolerance = DEFAULT_TOLERANCE
                   ) -> tuple[FeedRate, list[tuple[float, float]]]:
    """Feed rate of a trap that feeds ``fed_orientation`` only (``None``: no
    orientation is fed alone, yield 0): the yield is the quasi-static
    probability of that orientation.  Returns the rate and the orientation
    probabilities."""
    probs = orientation_probabilities(part, tol)
    y = 0.0
    if fed_orientation is not None:
        for o, p in probs:
            if tol.same_angle(o, float(fed_orientation)):
                y = p
    v = default_speed(part.units, "track") if speed is None else float(speed)
    sp = default_spacing(part) if spacing is None else float(spacing)
    return feed_rate(v, sp, min(1.0, y), "quasi-static orientation probabilities"), probs


def orienting_feed_rate(data: dict[str, Any], speed: float | None = None,
                        spacing: float | None = None) -> FeedRate:
    """Feed rate of a sensorless orienting design (fences over a belt, spec
    ch. 3; plates, spec ch. 5) from its ``--json`` object: every part leaves
    in the final orientation (yield 1 in the model), at belt ``speed``
    (default :data:`BELT_SPEED_MM_S` in the part's units) and ``spacing``
    (default :data:`SPACING_DIAMETERS` diameters of the part's vertices, 2-D
    or 3-D).

    Examples
    --------
    >>> d = {"part": {"units": "mm", "vertices": [[0, 0], [30, 0], [30, 40]]}}
    >>> orienting_feed_rate(d).parts_per_minute
    90.0
    """
    pd = data.get("part") or {}
    units = str(pd.get("units", "mm"))
    v = np.asarray(pd.get("vertices") or pd.get("hull") or [[0.0, 0.0]], dtype=np.float64)
    D = float(np.max(np.linalg.norm(v[:, None, :] - v[None, :, :], axis=2)))
    sp = SPACING_DIAMETERS * D if spacing is None else float(spacing)
    vs = default_speed(units, "belt") if speed is None else float(speed)
    return feed_rate(vs, sp, 1.0, "model (every part leaves in the final orientation)")
