"""A part resting against a railing in each of its stable orientations
(spec 6.1): the placements of the vibratory-bowl track model
(:mod:`partfeeder.traps.model`), shared with the track's physics
(:mod:`partfeeder.physics.track`).

Track frame (docs/formats.md, "Vibratory-bowl track"): the railing is the x
axis and the part rests with the hull edge of its stable orientation on
``y = 0``, its contact direction mapped to +y (R.-P. Berretty, *Geometric
design of part feeders*, PhD thesis, Utrecht University, 2000, §6.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from partfeeder.angles import TWO_PI
from partfeeder.arrays import readonly
from partfeeder.geometry.part import Part
from partfeeder.mechanics.push import push_function
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["PlacedPart", "stable_placements"]



@dataclass(frozen=True)
class PlacedPart:
    """A part resting against the railing in one stable orientation (spec 6.1).

    Attributes
    ----------
    part : Part
        The part in its own frame.
    orientation : float
        The stable orientation ``sigma`` (contact direction, radians in
        ``[0, 2*pi)``).
    vertices : (n, 2) read-only array
        The polygon, counter-clockwise, in track coordinates at placement 0:
        the centre of mass is at ``(0, c_y)`` and the resting hull edge on
        ``y = 0``.
    com : (2,) read-only array
        ``(0, c_y)``; ``c_y`` is the radius ``delta(sigma)``.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> r = Part.from_vertices([[0, 0], [4, 0], [4, 2], [0, 2]])
    >>> pp = PlacedPart.of(r, math.pi / 2)
    >>> pp.com.tolist(), pp.height
    ([0.0, 1.0], 2.0)
    """

    part: Part
    orientation: float
    vertices: NDArray[np.float64]
    com: NDArray[np.float64]

    @classmethod
    def of(cls, part: Part, orientation: float) -> PlacedPart:
        """Place ``part`` against the railing with contact direction
        ``orientation`` mapped to +y (docs/formats.md)."""
        a = math.pi / 2 - float(orientation)
        c, s = math.cos(a), math.sin(a)
        R = np.array([[c, -s], [s, c]])
        v = (np.asarray(part.vertices) - part.center_of_mass) @ R.T
        y0 = float(np.min(v[:, 1]))
        v = v - np.array([0.0, y0])
        # snap the resting edge exactly onto the railing
        v[np.abs(v[:, 1]) <= DEFAULT_TOLERANCE.length * part.scale, 1] = 0.0
        return cls(part, float(orientation) % TWO_PI, readonly(v), readonly([0.0, -y0]))

    @property
    def height(self) -> float:
        """Extent of the part away from the railing."""
        return float(np.max(self.vertices[:, 1]))

    @property
    def x_range(self) -> tuple[float, float]:
        """x extent of the part at placement 0."""
        return float(np.min(self.vertices[:, 0])), float(np.max(self.vertices[:, 0]))

    def at(self, q: float) -> NDArray[np.float64]:
        """Vertices at placement ``q`` (centre of mass at ``x = q``)."""
        return np.asarray(self.vertices) + np.array([float(q), 0.0])


def stable_placements(
    part: Part, tol: Tolerance = DEFAULT_TOLERANCE
) -> tuple[list[PlacedPart], float]:
    """The distinct stable orientations of ``part`` against the railing.

    Returns one :class:`PlacedPart` per stable orientation in ``[0, period)``
    (orientations that differ by the period of the push function rest in
    congruent shapes and no trap can tell them apart) and the period.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> pl, period = stable_placements(Part.from_vertices([[0, 0], [4, 0], [4, 2], [0, 2]]))
    >>> len(pl), round(period, 6)
    (2, 3.141593)
    """
    f = push_function(part, tol)
    period = float(f.period(tol))
    sig = [float(s) for s in f.stable if float(s) < period - tol.angle]
    return [PlacedPart.of(part, s) for s in sig], period
