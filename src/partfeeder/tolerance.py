"""The one tolerance object of partfeeder.

Every geometric or angular comparison in the package goes through a
:class:`Tolerance`.  There are no scattered ``1e-9`` literals: modules take a
``tol: Tolerance = DEFAULT_TOLERANCE`` argument and use its fields.

Meaning of the fields
---------------------
``length``
    Relative length tolerance.  Two points closer than ``length * scale``
    (``scale`` the part's diameter) are the same point; a vertex closer than
    that to the segment of its neighbours is collinear and removed.
``angle``
    Angular tolerance in radians.  Two directions closer than this are equal
    (an edge within ``angle`` of the jaw lies flush).  Half-steps of a step
    function shorter than ``angle`` are merged
    (:meth:`partfeeder.mechanics.steps.StepFunction.from_steps`), except in
    push functions: whether an edge is a resting edge is Mason's rule decided
    *exactly* (:func:`partfeeder.mechanics.push.edge_classes`, shared by the
    planner and the simulator; a centre of mass projecting exactly onto an
    end point is meta-stable, spec 2.2.3, and rolls on).
``length`` and the meta-stable test
    Cleaning moves no input vertex farther than ``length * scale`` from the
    part's boundary, so it can turn an edge and move the foot of the centre
    of mass along it by up to :meth:`Tolerance.cleaning_band`.  A resting
    edge decided by less than that (the foot within the band of an end
    point) is decided on the *input* polygon instead, exactly
    (:mod:`partfeeder.mechanics.source`): the planner and every simulator
    share that decision, and it is the one the part in the file makes.
``margin``
    The smallest margin (radians) a chosen action of a design keeps to the
    boundary of its admissible interval.  Planners never return an action
    closer than this to a critical angle: every planner checks the whole
    window of admissible reorientations
    (:func:`partfeeder.planning.intervals.window_width`) against
    ``2 * margin``, and the reported ``min_margin`` is never below it.
``symmetry``
    A step function whose stable orientations and boundaries are within
    ``symmetry`` radians of having period ``C / q`` has that period: the part
    is oriented up to symmetry (spec 2.2.1).  Tied to ``margin``:
    ``symmetry = 4 * margin`` by default; the plan on the quotient keeps
    ``margin`` plus the deviation, so ``margin`` holds on every period of the
    real, nearly symmetric part.
``near_symmetry``
    A step function within ``near_symmetry`` (``10 * margin``) of period
    ``C / q`` whose differences from periodic are too small for any plan to
    resolve with margins of ``margin`` (after removing steps and gaps
    between stable orientations narrower than ``near_symmetry``: a corner
    chamfered by a hair) is planned on the quotient, with the margin grown
    by the deviation and the removed widths, and reported as oriented up to
    that symmetry (:meth:`Tolerance.near_symmetric`); its final orientations
    are known modulo ``C / q`` to within the deviation.  So "symmetric",
    "plannable" and "verified" never contradict: a near-symmetric part is
    either planned or oriented up to symmetry, never "no design".
``coplanar``
    Relative distance tolerance for polyhedral parts (spec ch. 5): hull
    points within ``coplanar * scale`` (``scale`` the part's diameter) of a
    facet's plane lie on it, so adjacent hull triangles are merged into one
    facet; a vertex that close to the primary plane touches it.  Looser than
    ``length`` because meshes are often stored in single precision (STL).

Named constants
---------------
:data:`ROUNDING`
    Relative slack (``1e-12``) of a floating-point comparison against a
    bound the value meets in exact arithmetic: a sum compared with the bound
    it was built to reach, the stop of a bisection, a sliver left by a polygon
    operation, the floor of a rounding-error bound.  Far below ``length`` and
    ``angle``, above the rounding of a few dozen operations.
:data:`ORIENTATION`
    Two final orientations of a *simulated* run (radians, modulo the period)
    are the same within ``1e-6`` (0.00006 degrees): simulations integrate
    contact by contact (or step by step in physics) and the expected
    orientation is recomputed, so this is looser than ``angle``; it is still
    far below the smallest margin a physical check reports.
:data:`SINGLE_PRECISION`
    Relative tolerance (``1e-6``) of numbers that went through single
    precision or a printed decimal: a unit quaternion read from JSON, a
    symmetry order ``2*pi / period`` recomputed from a stored period (the
    same value as the default ``coplanar``).
:data:`CERTIFICATE`
    Relative margin (``1e-9``) by which a shortcut's certificate must clear
    its bound before the exact computation it stands for is skipped (the
    belt length of a fence layout taken without placing its plates): a
    certificate within it falls back to the exact computation, so this
    margin costs time, never an answer.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeVar

if TYPE_CHECKING:
    import numpy as np

FloatOrArray = TypeVar("FloatOrArray", float, "np.ndarray")

__all__ = ["Tolerance", "DEFAULT_TOLERANCE", "ROUNDING", "ORIENTATION", "SINGLE_PRECISION",
           "CERTIFICATE"]


@dataclass(frozen=True)
class Tolerance:
    """Numerical tolerances (see module docstring for their meaning).

    Examples
    --------
    >>> from partfeeder.tolerance import DEFAULT_TOLERANCE
    >>> DEFAULT_TOLERANCE.angle
    1e-09
    >>> DEFAULT_TOLERANCE.same_angle(0.0, 2e-10)
    True
    """

    length: float = 1e-9
    angle: float = 1e-9
    margin: float = 1e-7
    coplanar: float = 1e-6
    symmetry: float = 4e-7
    near_symmetry: float = 1e-6

    def near_symmetric(self) -> Tolerance | None:
        """The tolerance to plan with when no plan exists with this one: the
        symmetry tolerance widened to ``near_symmetry`` (``None`` when it is
        not wider).  Planners that fall back on it report the part as oriented
        up to the symmetry it finds (see the module docstring)."""
        if self.near_symmetry <= self.symmetry:
            return None
        from dataclasses import replace

        return replace(self, symmetry=self.near_symmetry)

    def cleaning_band(self, scale: float, reach: FloatOrArray,
                      length: FloatOrArray) -> FloatOrArray:
        """How far (length units) the foot of the centre of mass on an edge
        of ``length`` can move when cleaning moves the boundary by up to
        ``self.length * scale``: the edge shifts by that and turns by up to
        about twice that over its length, which moves the foot of a centre of
        mass at distance ``reach`` from the edge's end point by ``reach``
        times the turn; a factor 2 on top covers the rounding of the float
        test.  An edge whose foot lies within this of an end point is a close
        call of Mason's rule, decided on the input polygon (module
        docstring).  Elementwise for arrays ``reach`` and ``length``.

        Examples
        --------
        >>> DEFAULT_TOLERANCE.cleaning_band(2.0, 1.0, 1.0)
        1.6e-08
        """
        import numpy as np

        e = self.length * scale
        band = 4.0 * e * (1.0 + np.asarray(reach) / np.maximum(length, e))
        if isinstance(reach, np.ndarray) or isinstance(length, np.ndarray):
            return band  # type: ignore[return-value]
        return float(band)  # type: ignore[return-value]

    def same_angle(self, a: float, b: float) -> bool:
        """Whether two angles (radians, any range) are equal modulo 2*pi."""
        import math

        d = (a - b) % (2 * math.pi)
        return min(d, 2 * math.pi - d) <= self.angle


DEFAULT_TOLERANCE = Tolerance()

#: relative slack of a comparison with a bound met in exact arithmetic (module docstring)
ROUNDING = 1e-12
#: same final orientation of a simulated run, radians (module docstring)
ORIENTATION = 1e-6
#: relative tolerance of values that went through single precision (module docstring)
SINGLE_PRECISION = 1e-6
#: relative margin a shortcut's certificate must clear (module docstring)
CERTIFICATE = 1e-9
