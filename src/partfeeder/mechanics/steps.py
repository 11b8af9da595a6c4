"""Cyclic step functions: the common form of push and squeeze functions.

A push function (spec 2.2.1) maps every contact direction in an open *step*
``(lower_j, upper_j)`` to the stable orientation ``stable_j`` inside it; the
step boundaries are the unstable equilibria (local maxima of the radius
function), which map to themselves.  A squeeze function has the same form on a
circle of circumference pi.  :class:`StepFunction` stores the steps and
answers the questions every device asks: the image of a direction, left and
right environments (half-steps), the period.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.angles import TWO_PI
from partfeeder.arrays import readonly
from partfeeder.errors import InvalidInput
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["StepFunction"]



@dataclass(frozen=True)
class StepFunction:
    """A monotonic cyclic step function (spec 2.2.1).

    Attributes
    ----------
    stable : (N,) array
        Stable equilibria ``sigma_1 < ... < sigma_N`` in ``[0, circumference)``.
    lower, upper : (N,) arrays
        Step ``j`` is the open interval ``(lower[j], upper[j])`` with
        ``lower[j] < stable[j] < upper[j]`` and ``upper[j] == lower[j+1]``
        (cyclically, ``upper[N-1] == lower[0] + circumference``).
    circumference : float
        ``2*pi`` for push functions, ``pi`` for squeeze functions.

    Examples
    --------
    >>> f = StepFunction.from_steps([1.0, 4.0], [-1.0, 2.5])
    >>> f.left_environments.tolist(), f.right_environments.tolist()
    ([2.0, 1.5], [1.5, 1.2831853071795862])
    >>> float(f(3.0)), float(f(6.0))
    (4.0, 1.0)
    """

    stable: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    circumference: float = TWO_PI

    # ---------------------------------------------------------------- build
    @classmethod
    def from_steps(
        cls,
        stable: ArrayLike,
        lower: ArrayLike,
        circumference: float = TWO_PI,
        tol: Tolerance = DEFAULT_TOLERANCE,
        *,
        merge: bool = True,
    ) -> StepFunction:
        """Build from stable orientations and the lower boundary of each step.

        ``stable`` and ``lower`` may be given in any lift; they are normalised
        so that ``stable`` is sorted in ``[0, circumference)``.  Half-steps
        shorter than ``tol.angle`` (meta-stable equilibria) are merged away,
        unless ``merge`` is false (the caller already classified them, as
        :func:`partfeeder.mechanics.push.push_function` does).

        Raises
        ------
        InvalidInput
            If the boundaries do not interleave with the stable orientations.
        """
        C = float(circumference)
        s = np.mod(np.asarray(stable, dtype=np.float64), C)
        lo = np.asarray(lower, dtype=np.float64)
        if s.shape != lo.shape or s.ndim != 1 or len(s) == 0:
            raise InvalidInput("a step function needs as many lower boundaries as stable values")
        # lower[j] in (stable[j] - C, stable[j])
        lo = s - np.mod(s - lo, C)
        order = np.argsort(s, kind="stable")
        s, lo = s[order], lo[order]
        up = np.roll(lo, -1)
        up[-1] += C
        if not np.all((lo < s) & (s < up)):
            raise InvalidInput("step boundaries do not interleave with the stable orientations")
        if not merge:
            return cls(readonly(s), readonly(lo), readonly(up), C)
        return cls._merge(s, lo, up, C, tol)

    @classmethod
    def _merge(
        cls,
        s: NDArray[np.float64],
        lo: NDArray[np.float64],
        up: NDArray[np.float64],
        C: float,
        tol: Tolerance,
    ) -> StepFunction:
        """Merge zero-length half-steps (meta-stable equilibria) into their
        neighbours: the meta-stable orientation is not stable, and its step
        joins the step on its other side."""
        s, lo, up = list(s), list(lo), list(up)  # type: ignore[assignment]
        changed = True
        while changed and len(s) > 1:
            changed = False
            for j in range(len(s)):
                n = len(s)
                if s[j] - lo[j] <= tol.angle:
                    # orientations just right of lo[j] roll to the left neighbour
                    k = (j - 1) % n
                    up[k] = up[j] + (C if k > j else 0.0)
                    del s[j], lo[j], up[j]
                    changed = True
                    break
                if up[j] - s[j] <= tol.angle:
                    k = (j + 1) % n
                    lo[k] = lo[j] - (C if k < j else 0.0)
                    del s[j], lo[j], up[j]
                    changed = True
                    break
        return cls(readonly(s), readonly(lo), readonly(up), C)

    # ----------------------------------------------------------- properties
    @property
    def n_stable(self) -> int:
        """Number of stable equilibria ``|Sigma|``."""
        return int(len(self.stable))

    @property
    def left_environments(self) -> NDArray[np.float64]:
        """``|l(sigma_j)|``: length of the half-step left of each stable value."""
        return np.asarray(self.stable - self.lower)

    @property
    def right_environments(self) -> NDArray[np.float64]:
        """``|r(sigma_j)|``: length of the half-step right of each stable value."""
        return np.asarray(self.upper - self.stable)

    @property
    def unstable(self) -> NDArray[np.float64]:
        """Unstable equilibria (step boundaries), sorted in ``[0, circumference)``."""
        return np.sort(np.mod(self.lower, self.circumference))

    def index(self, phi: ArrayLike) -> NDArray[np.int64]:
        """Lifted step index of direction(s) ``phi``.

        ``j + N*w`` where ``phi - w*circumference`` lies in step ``j``.  A
        direction exactly on a boundary counts as the step to its right.
        """
        C = self.circumference
        a = np.asarray(phi, dtype=np.float64)
        w = np.floor((a - self.lower[0]) / C)
        r = a - w * C  # in [lower0, lower0 + C)
        j = np.searchsorted(np.asarray(self.lower), r, side="right") - 1
        return (j + self.n_stable * w).astype(np.int64)

    def __call__(self, phi: ArrayLike) -> NDArray[np.float64]:
        """Image of ``phi``: the stable value of its step, in ``[0, circumference)``."""
        j = np.mod(self.index(phi), self.n_stable)
        return np.asarray(self.stable)[j]

    # --------------------------------------------------------------- period
    def without_narrow_steps(self, width: float) -> tuple[StepFunction, float]:
        """The function with every step narrower than ``width`` removed (its
        half-steps join the neighbouring steps, so the new boundary is its
        stable orientation) and every two stable orientations closer than
        ``width`` made one step; and the largest width or distance removed
        (``0.0`` if none).

        A step that narrow is a feature no action can aim at or avoid (every
        action keeps a margin wider than it from the boundaries): for example
        a corner chamfered by ``3e-8`` of the size.  Used only when planning
        near-symmetric parts (:mod:`partfeeder.tolerance`).

        Examples
        --------
        >>> f = StepFunction.from_steps([0.5, 2.0, 2.0 + 1e-8], [0.0, 2.0 - 1e-8, 2.0 + 5e-9])
        >>> g, w = f.without_narrow_steps(1e-6)
        >>> g.n_stable, w < 1e-7
        (2, True)
        """
        s = [float(x) for x in self.stable]
        lo = [float(x) for x in self.lower]
        up = [float(x) for x in self.upper]
        C = self.circumference
        widest = 0.0
        while len(s) > 1:
            n = len(s)
            widths = [u - a for a, u in zip(lo, up, strict=True)]
            j = min(range(n), key=widths.__getitem__)  # the first minimum, as argmin
            if widths[j] < width:
                widest = max(widest, widths[j])
                k, m = (j - 1) % n, (j + 1) % n
                up[k] = s[j] + (C if k > j else 0.0)
                lo[m] = s[j] - (C if m < j else 0.0)
                del s[j], lo[j], up[j]
                continue
            # two stable orientations closer than ``width`` (an edge split
            # into two nearly collinear ones): one step, the wider one's
            gaps = [(s[(i + 1) % n] + (C if i == n - 1 else 0.0)) - s[i] for i in range(n)]
            i = min(range(n), key=gaps.__getitem__)
            if gaps[i] >= width:
                break
            widest = max(widest, gaps[i])
            m = (i + 1) % n
            keep_i = widths[i] >= widths[m]
            if keep_i:
                up[i] = up[m] + (C if m < i else 0.0)
                del s[m], lo[m], up[m]
            else:
                lo[m] = lo[i] - (C if m < i else 0.0)
                del s[i], lo[i], up[i]
        if widest == 0.0:
            return self, 0.0
        return StepFunction(readonly(np.asarray(s)), readonly(np.asarray(lo)),
                            readonly(np.asarray(up)), self.circumference), widest

    def symmetry_deviation(self, q: int) -> float:
        """How far the function is from having period ``circumference / q``:
        the largest difference (radians) between a stable orientation or step
        boundary shifted by one period and its counterpart (``inf`` when ``q``
        does not divide the number of steps)."""
        N = self.n_stable
        C = self.circumference
        if q < 1 or N % q:
            return math.inf
        m = N // q
        d = C / q
        dev = 0.0
        if N <= 64:  # on Python floats: the same operations, no numpy cost per call
            for arr in (self.stable, self.lower):
                a = arr.tolist()
                shifted = a[m:] + [x + C for x in a[:m]]
                dev = max(dev, max(abs(y - x - d) for x, y in zip(a, shifted, strict=True)))
            return dev
        for arr in (self.stable, self.lower):
            a = np.asarray(arr)
            shifted = np.roll(a, -m)
            shifted[N - m :] += C
            dev = max(dev, float(np.max(np.abs(shifted - a - d))))
        return dev

    def symmetry_order(self, tol: Tolerance = DEFAULT_TOLERANCE) -> int:
        """The largest ``q`` such that the function has period ``circumference/q``
        up to ``tol.symmetry`` (:meth:`symmetry_deviation`).

        ``tol.symmetry`` is tied to the planning margin (see
        :mod:`partfeeder.tolerance`); a function that is farther from a
        period but has no plan with margins of ``tol.margin`` is planned up
        to the symmetry found within ``tol.near_symmetry``
        (:func:`partfeeder.feeders.jaw.plan_step_function`), so "symmetric"
        and "plannable" never contradict.

        Examples
        --------
        >>> f = StepFunction.from_steps([0.5, 2.0, 3.6416, 5.1416], [0.0, 1.5, 3.1416, 4.6416])
        >>> f.symmetry_order(tol=Tolerance(symmetry=1e-3))
        2
        >>> f.symmetry_order()
        1
        """
        N = self.n_stable
        for q in range(N, 1, -1):
            if N % q == 0 and self.symmetry_deviation(q) <= tol.symmetry:
                return q
        return 1

    def period(self, tol: Tolerance = DEFAULT_TOLERANCE) -> float:
        """Period of the step function (spec 2.2.1): ``circumference / q``."""
        return self.circumference / self.symmetry_order(tol)
