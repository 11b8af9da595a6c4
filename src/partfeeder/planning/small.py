"""The output-sensitive shortest plan (spec 3.3, Theorem 3.8) of a small
system, on Python scalars from start to end.

A fence design of a random 20-gon has 3 to 20 states.  On systems that small
numpy's cost per call (about a microsecond) exceeds the arithmetic of a whole
level, so :func:`~partfeeder.planning.output_sensitive.output_sensitive_plan`
hands systems of at most
:data:`~partfeeder.planning.output_sensitive.SCALAR_MAX_STATES` states whose
responses are all :class:`~partfeeder.planning.ShiftResponse` to
:func:`small_plan`.  It is the same algorithm with the same arithmetic: the
level set-up of every transition (target steps, query ranges of aligned and
penalised sources, spec 3.3.2), each level (range minima as the leftmost
minimum of each range, which is what the sparse tables return), the level
loop of :func:`~partfeeder.planning.intervals.level_search` (ties to the
first transition, the stop criterion of spec 3.6.2), the backtracking and
:func:`~partfeeder.planning.intervals.build_plan` (admissible intervals,
midpoints, margins, exact possible sets), every value computed by the same
IEEE operations in the same order as the array code, so the plans are
identical (the tests compare them reorientation for reorientation on random
parts).

Reference: R.-P. Berretty, *Geometric design of part feeders*, PhD thesis,
Utrecht University, 2000, §3.3 (Lemma 3.7, Theorem 3.8) and §3.7.2 (modular
transitions).
"""

from __future__ import annotations

import bisect
import functools
import math
from collections.abc import Callable

from partfeeder.errors import NoDesignExists
from partfeeder.planning.plan import Plan, PlanStep
from partfeeder.planning.system import ScalarShift, ShiftResponse, TransferSystem, Transition
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["small_plan", "applies", "initial_cuts", "initial_states"]

#: the "unreached" interval length (``planning.intervals._INF``)
_INF = (2**63 - 1) // 4

#: per target start of one mode: the best length, reorientation, source mode
#: and source start found so far in a level
_Best = tuple[list[int], list[float], list[int], list[int]]


def applies(system: TransferSystem, max_states: int) -> bool:
    """Whether :func:`small_plan` runs ``system``: at most ``max_states``
    states, every response a :class:`~partfeeder.planning.ShiftResponse`."""
    return 0 < len(system.positions) <= max_states and all(
        type(R) is ShiftResponse for R in system.responses.values())


def initial_states(system: TransferSystem, mode: str) -> list[int]:
    """:meth:`TransferSystem.initial_states` as a sorted list of ints."""
    m = len(system.positions)
    if mode in system.initial_sets:
        return sorted({int(x) for x in system.initial_sets[mode]})
    s0, l0 = system.initial.get(mode, (0, m - 1))
    return sorted({x % m for x in range(s0, s0 + l0 + 1)})


def initial_cuts(system: TransferSystem, mode: str) -> tuple[list[int], list[int]]:
    """:meth:`TransferSystem.initial_cuts` as lists of ints."""
    st = initial_states(system, mode)
    m = len(system.positions)
    if len(st) == m:
        return list(range(m)), [m - 1] * m
    return st, [(st[k - 1] - st[k]) % m for k in range(len(st))]


def _wide_steps(S: ScalarShift, m: int, two: float) -> tuple[list[int], list[float],
                                                             list[float]]:
    """The target states and the ends of the steps of ``S`` wider than
    ``two``, in order (computed once per response: the transitions into one
    mode share them)."""
    key = ("wide", m, two)
    hit = S.memo.get(key)
    if hit is None:
        tgt, p_lo, p_hi = [], [], []
        for a, b, t in zip(S.lower, S.upper, S.sos, strict=True):
            if (b - a) > two:
                tgt.append(t % m)
                p_lo.append(a)
                p_hi.append(b)
        hit = S.memo[key] = (tgt, p_lo, p_hi)
    return hit  # type: ignore[return-value]


class _Continuous:
    """Everything about one continuous transition that does not change
    between levels (``output_sensitive._ContinuousLevel`` on scalars)."""

    def __init__(self, system: TransferSystem, tr: Transition, S: ScalarShift,
                 X: list[float], X2: list[float], C: float, eps: float) -> None:
        m = len(X)
        self.S, self.m, self.C, self.eps, self.X = S, m, C, eps, X
        self.lo_tr, self.hi_tr = float(tr.lo), float(tr.hi)
        lo_tr = self.lo_tr
        two = 2 * eps
        tgt, p_lo, p_hi = _wide_steps(S, m, two)
        self.tgt, self.p_lo = tgt, p_lo
        w = tr.hi - tr.lo
        self.all_aligned = w - two >= C
        # one tuple per query, in candidate order: (table 0 aligned / 1
        # penalised, range of source starts on the doubled circle, p_lo, target)
        queries: list[tuple[int, int, int, float, int]] = []
        if not self.all_aligned and tgt:
            x0 = X[0]
            base = [x0 + (pl - lo_tr - x0) % C for pl in p_lo]
            span = w - two
            right, left = bisect.bisect_right, bisect.bisect_left
            # (a) sources that align their left end with p_lo
            for r, b in enumerate(base):
                a = b - span
                if a < x0:
                    a, b = a + C, b + C
                lo_i = right(X2, a)
                hi_i = right(X2, b)
                if hi_i > lo_i:
                    queries.append((0, lo_i, hi_i, p_lo[r], tgt[r]))
            # (b) sources that enter the step only by the smallest reorientation
            # (whose candidates all fail unless lo < lo + eps < hi)
            for r, a2 in enumerate(base):
                lo_i = right(X2, a2)
                hi_i = left(X2, a2 + (p_hi[r] - p_lo[r] - two))
                if hi_i > lo_i and lo_tr < lo_tr + eps < self.hi_tr:
                    queries.append((1, lo_i, hi_i, p_lo[r], tgt[r]))
        else:
            queries = [(0, 0, 0, pl, t) for pl, t in zip(p_lo, tgt, strict=True)]
        self.queries = queries
        self.rows = len(queries)
        # ScalarShift.x of the lifted states 0 .. 2m - 1 (sources and their
        # right ends: lengths are below m), the same values, computed once
        self.xs = [S.pos[k % m] + S.C * (k // m) for k in range(2 * m)]

    def __call__(self, L: list[int], D: list[float], D2: list[float], R2: list[float],
                 best: _Best, src_mode: int) -> None:
        """Improve ``best`` (length, reorientation, source mode, source start
        per target start, from the transitions before this one) in place.

        A candidate is taken when it is strictly shorter than what ``best``
        holds, so per target the first shortest candidate of this transition
        wins, and only if it beats the earlier transitions: what the array
        code's per-transition minimum followed by ``level_search``'s strict
        comparison gives.  ``lifted`` and ``preimage`` are
        :class:`ScalarShift`'s, inlined (the same operations)."""
        if not self.rows:
            return
        S, m, C, eps, X = self.S, self.m, self.C, self.eps, self.X
        lo_tr, hi_tr = self.lo_tr, self.hi_tr
        bl, ba, bm, bs = best
        aligned_all = self.all_aligned
        j = D.index(min(D)) if aligned_all else 0  # the leftmost minimum, as np.argmin
        two = 2 * eps
        inf = math.inf
        xs, sos, lower, upper = self.xs, S.sos, S.lower, S.upper
        SC, N, lower0 = S.C, S.N, S.lower[0]
        floor, bisect_right, bisect_left = math.floor, bisect.bisect_right, bisect.bisect_left
        for t, lo, hi, plo, i in self.queries:
            if bl[i] == 0:  # nothing is shorter
                continue
            if not aligned_all:
                # the range minimum: its leftmost minimum, as the sparse tables give it
                if hi - lo == 1:
                    j = lo % m
                else:
                    seg = (D2 if t == 0 else R2)[lo:hi]
                    j = (lo + seg.index(min(seg))) % m
            if not D[j] < inf:
                continue
            # aligned: the first lift of p_lo - x_j at or above lo; else the smallest
            alpha = (lo_tr + (plo - X[j] - lo_tr) % C + eps) if t == 0 else lo_tr + eps
            if not lo_tr < alpha < hi_tr:
                continue
            # gl = S.lifted(j, alpha)
            xj = xs[j]
            phi = xj + alpha
            w = floor((phi - lower0) / SC)
            k = bisect_right(lower, phi - w * SC) - 1 + N * w
            gl = sos[k % N] + m * (k // N)
            if gl % m != i:
                continue
            jr = j + L[j]
            xr = xs[jr]
            phi = xr + alpha
            w = floor((phi - lower0) / SC)
            k = bisect_right(lower, phi - w * SC) - 1 + N * w
            ln = min(sos[k % N] + m * (k // N) - gl, m - 1)
            if ln >= bl[i]:
                continue
            # S.preimage(j, gl, gl + ln) and S.preimage(jr, gl, gl + ln)
            ht = gl + ln + 1
            jl = bisect_left(sos, gl % m) + N * (gl // m)
            jh = bisect_left(sos, ht % m) + N * (ht // m) - 1
            pl = lower[jl % N] + SC * (jl // N)
            ph = upper[jh % N] + SC * (jh // N)
            if not min(ph - xj, ph - xr, hi_tr) - max(pl - xj, pl - xr, lo_tr) > two:
                continue
            bl[i], ba[i], bm[i], bs[i] = ln, alpha, src_mode, j


def _modular_step(S: ScalarShift, angles: list[float], m: int, L: list[int], D: object,
                  D2: object, R2: object, best: _Best, src_mode: int) -> None:
    """:func:`_modular` with the arguments of :meth:`_Continuous.__call__`."""
    _modular(S, angles, L, m, best, src_mode)


def _modular(S: ScalarShift, angles: list[float], L: list[int], m: int, best: _Best,
             src_mode: int) -> None:
    """``output_sensitive._level_modular`` on scalars, improving ``best`` in
    place (as :meth:`_Continuous.__call__`): every reached source under every
    angle; per target, the shortest, ties to the first (source, angle) pair
    (spec 3.7.2)."""
    bl, ba, bm, bs = best
    for s in range(m):
        if L[s] >= _INF:
            continue
        for a in angles:
            gl = S.lifted(s, a)
            ln = min(S.lifted(s + L[s], a) - gl, m - 1)
            col = gl % m
            if ln < bl[col]:
                bl[col], ba[col], bm[col], bs[col] = ln, a, src_mode, s


def small_plan(
    system: TransferSystem, tol: Tolerance = DEFAULT_TOLERANCE, max_levels: int | None = None
) -> Plan:
    """:func:`~partfeeder.planning.output_sensitive.output_sensitive_plan` of a
    system that :func:`applies` to, on Python scalars: the same plan.

    Raises
    ------
    NoDesignExists
        If a level improves no interval (no plan exists), or ``max_levels``.
    """
    m = len(system.positions)
    modes = system.modes
    C = float(system.circumference)
    eps = float(tol.margin)
    X: list[float] = system.positions.tolist()
    X2 = X + [x + C for x in X]
    scal = {t: ScalarShift.of(R) for t, R in system.responses.items()}  # type: ignore[arg-type]
    # per target mode, its transitions in order: (level step, source mode, its index)
    into: dict[str, list[tuple[Callable[..., None], str, int]]] = {t: [] for t in modes}
    for tr in system.transitions:
        if tr.target not in into:
            continue
        S = scal[tr.target]
        if tr.angles is None:
            step: Callable[..., None] = _Continuous(system, tr, S, X, X2, C, eps)
        else:
            step = functools.partial(_modular_step, S, [float(a) for a in tr.angles], m)
        into[tr.target].append((step, tr.source, modes.index(tr.source)))

    L: dict[str, list[int]] = {}
    for t in modes:
        cur = [_INF] * m
        starts, lengths = initial_cuts(system, t)
        for s, ln in zip(starts, lengths, strict=True):
            cur[s] = ln
        L[t] = cur
    best_ever = {t: list(L[t]) for t in modes}
    parents: list[dict[str, tuple[list[float], list[int], list[int]]]] = []
    levels = [L]
    limit = max_levels if max_levels is not None else 2 * m * m * len(modes) + 2
    goal = _oriented(modes, L)
    inf = math.inf
    while goal is None:
        if len(levels) > limit:
            raise NoDesignExists(f"no {system.name} plan within {limit} actions")
        # per source mode: spans D of the source intervals, on the doubled
        # circle, and their right ends x + D (built once, shared by transitions)
        spans: dict[str, tuple[list[float], list[float], list[float]] | None] = {}
        for t in modes:
            cur = L[t]
            if min(cur) >= _INF:
                spans[t] = None
                continue
            D = [(X[(j + cur[j]) % m] + C * ((j + cur[j]) // m) - X[j]) if cur[j] < _INF
                 else inf for j in range(m)]
            D2 = D + D
            spans[t] = (D, D2, [x + d for x, d in zip(X2, D2, strict=True)])
        newL: dict[str, list[int]] = {}
        par: dict[str, tuple[list[float], list[int], list[int]]] = {}
        for t2 in modes:
            best: _Best = ([_INF] * m, [0.0] * m, [-1] * m, [-1] * m)
            for step, src, src_mode in into[t2]:
                sp = spans[src]
                if sp is not None:
                    step(L[src], sp[0], sp[1], sp[2], best, src_mode)
            newL[t2] = best[0]
            par[t2] = best[1:]
            if 0 in best[0]:
                # the goal is this mode's first interval of length 0 (no earlier
                # mode has one), whatever the later modes reach: they are not needed
                break
        # a level that improves no interval ends the search (spec 3.6.2): the
        # best lengths change exactly when some new one is shorter
        improved = False
        for t in newL:
            be = [min(a, b) for a, b in zip(best_ever[t], newL[t], strict=True)]
            improved = improved or be != best_ever[t]
            best_ever[t] = be
        if not improved:
            raise NoDesignExists(f"no {system.name} plan exists: no action sequence brings all "
                                 "states together")
        parents.append(par)
        levels.append(newL)
        L = newL
        goal = _oriented(modes, L)
    t, i = goal
    actions: list[tuple[str, float | None]] = []
    intervals: list[tuple[int, int]] = []
    for k in range(len(levels) - 1, -1, -1):
        intervals.append((i, levels[k][t][i]))
        if k == 0:
            actions.append((t, None))
            break
        ba, bm, bs = parents[k - 1][t]
        actions.append((t, ba[i]))
        t, i = modes[bm[i]], bs[i]
    actions.reverse()
    intervals.reverse()
    return small_build_plan(system, actions, intervals, scal)


def _oriented(modes: tuple[str, ...], L: dict[str, list[int]]) -> tuple[str, int] | None:
    """The first (mode, start) whose interval has length 0, if any (``L``
    may lack the modes after such a one)."""
    for t in modes:
        cur = L[t]
        if 0 in cur:
            return t, cur.index(0)
    return None


def small_build_plan(
    system: TransferSystem,
    actions: list[tuple[str, float | None]],
    intervals: list[tuple[int, int]],
    scal: dict[str, ScalarShift],
) -> Plan:
    """:func:`~partfeeder.planning.intervals.build_plan` with ``intervals``,
    on scalars (``scal``: the responses' :class:`ScalarShift`)."""
    m = len(system.positions)
    mode0 = actions[0][0]
    possible = initial_states(system, mode0)
    steps = [PlanStep(mode0, None, None, math.inf, tuple(possible))]
    prev_mode = mode0
    first: dict[tuple[str, str], Transition] = {}
    for t in system.transitions:  # the first transition of each pair, as build_plan takes it
        first.setdefault((t.source, t.target), t)
    bisect_left, bisect_right, floor = bisect.bisect_left, bisect.bisect_right, math.floor
    for k in range(1, len(actions)):
        mode, alpha = actions[k]
        assert alpha is not None
        tr = first[prev_mode, mode]
        S = scal[mode]
        pos, sos, lower, upper, SC, N = S.pos, S.sos, S.lower, S.upper, S.C, S.N
        lifted = S.lifted
        i, L = intervals[k - 1]
        gl = lifted(i, alpha)
        # S.preimage(i, gl, gl + length) and S.preimage(i + L, ...): shared step ends
        ht = gl + intervals[k][1] + 1
        jl = bisect_left(sos, gl % m) + N * (gl // m)
        jh = bisect_left(sos, ht % m) + N * (ht // m) - 1
        pl = lower[jl % N] + SC * (jl // N)
        ph = upper[jh % N] + SC * (jh // N)
        xi = pos[i % m] + SC * (i // m)
        xr = pos[(i + L) % m] + SC * ((i + L) // m)
        lo = max(pl - xi, pl - xr, tr.lo)
        hi = min(ph - xi, ph - xr, tr.hi)
        if lo < hi and tr.angles is None:
            alpha = 0.5 * (lo + hi)
        margin = 0.5 * (hi - lo) if tr.angles is None else min(alpha - lo, hi - alpha)
        # {S.lifted(s, alpha) % m for s in possible}, inlined (the same operations)
        Sm, lower0 = S.m, lower[0]
        reached = set()
        for s in possible:
            phi = (pos[s % Sm] + SC * (s // Sm)) + alpha
            w = floor((phi - lower0) / SC)
            j = bisect_right(lower, phi - w * SC) - 1 + N * w
            reached.add((sos[j % N] + Sm * (j // N)) % m)
        new = sorted(reached)
        steps.append(PlanStep(mode, float(alpha), (float(lo), float(hi)), float(margin),
                              tuple(new)))
        possible = new
        prev_mode = mode
    return Plan(system, tuple(steps))
