"""Shortest plans by breadth-first search over intervals of states.

This is the algorithm of spec 3.3.1 (maintaining, after k actions, the
shortest interval of possible states for every left end point and every mode
of the last action; Lemma 3.3 shows the others are redundant) for *any*
monotonic transfer system (Theorem 3.5).  One level costs O(m^2) vectorised
numpy work, where m is the number of states, so a plan of k actions costs
O(k m^2).  It is exact: it returns a shortest plan, or raises
:class:`~partfeeder.errors.NoDesignExists` when no plan exists (the search
stops when a level improves no interval, as in spec 3.6.2).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from partfeeder.errors import NoDesignExists
from partfeeder.planning.plan import Plan, PlanStep
from partfeeder.planning.system import TransferSystem, Transition, winding_of
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "shortest_plan",
    "level_search",
    "LevelStep",
    "admissible_interval",
    "build_plan",
    "reduced_edges",
]

_INF = np.iinfo(np.int64).max // 4


def window_width(R: Any, tr: Transition, src: np.ndarray, length: np.ndarray,
                 lo_t: np.ndarray, hi_t: np.ndarray) -> np.ndarray:
    """Width of the open window of admissible reorientations (within the
    transition ``tr``) that map the source interval ``(src, src + length)``
    into the lifted target states ``[lo_t, hi_t]``: twice the margin of the
    window's midpoint, which :func:`build_plan` chooses (every planner keeps
    it above ``2 * tol.margin``)."""
    src = np.asarray(src, dtype=np.int64)
    length = np.asarray(length, dtype=np.int64)
    a1, b1 = R.preimage(src, lo_t, hi_t)
    a2, b2 = R.preimage(src + length, lo_t, hi_t)
    lo = np.maximum(np.maximum(a1, a2), tr.lo)
    hi = np.minimum(np.minimum(b1, b2), tr.hi)
    return np.asarray(hi - lo, dtype=np.float64)


def reduced_edges(
    system: TransferSystem, tr: Transition, S: np.ndarray, Ls: np.ndarray,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> tuple[np.ndarray, np.ndarray]:
    """The reduced out-edges of interval nodes along one transition (spec 3.2,
    Lemma 3.3).

    For every source interval ``(S[k], Ls[k])`` (start state, length in states)
    and every target start state ``i``, the length of the shortest interval
    starting at ``i`` that an admissible reorientation maps the source into,
    and that reorientation (kept ``tol.margin`` inside its interval).  For a
    continuous transition the best reorientation aligns the source's left end
    with the left end of the preimage of ``i`` (or comes as close to it as the
    transition allows); for a modular one (``tr.angles``) every angle is tried.
    With a response of winding ``w > 1`` (:func:`~partfeeder.planning.system.winding_of`:
    one turn of the reorientation advances the image by ``w`` periods of
    states, as for the finger on a symmetric part) the ``w`` lifts ``i + j m``
    of a target start have disjoint preimages in one turn, and each is tried.

    Returns
    -------
    length : (len(S), m) int64 array
        ``_INF`` where the target start is unreachable.
    alpha : (len(S), m) float array
    """
    m = system.m
    C = system.circumference
    R = system.responses[tr.target]
    d_eps = tol.margin
    S = np.asarray(S, dtype=np.int64)
    Ls = np.asarray(Ls, dtype=np.int64)
    best_len = np.full((len(S), m), _INF, dtype=np.int64)
    best_alpha = np.zeros((len(S), m))
    if tr.angles is not None:
        rows = np.arange(len(S))
        for a in tr.angles:
            av = np.full(len(S), float(a))
            gl = R.lifted(S, av)
            ln = np.minimum(R.lifted(S + Ls, av) - gl, m - 1)
            col = np.mod(gl, m)
            better = ln < best_len[rows, col]
            best_len[rows[better], col[better]] = ln[better]
            best_alpha[rows[better], col[better]] = float(a)
        return best_len, best_alpha
    tgt = np.arange(m, dtype=np.int64)
    Sg = S[:, None] + np.zeros((1, m), dtype=np.int64)
    Tg = np.zeros((len(S), 1), dtype=np.int64) + tgt[None, :]
    # one turn of the reorientation passes the lifts i, i + m, ..., i + (w-1) m
    # of every target start (w = 1 for pushing devices)
    for lift in range(winding_of(R)):
        plo, phi = R.preimage(Sg, Tg + lift * m, Tg + lift * m)
        width = phi - plo
        d = np.mod(plo - tr.lo, C)
        for case in (0, 1):
            if case == 0:  # aligned with the preimage's left end
                a = tr.lo + d + d_eps  # type: ignore[assignment]
                end = np.minimum(tr.hi, tr.lo + d + width) - d_eps
            else:  # preimage contains tr.lo: start just inside the admissible set
                a = np.full_like(d, tr.lo + d_eps)  # type: ignore[assignment]
                end = np.where(d > C - width, np.minimum(tr.hi, tr.lo + d - C + width),
                               -np.inf) - d_eps
            ok = (a < end) & (width > 2 * d_eps)
            if not np.any(ok):
                continue
            gl = R.lifted(Sg, a)
            gr = R.lifted(Sg + Ls[:, None], a)
            ln = np.minimum(gr - gl, m - 1)
            ok &= np.mod(gl, m) == Tg
            # the margin guarantee on the whole window (as build_plan measures it)
            ok &= window_width(R, tr, Sg, Ls[:, None] + 0 * Sg, gl, gl + ln) > 2 * d_eps
            ln = np.where(ok, ln, _INF)
            better = ln < best_len
            best_len = np.where(better, ln, best_len)
            best_alpha = np.where(better, a, best_alpha)
    return best_len, best_alpha


#: one level of the interval BFS along one transition: ``step(tr, L)`` takes the
#: lengths ``L`` (``_INF`` where unreached) of the source intervals per start
#: state of mode ``tr.source`` and returns, per target start state of mode
#: ``tr.target``, the best new length, the reorientation achieving it and the
#: source start it comes from (``_INF`` / any / -1 where unreachable)
LevelStep = Callable[[Transition, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


def level_search(
    system: TransferSystem, step: LevelStep, tol: Tolerance = DEFAULT_TOLERANCE,
    max_levels: int | None = None,
) -> Plan:
    """The level-by-level BFS over shortest intervals shared by the interval
    planners (spec 3.3.1, Lemma 3.3; stop criterion of spec 3.6.2).

    Level 0 holds every cut of each mode's initial set; level ``k + 1`` keeps,
    per mode and start state, the shortest interval ``step`` reaches from level
    ``k`` (ties: the first transition).  The search ends at the first interval
    of length 0, which is backtracked into a :class:`Plan` by
    :func:`build_plan`, or raises when a level improves no interval (no plan
    exists) or after ``max_levels`` actions.  :func:`shortest_plan` and
    :func:`~partfeeder.planning.output_sensitive.output_sensitive_plan` differ
    only in ``step``.

    Parameters
    ----------
    system : TransferSystem
    step : callable
        ``step(transition, lengths) -> (length, alpha, source_start)``, see
        :data:`LevelStep`.
    tol : Tolerance
    max_levels : int, optional
        Default ``2 m^2 |modes| + 2`` (the number of interval nodes bounds any
        shortest plan).

    Raises
    ------
    NoDesignExists
    """
    m = system.m
    modes = system.modes
    L = {t: np.full(m, _INF, dtype=np.int64) for t in modes}
    for t in modes:
        # every cut of the initial set is an interval (spec 3.3.1)
        starts, lengths = system.initial_cuts(t)
        L[t][starts] = lengths
    best_ever = {t: L[t].copy() for t in modes}
    parents: list[dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]] = []
    levels = [L]
    limit = max_levels if max_levels is not None else 2 * m * m * len(modes) + 2
    goal = _oriented(modes, L)
    while goal is None:
        if len(levels) > limit:
            raise NoDesignExists(f"no {system.name} plan within {limit} actions")
        newL: dict[str, np.ndarray] = {}
        par: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        for t2 in modes:
            bl = np.full(m, _INF, dtype=np.int64)
            ba = np.zeros(m)
            bm = np.full(m, -1, dtype=np.int64)
            bs = np.full(m, -1, dtype=np.int64)
            for tr in system.transitions_into(t2):
                ln, al, src = step(tr, L[tr.source])
                better = ln < bl
                bl = np.where(better, ln, bl)
                ba = np.where(better, al, ba)
                bm = np.where(better, modes.index(tr.source), bm)
                bs = np.where(better, src, bs)
            newL[t2] = bl
            par[t2] = (ba, bm, bs)
        if not any(np.any(newL[t] < best_ever[t]) for t in modes):
            raise NoDesignExists(f"no {system.name} plan exists: no action sequence brings all "
                                 "states together")
        for t in modes:
            best_ever[t] = np.minimum(best_ever[t], newL[t])
        parents.append(par)
        levels.append(newL)
        L = newL
        goal = _oriented(modes, L)
    # backtrack from the oriented interval to level 0
    t, i = goal
    actions: list[tuple[str, float | None]] = []
    intervals: list[tuple[int, int]] = []
    for k in range(len(levels) - 1, -1, -1):
        intervals.append((i, int(levels[k][t][i])))
        if k == 0:
            actions.append((t, None))
            break
        ba, bm, bs = parents[k - 1][t]
        actions.append((t, float(ba[i])))
        t, i = modes[int(bm[i])], int(bs[i])
    actions.reverse()
    intervals.reverse()
    return build_plan(system, actions, intervals, tol)


def _oriented(modes: tuple[str, ...], L: dict[str, np.ndarray]) -> tuple[str, int] | None:
    """The first (mode, start) whose interval has length 0, if any."""
    for t in modes:
        hit = np.flatnonzero(L[t] == 0)
        if len(hit):
            return t, int(hit[0])
    return None


def shortest_plan(
    system: TransferSystem, tol: Tolerance = DEFAULT_TOLERANCE, max_levels: int | None = None
) -> Plan:
    """A shortest plan for a monotonic transfer system (spec Theorem 3.5).

    Parameters
    ----------
    system : TransferSystem
        Must be monotonic (``system.is_monotone``); responses of any winding
        (:func:`~partfeeder.planning.system.winding_of`).
    tol : Tolerance
        Every chosen reorientation keeps ``tol.margin`` from its interval's ends.
    max_levels : int, optional
        Give up after this many actions (default: the number of graph nodes,
        ``2 m^2 |modes|``, which bounds any shortest plan).

    Raises
    ------
    NoDesignExists
        If no sequence of admissible actions brings all states together.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.feeders.jaw import jaw_system
    >>> shortest_plan(jaw_system(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))).length
    2
    """
    if not system.is_monotone:
        raise ValueError("shortest_plan needs a monotonic transfer system; use exhaustive_plan")
    m = system.m

    def step(tr: Transition, cur: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        S = np.flatnonzero(cur < _INF).astype(np.int64)
        if len(S) == 0:
            return np.full(m, _INF, dtype=np.int64), np.zeros(m), np.full(m, -1, dtype=np.int64)
        best_len, best_alpha = reduced_edges(system, tr, S, cur[S], tol)
        src = np.argmin(best_len, axis=0)  # the best source per target start
        cols = np.arange(m)
        return best_len[src, cols], best_alpha[src, cols], S[src]

    return level_search(system, step, tol, max_levels)


def admissible_interval(
    system: TransferSystem,
    tr: Transition,
    src: tuple[int, int],
    dst: tuple[int, int],
    alpha: float,
) -> tuple[float, float]:
    """The open interval of reorientations (containing ``alpha``) that map every
    state of the interval ``src = (start, length)`` into ``dst``."""
    R = system.responses[tr.target]
    i, L = src
    gl = int(R.lifted(np.array([i]), np.array([alpha]))[0])
    lo_t, hi_t = gl, gl + dst[1]
    a1, b1 = R.preimage(np.array([i]), np.array([lo_t]), np.array([hi_t]))
    a2, b2 = R.preimage(np.array([i + L]), np.array([lo_t]), np.array([hi_t]))
    lo = max(float(a1[0]), float(a2[0]), tr.lo)
    hi = min(float(b1[0]), float(b2[0]), tr.hi)
    return lo, hi


def build_plan(
    system: TransferSystem,
    actions: list[tuple[str, float | None]],
    intervals: list[tuple[int, int]] | None,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> Plan:
    """Turn a sequence of (mode, reorientation) into a :class:`Plan` with exact
    possible states, admissible intervals and margins.

    With ``intervals`` (the planner's interval after each action) the
    admissible interval is the set of reorientations mapping the previous
    interval into the next; the chosen reorientation is its midpoint.  Without,
    the reorientations are kept and the interval is the cell of reorientations
    with the same transfer map on the possible states.
    """
    mode0 = actions[0][0]
    possible = system.initial_states(mode0)
    steps = [PlanStep(mode0, None, None, float("inf"), tuple(int(x) for x in possible))]
    prev_mode = mode0
    for k in range(1, len(actions)):
        mode, alpha = actions[k]
        assert alpha is not None
        tr = next(t for t in system.transitions if t.source == prev_mode and t.target == mode)
        if intervals is not None:
            lo, hi = admissible_interval(system, tr, intervals[k - 1], intervals[k], alpha)
            if lo < hi and tr.angles is None:
                alpha = 0.5 * (lo + hi)
        else:
            lo, hi = _cell(system, tr, possible, alpha)
        # a modular action keeps its angle; its margin is the distance to the nearer end
        margin = 0.5 * (hi - lo) if tr.angles is None else min(alpha - lo, hi - alpha)
        new = np.unique(system.apply(possible, mode, alpha))
        steps.append(PlanStep(mode, float(alpha), (float(lo), float(hi)), float(margin),
                              tuple(int(x) for x in new)))
        possible = new
        prev_mode = mode
    return Plan(system, tuple(steps))


def _cell(
    system: TransferSystem, tr: Transition, states: np.ndarray, alpha: float
) -> tuple[float, float]:
    """The maximal interval around ``alpha`` (within the transition) on which the
    transfer map of ``states`` does not change."""
    R = system.responses[tr.target]
    C = system.circumference
    bps = np.concatenate([R.breakpoints(int(s)) for s in states])
    lo, hi = tr.lo, tr.hi
    for b in bps:
        k = np.floor((alpha - b) / C)
        below = b + k * C
        above = below + C
        lo = max(lo, below)
        hi = min(hi, above)
    return float(lo), float(hi)
