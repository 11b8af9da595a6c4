"""Exact quasi-static simulation of frictionless pushing (spec 2.1.2, 2.2.1).

Independent of :func:`partfeeder.mechanics.push.push_function`: it follows the
part's rotation contact by contact.  With a vertex in contact the part turns
away from the vertex's maximum of the radius function until an edge lies flush
on the jaw; Mason's rule (spec 2.1.2) then says the edge is stable when the
centre of mass projects strictly inside it, and otherwise the part keeps
rolling over the end point on the centre of mass's side.

:func:`simulate_push` follows that rule edge by edge (O(n) per push; the
reference).  :class:`PushSimulator` applies the same rule to every edge once
(O(n log n): each edge is stable or rolls to a neighbour, and the chains are
resolved by pointer doubling) and then answers a push by one binary search
over the sorted edge normals, O(log n), vectorised over many initial
orientations; the tests check it against :func:`simulate_push`.

Start set (:func:`initial_orientations`): the exact model is deterministic
and piecewise constant, so every initial orientation inside one basin (open
step) of the first action ends in the same state; the middle and both ends of
every basin therefore already exercise every distinct run of the plan.  A
fixed number of random starts (:data:`VERIFY_RANDOM_STARTS`) only guards the
basin boundaries themselves (which the caller computes); more of them would
repeat runs already made, so design commands use 32, whatever the part's size.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.angles import TWO_PI
from partfeeder.geometry.part import Part
from partfeeder.mechanics.push import edge_classes, edge_contact_directions
from partfeeder.tolerance import DEFAULT_TOLERANCE, ORIENTATION, ROUNDING, Tolerance

__all__ = [
    "simulate_push", "PushSimulator", "SuccessRate", "PushSimulation", "simulate_action_plan",
    "simulate_plan", "simulate_push_plan", "initial_orientations", "VERIFY_RANDOM_STARTS",
]


#: random initial orientations a design is verified from besides every basin
#: (module docstring: the exact model makes more pointless)
VERIFY_RANDOM_STARTS = 32


def _in_ccw(a: float, lo: float, hi: float) -> bool:
    """Whether angle a is in the ccw arc (lo, hi]."""
    return 0 < (a - lo) % TWO_PI <= (hi - lo) % TWO_PI or (hi - lo) % TWO_PI == 0


def simulate_push(part: Part, phi: float, tol: Tolerance = DEFAULT_TOLERANCE,
                  offset: float = 0.0) -> float:
    """Final contact direction after pushing ``part`` with initial contact
    direction ``phi`` (quasi-static, frictionless; with ``offset`` the
    effective push direction is rotated by ``offset``, as for fences with
    friction)."""
    h = np.asarray(part.hull)
    n = len(h)
    theta = edge_contact_directions(part)
    phi = phi % TWO_PI
    # edge flush already?
    for k in range(n):
        if abs(math.remainder(phi - theta[k], TWO_PI)) <= tol.angle:
            e = k
            break
    else:
        # vertex k in contact: theta[k-1] < phi < theta[k]
        k = next(k for k in range(n) if _in_ccw(phi, float(theta[k - 1]), float(theta[k])))
        rk = part.hull_to_com[k]  # accurate wherever the part is
        beta = math.atan2(float(rk[1]), float(rk[0])) - offset
        # radius ~ cos(phi - beta): decreases away from beta
        e = k if math.remainder(phi - beta, TWO_PI) > 0 else (k - 1) % n
    # the edge lies flush; Mason's rule with the shared meta-stable predicate
    # (an edge with a half-step below tol.angle is not a resting edge)
    cls = edge_classes(part, tol, offset=offset)
    for _ in range(n + 1):
        if cls[e] == 0:
            return float(theta[e])
        e = (e + int(cls[e])) % n
    raise RuntimeError("push simulation did not settle")  # pragma: no cover


def _wrap(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """``math.remainder(x, 2*pi)`` for ``|x| < 4*pi``, elementwise and as exact
    (one subtraction of 2*pi is exact there, Sterbenz), so that signs at a
    boundary agree with the scalar simulations."""
    return np.where(x > math.pi, x - TWO_PI, np.where(x < -math.pi, x + TWO_PI, x))


class PushSimulator:
    """The exact push model of :func:`simulate_push`, precomputed for one part
    and one friction ``offset``: O(n log n) to build, O(log n) per push.

    Every hull edge is classified once by Mason's rule (stable when the line
    of pushing through the centre of mass meets it strictly inside; else it
    rolls over the end point on the centre of mass's side), and the chains of
    rolling edges are resolved by pointer doubling into the stable edge each
    ends on.  A push from contact direction ``phi`` then finds the touching
    vertex (or flush edge) by binary search over the sorted edge normals and
    looks up where it ends.

    Examples
    --------
    >>> sq = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> sim = PushSimulator(sq)
    >>> [round(float(x), 4) for x in sim([0.2, 1.2, 2.0, 5.0])]
    [0.0, 1.5708, 1.5708, 4.7124]
    >>> all(math.isclose(float(sim([p])[0]), simulate_push(sq, p)) for p in (0.2, 1.2, 2.0, 5.0))
    True
    """

    def __init__(self, part: Part, tol: Tolerance = DEFAULT_TOLERANCE, offset: float = 0.0) -> None:
        h = np.asarray(part.hull, dtype=np.float64)
        n = len(h)
        theta = edge_contact_directions(part)
        rel = part.hull_to_com  # c - h, accurate wherever the part is
        # the one stability predicate (Mason's rule decided exactly), shared
        # with the push function and simulate_push: a band of tol.angle here
        # once sent a plan of a part with its centre of mass near a vertex's
        # normal to another edge than the planner and the exact model
        from partfeeder.mechanics.push import SCALAR_MAX_VERTICES, edge_classes

        side = edge_classes(part, tol, offset=offset)
        chains = _settle_small(side.tolist()) if n <= SCALAR_MAX_VERTICES else None
        self.tol = tol
        self.theta = theta
        self.n = n
        # the vertex k (between edges k-1 and k) turns the part towards edge k
        # when the contact direction is ccw of its direction to c (minus offset)
        self.beta = np.arctan2(rel[:, 1], rel[:, 0]) - offset
        # a contact direction this far (radians) from both neighbouring edge
        # normals touches no edge flush: the flush test is tol.angle wide, and
        # its rounding error (a few ulps of 4 pi) is far below ROUNDING
        self._far = 1e3 * tol.angle + ROUNDING
        # the lookup tables of __call__ (arrays) and of pusher (lists), built
        # on first use
        self._tab: NDArray[np.float64] | None = None
        self._push: Callable[[float], float] | None = None
        self._fields: tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.int64],
                            NDArray[np.float64]] | None = None
        self._lists: tuple[list[float], list[float], list[int], list[float]] | None = None
        if chains is not None:
            # a small part whose every chain settles: the same quantities as
            # below on Python floats (a stable sort is argsort(kind="stable"));
            # the arrays are made only if asked for
            th: list[float] = theta.tolist()
            order = sorted(range(n), key=th.__getitem__)
            self._lists = ([th[k] for k in chains], self.beta.tolist(), order,
                           [th[k] for k in order])
            self.all_settle = True
            return
        # pointer doubling: every edge's chain of roll-overs, resolved
        idx = np.arange(n)
        stable = side == 0
        nxt = np.where(stable, idx, np.where(side > 0, (idx + 1) % n, (idx - 1) % n))
        for _ in range(max(1, int(n).bit_length() + 1)):
            nxt = nxt[nxt]
        # an edge whose chain does not end on a stable edge (a degenerate cycle)
        # only matters if a push reaches it, as in simulate_push
        settles = stable[nxt]
        self.all_settle = bool(np.all(settles))
        order_a = np.argsort(theta, kind="stable")
        self._fields = (theta[nxt], settles, order_a, theta[order_a])

    def _arrays(self) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.int64],
                               NDArray[np.float64]]:
        if self._fields is None:
            assert self._lists is not None
            final, _, order, srt = self._lists
            self._fields = (np.array(final), np.ones(self.n, dtype=bool),
                            np.array(order, dtype=np.int64), np.array(srt))
        return self._fields

    @property
    def final(self) -> NDArray[np.float64]:
        """Per edge, the stable edge's contact direction its chain ends on."""
        return self._arrays()[0]

    @property
    def settles(self) -> NDArray[np.bool_]:
        """Per edge, whether its chain of roll-overs ends on a stable edge."""
        return self._arrays()[1]

    @property
    def order(self) -> NDArray[np.int64]:
        """The edges by contact direction (a stable sort)."""
        return self._arrays()[2]

    @property
    def sorted(self) -> NDArray[np.float64]:
        """The sorted edge contact directions."""
        return self._arrays()[3]

    def _tables(self) -> NDArray[np.float64]:
        """Per insertion point ``pos`` of a push (0..n) into the sorted
        normals: the vertex ``hi`` whose cone ends at the first normal at or
        ccw of it, the edge ``lo`` before, and what a push needs of them, in
        the rows of one table (one gather per push): theta[hi], theta[lo],
        beta[hi], final[hi] (the vertex rolls onto edge hi), final[hi - 1]
        (... or onto edge hi - 1), and the sorted normals either side, unwrapped."""
        if self._tab is None:
            n, order, srt = self.n, self.order, self.sorted
            self._hi = np.concatenate([order, order[:1]])  # order[pos % n]
            self._lo = np.concatenate([order[-1:], order])  # order[(pos - 1) % n]
            base = np.concatenate([self.theta, self.beta, self.final, srt[-1:] - TWO_PI, srt,
                                   srt[:1] + TWO_PI])
            hi = self._hi
            ext = np.arange(n + 1)
            self._tab = base[np.array([hi, self._lo, hi + n, hi + 2 * n,
                                       (hi - 1) % n + 2 * n, ext + 3 * n, ext + 3 * n + 1])]
        return self._tab

    def __call__(self, phi: ArrayLike) -> NDArray[np.float64]:
        """Final contact directions after pushing from contact directions ``phi``."""
        p = np.mod(np.asarray(phi, dtype=np.float64), TWO_PI)
        pos = self.sorted.searchsorted(p, side="left")
        th_hi, th_lo, beta_hi, fin_turn, fin_back, below, above = self._tables()[:, pos]
        # vertex hi in contact: it rolls onto edge hi or edge hi - 1
        turn = _wrap(p - beta_hi) > 0
        if self.all_settle and p.size and min(float((p - below).min()),
                                              float((above - p).min())) > self._far:
            # every start is farther than _far from both neighbouring normals,
            # so no edge is flush (the test below is within tol.angle): one choice
            return np.where(turn, fin_turn, fin_back)
        d_hi = np.abs(np.remainder(p - th_hi + math.pi, TWO_PI) - math.pi)
        d_lo = np.abs(np.remainder(p - th_lo + math.pi, TWO_PI) - math.pi)
        flush_lo = d_lo <= self.tol.angle
        flush_hi = d_hi <= self.tol.angle
        if self.all_settle and not (flush_lo.any() or flush_hi.any()):
            return np.where(turn, fin_turn, fin_back)
        n = self.n
        hi, lo = self._hi[pos], self._lo[pos]
        e = np.where(turn, hi, (hi - 1) % n)
        # an edge (nearly) flush is the first edge (the lower index of two, as
        # simulate_push scans edges in order)
        both = flush_lo & flush_hi
        e = np.where(flush_hi, hi, e)
        e = np.where(flush_lo, lo, e)
        e = np.where(both, np.minimum(lo, hi), e)
        if not np.all(self.settles[e]):
            raise RuntimeError("push simulation did not settle")  # pragma: no cover
        return np.asarray(self.final[e])

    def one(self, phi: float) -> float:
        """:meth:`__call__` of one contact direction, on Python floats (the
        same operations: ``%`` is numpy's ``mod``, ``bisect_left`` its
        ``searchsorted``), for small parts and the few distinct orientations
        a design leaves after its first fence (:meth:`pusher`)."""
        return self.pusher()(phi)

    def pusher(self) -> Callable[[float], float]:
        """:meth:`one` as a function of the contact direction alone, its
        tables (those of :meth:`_tables`, as lists) bound once."""
        if self._push is not None:
            return self._push
        n = self.n
        theta: list[float] = self.theta.tolist()
        if self._lists is not None:
            final, beta, order, srt = self._lists
            settles = [True] * n
        else:
            order = self.order.tolist()
            beta = self.beta.tolist()
            final = self.final.tolist()
            settles = self.settles.tolist()
            srt = self.sorted.tolist()
        his = order + order[:1]
        los = order[-1:] + order
        th_hi = [theta[k] for k in his]
        th_lo = [theta[k] for k in los]
        beta_hi = [beta[k] for k in his]
        fin_turn = [final[k] for k in his]
        fin_back = [final[(k - 1) % n] for k in his]
        below = [srt[-1] - TWO_PI, *srt]
        above = [*srt, srt[0] + TWO_PI]
        all_settle, far, angle = self.all_settle, self._far, self.tol.angle
        pi, two_pi, bisect_left = math.pi, TWO_PI, bisect.bisect_left

        def push(phi: float) -> float:
            p = phi % two_pi
            pos = bisect_left(srt, p)
            x = p - beta_hi[pos]
            turn = (x - two_pi if x > pi else x + two_pi if x < -pi else x) > 0
            if all_settle and p - below[pos] > far and above[pos] - p > far:
                # farther than ``far`` from both neighbouring normals: no edge
                # is flush (as in __call__)
                return fin_turn[pos] if turn else fin_back[pos]
            flush_lo = abs((p - th_lo[pos] + pi) % two_pi - pi) <= angle
            flush_hi = abs((p - th_hi[pos] + pi) % two_pi - pi) <= angle
            hi, lo = his[pos], los[pos]
            if flush_lo and flush_hi:
                e = min(lo, hi)
            elif flush_lo:
                e = lo
            elif flush_hi:
                e = hi
            else:
                e = hi if turn else (hi - 1) % n
            if not settles[e]:
                raise RuntimeError("push simulation did not settle")  # pragma: no cover
            return final[e]

        self._push = push
        return push


#: the random starts of :func:`initial_orientations` per ``(n_random, seed)``
#: (read-only; the same numbers every time, drawn once)
_RANDOM_STARTS: dict[tuple[int, int], NDArray[np.float64]] = {}


def _random_starts(n_random: int, seed: int) -> NDArray[np.float64]:
    if type(seed) is not int or type(n_random) is not int:
        return np.random.default_rng(seed).uniform(0, TWO_PI, n_random)
    key = (n_random, seed)
    hit = _RANDOM_STARTS.get(key)
    if hit is None:
        hit = np.random.default_rng(seed).uniform(0, TWO_PI, n_random)
        hit.setflags(write=False)
        if len(_RANDOM_STARTS) < 16:
            _RANDOM_STARTS[key] = hit
    return hit


def _settle_small(side: list[int]) -> list[int] | None:
    """The stable edge each edge's chain of roll-overs ends on (what the
    pointer doubling of :class:`PushSimulator` gives), followed edge by edge;
    ``None`` if a chain does not settle (then the doubling decides)."""
    n = len(side)
    out = [-1] * n
    for e in range(n):
        if out[e] >= 0:
            continue
        path = [e]
        x = e
        while side[x]:
            x = (x + side[x]) % n
            if out[x] >= 0:
                x = out[x]
                break
            if len(path) > n:
                return None
            path.append(x)
        for y in path:
            out[y] = x
    return out


def initial_orientations(unstable: ArrayLike, n_random: int = VERIFY_RANDOM_STARTS, seed: int = 0,
                         eps: float = 1e-6) -> NDArray[np.float64]:
    """Initial contact directions for verification: the middle and both ends
    of every step (basin) between the given boundaries, plus random ones."""
    u = np.asarray(unstable, dtype=np.float64)
    if 0 < len(u) <= 64:  # on Python floats: the same operations, no cost per call
        bl = sorted(x % TWO_PI for x in u.tolist())
        nl = bl[1:] + [bl[0] + TWO_PI]
        rand: list[float] = _random_starts(n_random, seed).tolist()
        return np.array([x % TWO_PI for x in
                         [0.5 * (x + y) for x, y in zip(bl, nl, strict=True)]
                         + [x + eps for x in bl] + [y - eps for y in nl] + rand])
    b = np.sort(np.mod(u, TWO_PI))
    nxt = np.concatenate([b[1:], b[:1]])  # np.roll(b, -1), without its cost per call
    nxt[-1] += TWO_PI
    mids = 0.5 * (b + nxt)
    return np.concatenate([mids, b + eps, nxt - eps, _random_starts(n_random, seed)]) % TWO_PI


class SuccessRate:
    """``verified`` and ``success_rate`` of a simulation result from its
    per-run boolean array ``ok`` (a field or a property of the subclass)."""

    ok: NDArray[np.bool_]

    @property
    def verified(self) -> bool:
        """Whether every simulated run ended as the design says."""
        return bool(np.all(self.ok))

    @property
    def success_rate(self) -> float:
        """The fraction of simulated runs that ended as the design says."""
        return float(np.mean(self.ok))


@dataclass(frozen=True)
class PushSimulation(SuccessRate):
    """Where each initial orientation ends."""

    initial: NDArray[np.float64]
    final: NDArray[np.float64]
    period: float
    expected: float

    @property
    def ok(self) -> NDArray[np.bool_]:  # type: ignore[override]
        d = np.mod(self.final - self.expected + self.period / 2, self.period) - self.period / 2
        return np.abs(d) <= ORIENTATION

    @property
    def verified(self) -> bool:
        """Whether every run ended in ``expected`` (:attr:`ok` everywhere; a
        few hundred runs on Python floats, the same operations)."""
        if len(self.final) > 256:
            return super().verified
        P, e = self.period, self.expected
        h = P / 2
        return all(abs((f - e + h) % P - h) <= ORIENTATION for f in self.final.tolist())

    @property
    def success_rate(self) -> float:
        """The fraction of runs that ended in ``expected`` (the same tests as
        :attr:`verified`; the mean of booleans is their count over the runs)."""
        if len(self.final) > 256:
            return super().success_rate
        P, e = self.period, self.expected
        h = P / 2
        fin = self.final.tolist()
        ok = sum(abs((f - e + h) % P - h) <= ORIENTATION for f in fin)
        return ok / len(fin) if fin else super().success_rate


def simulate_action_plan(
    action: Callable[[Part, float, Tolerance], float],
    part: Part,
    reorientations: list[float],
    period: float,
    expected: float,
    unstable: ArrayLike,
    *,
    n_random: int = VERIFY_RANDOM_STARTS,
    seed: int = 0,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> PushSimulation:
    """Run a plan of one planar action (``action(part, phi, tol)`` is the
    final contact direction from contact direction ``phi``: a push, a squeeze,
    a push-grasp) from every basin between the ``unstable`` boundaries and from
    ``n_random`` random initial orientations; the first action meets the
    unknown orientation, each reorientation is followed by one more action.
    One scalar call per start and action (the reference for
    :func:`simulate_plan`, which does the same with a vectorised action).

    Examples
    --------
    >>> sq = Part.from_vertices([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> sim = simulate_action_plan(simulate_push, sq, [], math.pi / 2, 0.0,
    ...                            [math.pi / 4], n_random=20)
    >>> sim.verified, len(sim.initial)
    (True, 23)
    """
    init = initial_orientations(unstable, n_random, seed)
    fin = np.empty_like(init)
    for i, phi in enumerate(init):
        o = action(part, float(phi), tol)
        for a in reorientations:
            o = action(part, o + a, tol)
        fin[i] = o
    return PushSimulation(init, fin, period, expected)


def simulate_plan(
    action: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    reorientations: list[float],
    period: float,
    expected: float,
    unstable: ArrayLike,
    *,
    n_random: int = VERIFY_RANDOM_STARTS,
    seed: int = 0,
) -> PushSimulation:
    """:func:`simulate_action_plan` with a vectorised action
    (``action(phis) -> finals``, e.g. a :class:`PushSimulator`): every start
    advances through the plan together, one array call per action.

    Examples
    --------
    >>> sq = Part.from_vertices([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> sim = simulate_plan(PushSimulator(sq), [], math.pi / 2, 0.0, [math.pi / 4], n_random=20)
    >>> sim.verified, len(sim.initial)
    (True, 23)
    """
    init = initial_orientations(unstable, n_random, seed)
    o = action(init)
    for a in reorientations:
        o = action(o + a)
    return PushSimulation(init, np.asarray(o, dtype=np.float64), period, expected)


def simulate_push_plan(
    part: Part,
    reorientations: list[float],
    period: float,
    expected: float,
    *,
    n_random: int = VERIFY_RANDOM_STARTS,
    seed: int = 0,
    tol: Tolerance = DEFAULT_TOLERANCE,
    unstable: ArrayLike | None = None,
) -> PushSimulation:
    """Run a push plan from every basin and from random initial orientations
    (:class:`PushSimulator`: O(n log n + starts * pushes * log n))."""
    if unstable is None:
        from partfeeder.mechanics.push import push_function

        unstable = push_function(part, tol).unstable
    sim = PushSimulator(part, tol)
    if not reorientations:
        return simulate_plan(sim, reorientations, period, expected, unstable,
                             n_random=n_random, seed=seed)
    # the first push leaves every start in one of the few stable orientations:
    # the rest of the plan runs once per distinct orientation, on Python
    # floats (PushSimulator.pusher: the same operations as the array call)
    init = initial_orientations(unstable, n_random, seed)
    first: list[float] = sim(init).tolist()
    distinct = list(dict.fromkeys(first))
    cur = distinct
    push = sim.pusher()
    for a in reorientations:
        cur = [push(o + a) for o in cur]
    end = dict(zip(distinct, cur, strict=True))
    return PushSimulation(init, np.array([end[o] for o in first], dtype=np.float64), period,
                          expected)
