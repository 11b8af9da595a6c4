"""Discrete transfer systems: the interface every device plugs into.

Spec Theorem 3.5: a part with a cyclically ordered set of possible (stable)
states, and a feeder whose basic actions map states to states by monotonic
transfer functions.  A :class:`TransferSystem` describes such a feeder
*without any geometry*:

* ``positions``: the states, as positions on a circle of circumference
  ``circumference`` (for a part with rotational symmetry in its transfer
  function this is the quotient circle, one period long; see
  :func:`partfeeder.feeders.jaw.jaw_system`);
* ``modes``: the types of action (``("push",)`` for a jaw, ``("left",
  "right")`` for fences);
* ``responses[mode]``: how an action of that mode with reorientation ``alpha``
  maps every state (a :class:`Response`);
* ``transitions``: for each ordered pair of modes the open interval of
  admissible reorientations (spec Fig. 3.2(b) for fences; the whole circle for
  a jaw).

A response ``G(s, alpha)`` is given in *lifted* form: ``s`` and the result are
integers (state index plus ``m`` times a winding number), ``alpha`` is a real;
``G(s + m, a) = G(s, a) + m`` and ``G(s, a + C) = G(s, a) + w m``, where the
*winding* ``w`` (a positive integer, default 1) says how many periods of
states one turn of the reorientation advances the image: 1 for every pushing
device (the circle of reorientations *is* the quotient circle), ``q`` for the
pulling finger on a part with ``q``-fold symmetry (spec 4.1.2: the pull
direction still turns through ``2*pi`` while the states are one ``1/q`` of the
rim).  A response without a ``winding`` attribute has winding 1
(:func:`winding_of`).  It is monotonic when it is non-decreasing in both arguments; then images of
intervals of states are intervals, which the fast planners exploit.  The
exhaustive planner needs only :meth:`Response.lifted` and
:meth:`Response.breakpoints` and works for non-monotonic responses too.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.angles import wrap_angle  # noqa: F401 - its name here before partfeeder.angles
from partfeeder.errors import InvalidInput
from partfeeder.mechanics.steps import StepFunction

__all__ = [
    "Response", "ShiftResponse", "Transition", "TransferSystem", "winding_of", "nearest_on_circle",
    "step_table", "ScalarShift",
]


@runtime_checkable
class Response(Protocol):
    """Transfer function of one action mode, in lifted form (module docstring).

    An implementation may also have an integer attribute ``winding`` (see
    :func:`winding_of`); it is optional, so it is not part of the protocol.
    """

    @property
    def monotone(self) -> bool:
        """Whether ``G(s, .)`` is monotonic (spec Thm 3.5 needs it)."""
        ...

    def lifted(self, states: ArrayLike, alphas: ArrayLike) -> NDArray[np.int64]:
        """``G(s, alpha)`` for arrays of lifted states and reorientations."""
        ...

    def preimage(
        self, states: ArrayLike, lo_targets: ArrayLike, hi_targets: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """For a monotonic response: the open interval ``(a, b)`` of
        reorientations with ``lo_target <= G(s, alpha) <= hi_target``."""
        ...

    def breakpoints(self, state: int) -> NDArray[np.float64]:
        """Reorientations in ``[0, C)`` at which ``G(state, .)`` changes."""
        ...


def winding_of(response: Response) -> int:
    """The winding ``w`` of a response: ``G(s, a + C) = G(s, a) + w m``.

    ``response.winding`` when the response has one, else 1 (every
    :class:`ShiftResponse`).  The interval planners try the ``w`` lifts of a
    target state per turn of the reorientation (spec 3.3.1 on a winding
    circle; :func:`partfeeder.planning.intervals.reduced_edges`).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> winding_of(SimpleNamespace(monotone=True)), winding_of(SimpleNamespace(winding=3))
    (1, 3)
    >>> winding_of(SimpleNamespace(winding=0))
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidInput: a response's winding must be a positive integer, got 0
    """
    w = getattr(response, "winding", 1)
    if isinstance(w, bool) or not isinstance(w, (int, np.integer)) or w < 1:
        raise InvalidInput(f"a response's winding must be a positive integer, got {w!r}")
    return int(w)


def nearest_on_circle(values: ArrayLike, positions: ArrayLike, C: float) -> NDArray[np.int64]:
    """Index of the nearest of ``positions`` (cyclically, circumference ``C``)
    to every value: O((n + m) log m) by binary search over the sorted
    positions (ties: the smaller index).

    Examples
    --------
    >>> nearest_on_circle([0.1, 3.0, 6.2], [3.1, 0.0, 1.0], 2 * math.pi).tolist()
    [1, 0, 1]
    """
    v = np.asarray(values, dtype=np.float64)
    pos = np.asarray(positions, dtype=np.float64)
    m = len(pos)
    if m <= _SCALAR_NEAREST and len(v) <= _SCALAR_NEAREST:
        return np.array(_nearest_scalar(v.tolist(), pos.tolist(), float(C)), dtype=np.int64)
    order = np.argsort(np.mod(pos, C), kind="stable")
    srt = np.mod(pos, C)[order]
    r = np.mod(v, C)
    k = np.searchsorted(srt, r)
    best = np.full(len(v), -1, dtype=np.int64)
    best_d = np.full(len(v), np.inf)
    for cand in ((k - 1) % m, k % m, (k + 1) % m):
        idx = order[cand]
        d = np.abs(np.mod(r - pos[idx] + C / 2, C) - C / 2)
        better = (d < best_d) | ((d == best_d) & (idx < best))
        best = np.where(better, idx, best)
        best_d = np.where(better, d, best_d)
    return best


#: up to this many values and positions :func:`nearest_on_circle` runs on
#: Python floats (the same operations, :func:`_nearest_scalar`)
_SCALAR_NEAREST = 64


def _nearest_scalar(v: list[float], pos: list[float], C: float) -> list[int]:
    """:func:`nearest_on_circle` on Python floats: the same candidates, the
    same arithmetic (``%`` is numpy's ``mod`` on floats) and the same ties."""
    m = len(pos)
    red = [p % C for p in pos]
    order = sorted(range(m), key=red.__getitem__)
    srt = [red[i] for i in order]
    half = C / 2
    out = []
    for x in v:
        r = x % C
        k = bisect.bisect_left(srt, r)
        best, best_d = -1, math.inf
        for cand in ((k - 1) % m, k % m, (k + 1) % m):
            idx = order[cand]
            d = abs((r - pos[idx] + half) % C - half)
            if d < best_d or (d == best_d and idx < best):
                best, best_d = idx, d
        out.append(best)
    return out


def step_table(response: object) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                          NDArray[np.int64]] | None:
    """``(lower, upper, target)`` of a response that is a step map on the
    states' circle, ``G(s, alpha) = target[j]`` (lifted) for ``x_s + alpha`` in
    step ``(lower[j], upper[j])`` (lifted by the circumference), or ``None``.

    The output-sensitive planner (spec 3.3) needs exactly this, with winding 1:
    a :class:`ShiftResponse` and the gripper's push-grasp response have it.
    """
    steps = getattr(response, "steps", None)
    if not callable(steps) or getattr(response, "winding", 1) != 1:
        return None
    return steps()  # type: ignore[no-any-return]


@dataclass(frozen=True)
class ShiftResponse:
    """The response of a pushing device: ``G(s, alpha) = F(x_s + alpha)``.

    The part in state ``s`` (position ``x_s``) is reoriented by ``alpha`` and
    pushed; it ends in the stable orientation of the step of the (shifted)
    push function ``F`` that contains ``x_s + alpha`` (spec 2.2.1, basic push
    action).  ``F`` must be given on the same circle as the states, and its
    stable values must be states: ``state_of_step[j]`` is the state index of
    ``F.stable[j]``.
    """

    function: StepFunction
    positions: NDArray[np.float64]
    state_of_step: NDArray[np.int64]
    monotone: bool = True

    @classmethod
    def of(cls, function: StepFunction, positions: ArrayLike) -> ShiftResponse:
        """Match the stable values of ``function`` to the nearest ``positions``
        (O(m log m): :func:`nearest_on_circle`)."""
        pos = np.asarray(positions, dtype=np.float64)
        sos = nearest_on_circle(function.stable, pos, function.circumference)
        if len(sos) <= _SCALAR_NEAREST:
            ls = sos.tolist()
            if any(b <= a for a, b in zip(ls, ls[1:], strict=False)):
                raise InvalidInput("push-function stable values do not match the states in order")
        elif np.any(np.diff(sos) <= 0):
            raise InvalidInput("push-function stable values do not match the states in order")
        return cls(function, pos, sos)

    def steps(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
        """``(lower, upper, target state)`` of every step (:func:`step_table`)."""
        f = self.function
        return np.asarray(f.lower), np.asarray(f.upper), self.state_of_step

    def _x(self, s: NDArray[np.int64]) -> NDArray[np.float64]:
        m = len(self.positions)
        return self.positions[np.mod(s, m)] + self.function.circumference * np.floor_divide(s, m)

    def _state(self, j: NDArray[np.int64]) -> NDArray[np.int64]:
        mt = self.function.n_stable
        m = len(self.positions)
        return self.state_of_step[np.mod(j, mt)] + m * np.floor_divide(j, mt)

    def _step(self, t: NDArray[np.int64]) -> NDArray[np.int64]:
        """Inverse of :meth:`_state` for lifted states that are stable values of F
        (other states map to the next step whose state is >= t)."""
        m = len(self.positions)
        mt = self.function.n_stable
        w = np.floor_divide(t, m)
        r = np.mod(t, m)
        j = np.searchsorted(self.state_of_step, r, side="left")
        return j + mt * w

    def lifted(self, states: ArrayLike, alphas: ArrayLike) -> NDArray[np.int64]:
        s = np.asarray(states, dtype=np.int64)
        a = np.asarray(alphas, dtype=np.float64)
        return self._state(self.function.index(self._x(s) + a))

    def preimage(
        self, states: ArrayLike, lo_targets: ArrayLike, hi_targets: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        s = np.asarray(states, dtype=np.int64)
        jl = self._step(np.asarray(lo_targets, dtype=np.int64))
        # largest step whose state <= hi_target
        jh = self._step(np.asarray(hi_targets, dtype=np.int64) + 1) - 1
        f = self.function
        N, C = f.n_stable, f.circumference
        lower = np.asarray(f.lower)
        upper = np.asarray(f.upper)
        lo = lower[np.mod(jl, N)] + C * np.floor_divide(jl, N)
        hi = upper[np.mod(jh, N)] + C * np.floor_divide(jh, N)
        x = self._x(s)
        return lo - x, hi - x

    def breakpoints(self, state: int) -> NDArray[np.float64]:
        f = self.function
        x = float(self._x(np.array([state]))[0])
        return np.sort(np.mod(np.asarray(f.lower) - x, f.circumference))


class ScalarShift:
    """A :class:`ShiftResponse` on Python scalars: ``lifted``, ``preimage`` and
    ``breakpoints`` of one state at a time, with the same IEEE arithmetic as
    the array methods (same operations in the same order), for the planners'
    inner loops on small systems, where numpy's cost per call exceeds the
    work (the tests compare both on random parts).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.feeders.jaw import jaw_system
    >>> R = jaw_system(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])).responses["push"]
    >>> S = ScalarShift(R)
    >>> S.lifted(1, 0.4) == int(R.lifted([1], [0.4])[0])
    True
    """

    def __init__(self, R: ShiftResponse) -> None:
        f = R.function
        # ``tolist`` gives the same Python floats and ints as ``float(x)`` per element
        self.pos: list[float] = np.asarray(R.positions, dtype=np.float64).tolist()
        self.sos: list[int] = np.asarray(R.state_of_step, dtype=np.int64).tolist()
        self.lower: list[float] = np.asarray(f.lower, dtype=np.float64).tolist()
        self.upper: list[float] = np.asarray(f.upper, dtype=np.float64).tolist()
        self.C = float(f.circumference)
        self.N = len(self.lower)
        self.m = len(self.pos)
        #: what the planners derive from the response once (keyed by them)
        self.memo: dict[object, object] = {}

    @staticmethod
    def of(R: ShiftResponse) -> ScalarShift:
        """The :class:`ScalarShift` of ``R``, built once per response (kept
        on the frozen response, which never changes)."""
        hit = R.__dict__.get("_scalar")
        if hit is None:
            hit = ScalarShift(R)
            object.__setattr__(R, "_scalar", hit)
        return hit  # type: ignore[no-any-return]

    def x(self, s: int) -> float:
        """Position of the lifted state ``s``."""
        return self.pos[s % self.m] + self.C * (s // self.m)

    def lifted(self, s: int, a: float) -> int:
        """:meth:`ShiftResponse.lifted` of one state and reorientation."""
        phi = self.x(s) + a
        w = math.floor((phi - self.lower[0]) / self.C)
        j = bisect.bisect_right(self.lower, phi - w * self.C) - 1 + self.N * w
        return self.sos[j % self.N] + self.m * (j // self.N)

    def step(self, t: int) -> int:
        return bisect.bisect_left(self.sos, t % self.m) + self.N * (t // self.m)

    def preimage(self, s: int, lo_t: int, hi_t: int) -> tuple[float, float]:
        """:meth:`ShiftResponse.preimage` of one state and target range."""
        jl = self.step(lo_t)
        jh = self.step(hi_t + 1) - 1
        x = self.x(s)
        return (self.lower[jl % self.N] + self.C * (jl // self.N) - x,
                self.upper[jh % self.N] + self.C * (jh // self.N) - x)

    def breakpoints(self, s: int, C: float) -> list[float]:
        """:meth:`ShiftResponse.breakpoints` of ``s`` (unsorted), reduced modulo ``C``."""
        x = self.x(s)
        return [(lw - x) % self.C % C for lw in self.lower]


@dataclass(frozen=True)
class Transition:
    """Admissible reorientations between two successive actions.

    An action of mode ``target`` that follows an action of mode ``source`` may
    use any reorientation in the open interval ``(lo, hi)`` (radians).  With
    ``angles`` (modular devices, spec 3.7) only those reorientations are
    available; they should lie in ``(lo, hi)``, which then bounds how far an
    angle may drift (its margin).  Every planner honours ``angles``.
    """

    source: str
    target: str
    lo: float
    hi: float
    angles: tuple[float, ...] | None = None

    @property
    def width(self) -> float:
        return self.hi - self.lo


@dataclass(frozen=True)
class TransferSystem:
    """A feeder as a discrete transfer system (spec Theorem 3.5).

    Attributes
    ----------
    positions : (m,) array
        States on the (quotient) circle, sorted, in ``[0, circumference)``.
    circumference : float
        Length of that circle: the period of the transfer function.
    symmetry : int
        ``2*pi / circumference`` rounded, for reporting (1: no symmetry).
    modes : tuple of str
    responses : mapping mode -> Response
    transitions : tuple of Transition
    initial : mapping mode -> (start, length)
        The interval of states possible after a first action of that mode,
        which meets the part in an unknown state; ``length = m - 1`` (all
        states) unless the mode can only produce some of them.
    name : str
        What the states and actions are, for messages.
    initial_sets : mapping mode -> tuple of int, optional
        The exact set of states possible after a first action of that mode,
        when it is not an interval (fences with friction: a first left fence
        leaves only the left-stable states).  Overrides ``initial``; the
        planners start from every cut of it (its cyclic hulls).
    """

    positions: NDArray[np.float64]
    circumference: float
    modes: tuple[str, ...]
    responses: Mapping[str, Response]
    transitions: tuple[Transition, ...]
    symmetry: int = 1
    initial: Mapping[str, tuple[int, int]] = field(default_factory=dict)
    name: str = "feeder"
    initial_sets: Mapping[str, tuple[int, ...]] = field(default_factory=dict)

    @property
    def m(self) -> int:
        """Number of states."""
        return int(len(self.positions))

    def initial_interval(self, mode: str) -> tuple[int, int]:
        """``(start, length)`` of the states possible after a first action
        (the hull with the largest gap cut out, for an ``initial_sets`` entry)."""
        if mode in self.initial_sets:
            starts, lengths = self.initial_cuts(mode)
            if len(starts) == 0:
                raise InvalidInput(f"mode {mode!r} of {self.name!r} has no initial states")
            k = int(np.argmin(lengths))
            return int(starts[k]), int(lengths[k])
        return self.initial.get(mode, (0, self.m - 1))

    def initial_states(self, mode: str) -> NDArray[np.int64]:
        """The sorted state indices possible after a first action of ``mode``."""
        if mode in self.initial_sets:
            return np.unique(np.asarray(self.initial_sets[mode], dtype=np.int64))
        s0, l0 = self.initial.get(mode, (0, self.m - 1))
        return np.unique(np.mod(np.arange(s0, s0 + l0 + 1), self.m)).astype(np.int64)

    def initial_cuts(self, mode: str) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Every interval ``(start, length)`` that is a cyclic hull of the
        initial states of ``mode``: one per gap between consecutive states
        (for the full set: every start, length ``m - 1``)."""
        st = self.initial_states(mode)
        m = self.m
        if len(st) == m:
            return np.arange(m, dtype=np.int64), np.full(m, m - 1, dtype=np.int64)
        prev = np.roll(st, 1)
        lengths = np.mod(prev - st, m)
        return st, lengths.astype(np.int64)

    def transitions_into(self, target: str) -> list[Transition]:
        return [t for t in self.transitions if t.target == target]

    @property
    def is_monotone(self) -> bool:
        return all(r.monotone for r in self.responses.values())

    def apply(self, states: ArrayLike, mode: str, alpha: float) -> NDArray[np.int64]:
        """States (indices in ``0..m-1``) after one action with reorientation ``alpha``."""
        s = np.asarray(states, dtype=np.int64)
        return np.mod(self.responses[mode].lifted(s, np.full(s.shape, alpha)), self.m)

    def full_circle(self) -> float:
        return float(self.circumference * self.symmetry)


