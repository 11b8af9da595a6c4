"""The output-sensitive shortest-plan algorithm (spec 3.3, Theorem 3.8).

Like :func:`~partfeeder.planning.shortest_plan` (the naive O(k m^2) variant of
spec 3.3.1) it keeps, after k actions, the shortest interval of possible
states for every start state and every mode of the last action.  A level is
computed in O(m log m) instead of O(m^2) (spec 3.3.2, Lemma 3.7): for a target
start ``i`` of mode ``t'`` with preimage step ``(p_lo, p_hi)`` and a transition
with admissible reorientations ``(lo, hi)``, the source intervals split into

* those whose left end can be *aligned* with ``p_lo`` (left end position in
  ``(p_lo - hi, p_lo - lo]``): the best one has the smallest angular span;
* those that can only be moved into the step with a *penalty*, by the smallest
  reorientation ``lo`` (left end in ``(p_lo - lo, p_hi - lo)``): the best one
  has the leftmost right end.

Both are range minima over source start positions on the doubled circle (so a
cyclic range is one contiguous range, as the spec's two copies of the push
function).  Instead of a range tree we use sparse tables (numpy, O(m log m)
build, O(1) per query), rebuilt every level: one pair of tables per level and
source mode (:class:`PairMin`: the spans and the right ends together), shared
by the transitions out of that mode, while the query ranges, which depend only
on the transition and the target steps, are computed once per plan.  A level
is a fixed number of array operations (about 30 plus 5 per table level), so
the per-level cost is one vectorised pass.  When a transition is at least as
wide as the (quotient) circle every source can be aligned.  Modular
transitions (spec 3.7.2, Theorem 3.15) try every angle: O(a m) per level.
Systems of at most :data:`SCALAR_MAX_STATES` states of
:class:`~partfeeder.planning.ShiftResponse` responses run the same algorithm
on Python scalars (:mod:`partfeeder.planning.small`: the same plans to the
bit, several times faster there, where numpy's cost per call was the time).
The level loop, its stop criterion (a level that improves no interval: no plan,
spec 3.6.2) and the backtracking are :func:`~partfeeder.planning.intervals.level_search`,
shared with the O(k m^2) variant.

The algorithm needs the shift structure ``G(s, alpha) = H(x_s + alpha)`` for
a monotonic step map ``H`` on the states' circle with winding 1 (one turn of
the reorientation is one period of the states):
:func:`~partfeeder.planning.system.step_table` gives its steps and lifted
targets (a :class:`~partfeeder.planning.ShiftResponse`, whose values lie in
their own steps, or the gripper's push-grasp response, whose values need
not).  Only the steps' boundaries and targets enter the range minima, so the
values need not lie in their steps.  The pulling finger on a symmetric part
(winding ``q``) goes to :func:`~partfeeder.planning.shortest_plan`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from partfeeder.planning import small
from partfeeder.planning.intervals import _INF, level_search, window_width
from partfeeder.planning.plan import Plan
from partfeeder.planning.system import (
    TransferSystem,
    Transition,
    step_table,
)
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["output_sensitive_plan", "SparseMin", "PairMin", "SCALAR_MAX_STATES"]

#: up to this many states a system of :class:`~partfeeder.planning.ShiftResponse`
#: responses is planned on Python scalars from start to end
#: (:func:`partfeeder.planning.small.small_plan`: the same level set-up,
#: candidates, ties, arithmetic and plan construction as the array version,
#: which numpy's cost per call makes slower on a few elements); ``0`` turns it off
SCALAR_MAX_STATES = 48


class SparseMin:
    """Range-minimum queries with arg-min on a fixed array (sparse table).

    Examples
    --------
    >>> t = SparseMin(np.array([5.0, 2.0, 7.0, 1.0, 3.0]))
    >>> t.argmin(np.array([0, 0, 4]), np.array([3, 5, 5])).tolist()
    [1, 3, 4]
    """

    def __init__(self, values: np.ndarray) -> None:
        v = np.asarray(values, dtype=np.float64)
        self.values = v
        n = len(v)
        idx = np.arange(n, dtype=np.int64)
        self.table = [idx]
        k = 1
        while (1 << k) <= n:
            prev = self.table[-1]
            half = 1 << (k - 1)
            a = prev[: n - (1 << k) + 1]
            b = prev[half : half + n - (1 << k) + 1]
            self.table.append(np.where(v[b] < v[a], b, a))
            k += 1

    def argmin(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Index of a minimum of ``values[lo:hi]`` per query (``hi > lo``)."""
        lo = np.asarray(lo, dtype=np.int64)
        hi = np.asarray(hi, dtype=np.int64)
        length = np.maximum(hi - lo, 1)
        k = np.floor(np.log2(length)).astype(np.int64)
        out = np.empty(len(lo), dtype=np.int64)
        for kk in np.unique(k):
            sel = k == kk
            tab = self.table[int(kk)]
            a = tab[lo[sel]]
            b = tab[hi[sel] - (1 << int(kk))]
            out[sel] = np.where(self.values[b] < self.values[a], b, a)
        return out


class PairMin:
    """Range minima with arg-min on the rows of a ``(2, n)`` array at once
    (sparse tables of values and of indices, padded into one ``(levels, 2,
    n)`` array each: O(n log n) numpy work in O(log n) array operations, and
    one fancy index per batch of queries); queries name their row.

    Examples
    --------
    >>> t = PairMin(np.array([[5.0, 2.0, 7.0, 1.0], [0.0, 9.0, 8.0, 3.0]]))
    >>> t.argmin(np.array([0, 1, 0]), np.array([0, 2, 1]), np.array([3, 4, 3])).tolist()
    [1, 3, 1]
    """

    def __init__(self, values: np.ndarray) -> None:
        v = np.asarray(values, dtype=np.float64)
        n = v.shape[1]
        K = max(1, n.bit_length())
        # level k holds min(values[i : i + 2^k]); the padding (inf) past n
        # lets every level be one whole-row operation
        vals = np.full((K, 2, 2 * n), np.inf)
        idx = np.zeros((K, 2, 2 * n), dtype=np.int64)
        vals[0, :, :n] = v
        idx[0, :, :n] = np.arange(n, dtype=np.int64)
        take_b = np.empty((2, n), dtype=bool)
        for k in range(1, K):
            half = 1 << (k - 1)
            a, b = vals[k - 1, :, :n], vals[k - 1, :, half : half + n]
            np.less(b, a, out=take_b)
            np.minimum(a, b, out=vals[k, :, :n])
            out = idx[k, :, :n]
            out[...] = idx[k - 1, :, :n]
            np.copyto(out, idx[k - 1, :, half : half + n], where=take_b)
        self.vals, self.idx = vals, idx

    @staticmethod
    def levels(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """The table level of each query ``[lo, hi)`` (computed once for fixed ranges)."""
        length = np.maximum(np.asarray(hi) - np.asarray(lo), 1)
        return np.floor(np.log2(length)).astype(np.int64)

    def argmin(self, row: np.ndarray, lo: np.ndarray, hi: np.ndarray,
               level: np.ndarray | None = None) -> np.ndarray:
        """Index of a minimum of ``values[row, lo:hi]`` per query (``hi > lo``)."""
        k = self.levels(lo, hi) if level is None else level
        b = hi - (np.int64(1) << k)
        va, vb = self.vals[k, row, lo], self.vals[k, row, b]
        return np.where(vb < va, self.idx[k, row, b], self.idx[k, row, lo])


class _ContinuousLevel:
    """One level along one continuous transition (module docstring), with
    every quantity that does not change between levels computed once: the
    target steps, their query ranges of source start positions (aligned and
    penalised), the table levels of those ranges."""

    def __init__(self, system: TransferSystem, tr: Transition, tol: Tolerance) -> None:
        m = system.m
        C = system.circumference
        eps = tol.margin
        self.system, self.tr, self.m, self.C, self.eps = system, tr, m, C, eps
        self.R = system.responses[tr.target]
        table = step_table(self.R)
        assert table is not None
        X = np.asarray(system.positions, dtype=np.float64)
        self.X = X
        X2 = np.concatenate([X, X + C])
        p_lo = np.asarray(table[0], dtype=np.float64)
        p_hi = np.asarray(table[1], dtype=np.float64)
        tgt = np.mod(np.asarray(table[2], dtype=np.int64), m)
        wide = (p_hi - p_lo) > 2 * eps
        self.tgt, self.p_lo = tgt[wide], p_lo[wide]
        p_hi = p_hi[wide]
        p_lo = self.p_lo
        rows = np.arange(len(self.tgt))
        w = tr.hi - tr.lo
        self.all_aligned = w - 2 * eps >= C
        # (row of the target, table row 0/1, range lo, range hi) per query
        q_rows, q_tab, q_lo, q_hi = [], [], [], []
        if not self.all_aligned and len(rows):
            # (a) sources that align their left end with p_lo
            b = X[0] + np.mod(p_lo - tr.lo - X[0], C)
            a = b - (w - 2 * eps)
            shift = a < X[0]
            a = np.where(shift, a + C, a)
            b = np.where(shift, b + C, b)
            lo_i = np.searchsorted(X2, a, side="right")
            hi_i = np.searchsorted(X2, b, side="right")
            ok = hi_i > lo_i
            q_rows.append(rows[ok])
            q_tab.append(np.zeros(int(ok.sum()), dtype=np.int64))
            q_lo.append(lo_i[ok])
            q_hi.append(hi_i[ok])
            # (b) sources that enter the step only by the smallest reorientation
            a2 = X[0] + np.mod(p_lo - tr.lo - X[0], C)
            b2 = a2 + (p_hi - p_lo - 2 * eps)
            lo_i = np.searchsorted(X2, a2, side="right")
            hi_i = np.searchsorted(X2, b2, side="left")
            ok = hi_i > lo_i
            q_rows.append(rows[ok])
            q_tab.append(np.ones(int(ok.sum()), dtype=np.int64))
            q_lo.append(lo_i[ok])
            q_hi.append(hi_i[ok])
            self.q_rows = np.concatenate(q_rows)
            self.q_tab = np.concatenate(q_tab)
            self.q_lo = np.concatenate(q_lo)
            self.q_hi = np.concatenate(q_hi)
            self.q_level = PairMin.levels(self.q_lo, self.q_hi)
            self.aligned = self.q_tab == 0
        else:
            self.q_rows = rows
            self.aligned = np.ones(len(rows), dtype=bool)

    def __call__(
        self, Lsrc: np.ndarray, tables: Callable[[], tuple[np.ndarray, PairMin]]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        m, C, eps, tr, X = self.m, self.C, self.eps, self.tr, self.X
        best_len = np.full(m, _INF, dtype=np.int64)
        best_alpha = np.zeros(m)
        best_src = np.full(m, -1, dtype=np.int64)
        if len(self.q_rows) == 0:
            return best_len, best_alpha, best_src
        D, pm = tables()
        if self.all_aligned:
            j = np.full(len(self.q_rows), int(np.argmin(D)), dtype=np.int64)
        else:
            j = np.mod(pm.argmin(self.q_tab, self.q_lo, self.q_hi, self.q_level), m)
        r = self.q_rows
        # aligned: the first lift of p_lo - x_j at or above lo; else the smallest
        alpha = np.where(self.aligned, tr.lo + np.mod(self.p_lo[r] - X[j] - tr.lo, C) + eps,
                         tr.lo + eps)
        good = np.isfinite(D[j]) & (alpha > tr.lo) & (alpha < tr.hi)
        r, j, alpha = r[good], j[good], alpha[good]
        if len(r) == 0:
            return best_len, best_alpha, best_src
        n = len(j)
        both = self.R.lifted(np.concatenate([j, j + Lsrc[j]]), np.concatenate([alpha, alpha]))
        gl, gr = both[:n], both[n:]
        ln = np.minimum(gr - gl, m - 1)
        i = self.tgt[r]
        valid = np.mod(gl, m) == i
        # the margin guarantee: the whole window of reorientations that map
        # the source into the new interval (not only its left end's) must be
        # wider than 2 * eps, as build_plan will measure it
        valid &= window_width(self.R, tr, j, Lsrc[j], gl, gl + ln) > 2 * eps
        i, ln, alpha, j = i[valid], ln[valid], alpha[valid], j[valid]
        # per target: the shortest, ties to the first candidate (aligned first)
        key = ln * (n + 1) + np.flatnonzero(valid)
        best_key = np.full(m, np.iinfo(np.int64).max, dtype=np.int64)
        np.minimum.at(best_key, i, key)
        hit = np.flatnonzero(best_key < np.iinfo(np.int64).max)
        c = np.searchsorted(np.flatnonzero(valid), best_key[hit] % (n + 1))
        best_len[hit] = ln[c]
        best_alpha[hit] = alpha[c]
        best_src[hit] = j[c]
        return best_len, best_alpha, best_src


def _level_modular(
    system: TransferSystem, tr: Transition, Lsrc: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Best (length, alpha, source start) per target start for a modular
    transition: every reached source under every angle (spec 3.7.2)."""
    m = system.m
    R = system.responses[tr.target]
    best_len = np.full(m, _INF, dtype=np.int64)
    best_alpha = np.zeros(m)
    best_src = np.full(m, -1, dtype=np.int64)
    S = np.flatnonzero(Lsrc < _INF).astype(np.int64)
    if len(S) == 0 or not tr.angles:
        return best_len, best_alpha, best_src
    A = np.asarray(tr.angles, dtype=np.float64)
    Sg = np.repeat(S, len(A))
    Ag = np.tile(A, len(S))
    gl = R.lifted(Sg, Ag)
    ln = np.minimum(R.lifted(Sg + Lsrc[Sg], Ag) - gl, m - 1)
    col = np.mod(gl, m)
    order = np.lexsort((ln, col))
    col, ln, Ag, Sg = col[order], ln[order], Ag[order], Sg[order]
    first = np.ones(len(col), dtype=bool)
    first[1:] = col[1:] != col[:-1]
    best_len[col[first]] = ln[first]
    best_alpha[col[first]] = Ag[first]
    best_src[col[first]] = Sg[first]
    return best_len, best_alpha, best_src


def output_sensitive_plan(
    system: TransferSystem, tol: Tolerance = DEFAULT_TOLERANCE, max_levels: int | None = None
) -> Plan:
    """A shortest plan in O(k m log m) time (spec 3.3, Theorem 3.8).

    Parameters
    ----------
    system : TransferSystem
        Monotonic, every response a step map of winding 1
        (:func:`~partfeeder.planning.system.step_table`: a
        :class:`~partfeeder.planning.ShiftResponse`, the push-grasp response).
    tol : Tolerance
        Every chosen reorientation keeps ``tol.margin`` from its interval's ends.
    max_levels : int, optional
        Give up after this many actions (default ``2 m^2 |modes| + 2``).

    Raises
    ------
    NoDesignExists
        If a level improves no interval (no plan exists), or ``max_levels``.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.feeders.jaw import jaw_system
    >>> sq = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> output_sensitive_plan(jaw_system(sq)).length
    2
    """
    if not system.is_monotone:
        raise ValueError("output_sensitive_plan needs a monotonic transfer system")
    if small.applies(system, SCALAR_MAX_STATES):
        # every response a ShiftResponse: step maps of winding 1
        return small.small_plan(system, tol, max_levels)
    for t, R in system.responses.items():
        if step_table(R) is None:
            raise ValueError(f"output_sensitive_plan needs shift responses (step maps of "
                             f"winding 1); mode {t!r} has {type(R).__name__}")

    m = system.m
    C = system.circumference
    X = np.asarray(system.positions, dtype=np.float64)
    X2 = np.concatenate([X, X + C])
    jj = np.arange(m, dtype=np.int64)
    levels = {id(tr): _ContinuousLevel(system, tr, tol)
              for tr in system.transitions if tr.angles is None}
    cache: dict[int, tuple[np.ndarray, tuple[np.ndarray, PairMin]]] = {}

    def tables_of(cur: np.ndarray) -> Callable[[], tuple[np.ndarray, PairMin]]:
        """The spans ``D`` of the source intervals and the range-minimum
        tables of ``D`` and of the right ends ``x + D`` on the doubled circle,
        built once per level and source mode (shared by its transitions)."""
        def get() -> tuple[np.ndarray, PairMin]:
            hit = cache.get(id(cur))
            if hit is not None and hit[0] is cur:
                return hit[1]
            reached = cur < _INF
            right = np.where(reached, jj + cur, jj)
            span = X[np.mod(right, m)] + C * np.floor_divide(right, m) - X
            D = np.where(reached, span, np.inf)
            D2 = np.concatenate([D, D])
            out = (D, PairMin(np.stack([D2, X2 + D2])))
            if len(cache) >= len(system.modes):  # a new level: forget the last one
                cache.clear()
            cache[id(cur)] = (cur, out)
            return out
        return get

    def step(tr: Transition, cur: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if tr.angles is None:
            if not np.any(cur < _INF):
                return (np.full(m, _INF, dtype=np.int64), np.zeros(m),
                        np.full(m, -1, dtype=np.int64))
            return levels[id(tr)](cur, tables_of(cur))
        return _level_modular(system, tr, cur)

    return level_search(system, step, tol, max_levels)
