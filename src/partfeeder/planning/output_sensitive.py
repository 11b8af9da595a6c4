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
build, O(1) per query), rebuilt every level.  When a transition is at least as
wide as the (quotient) circle every source can be aligned.  Modular
transitions (spec 3.7.2, Theorem 3.15) try every angle: O(a m) per level.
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

import numpy as np

from partfeeder.planning.intervals import _INF, level_search
from partfeeder.planning.plan import Plan
from partfeeder.planning.system import TransferSystem, Transition, step_table
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["output_sensitive_plan", "SparseMin"]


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


def _level_continuous(
    system: TransferSystem, tr: Transition, Lsrc: np.ndarray, tol: Tolerance
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Best (length, alpha, source start) per target start for one continuous
    transition, by range minima (module docstring)."""
    m = system.m
    C = system.circumference
    eps = tol.margin
    R = system.responses[tr.target]
    table = step_table(R)
    assert table is not None
    X = np.asarray(system.positions, dtype=np.float64)
    X2 = np.concatenate([X, X + C])
    reached = Lsrc < _INF
    jj = np.arange(m, dtype=np.int64)
    right = np.where(reached, jj + np.where(reached, Lsrc, 0), jj)
    span = X[np.mod(right, m)] + C * np.floor_divide(right, m) - X
    D = np.where(reached, span, np.inf)
    D2 = np.concatenate([D, D])
    best_len = np.full(m, _INF, dtype=np.int64)
    best_alpha = np.zeros(m)
    best_src = np.full(m, -1, dtype=np.int64)
    p_lo = np.asarray(table[0], dtype=np.float64)
    p_hi = np.asarray(table[1], dtype=np.float64)
    tgt = np.mod(np.asarray(table[2], dtype=np.int64), m)
    wide = (p_hi - p_lo) > 2 * eps
    tgt, p_lo, p_hi = tgt[wide], p_lo[wide], p_hi[wide]
    if len(tgt) == 0 or not np.any(reached):
        return best_len, best_alpha, best_src
    w = tr.hi - tr.lo
    cands: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []  # (target rows, src, alpha)
    rows = np.arange(len(tgt))
    # (a) sources that align their left end with p_lo
    if w - 2 * eps >= C:
        j_a = np.full(len(tgt), int(np.argmin(D)), dtype=np.int64)
        cands.append((rows, j_a, None))  # type: ignore[arg-type]
    else:
        b = X[0] + np.mod(p_lo - tr.lo - X[0], C)
        a = b - (w - 2 * eps)
        shift = a < X[0]
        a = np.where(shift, a + C, a)
        b = np.where(shift, b + C, b)
        lo_i = np.searchsorted(X2, a, side="right")
        hi_i = np.searchsorted(X2, b, side="right")
        ok = hi_i > lo_i
        if np.any(ok):
            t_a = SparseMin(D2)
            j = np.mod(t_a.argmin(lo_i[ok], hi_i[ok]), m)
            cands.append((rows[ok], j, None))  # type: ignore[arg-type]
        # (b) sources that enter the step only by the smallest reorientation
        a2 = X[0] + np.mod(p_lo - tr.lo - X[0], C)
        b2 = a2 + (p_hi - p_lo - 2 * eps)
        lo_i = np.searchsorted(X2, a2, side="right")
        hi_i = np.searchsorted(X2, b2, side="left")
        ok = hi_i > lo_i
        if np.any(ok):
            t_b = SparseMin(X2 + D2)
            j = np.mod(t_b.argmin(lo_i[ok], hi_i[ok]), m)
            cands.append((rows[ok], j, np.full(int(ok.sum()), tr.lo + eps)))
    for r, j, alpha in cands:
        if alpha is None:  # aligned: the first lift of p_lo - x_j at or above lo
            alpha = tr.lo + np.mod(p_lo[r] - X[j] - tr.lo, C) + eps
        good = np.isfinite(D[j]) & (alpha > tr.lo) & (alpha < tr.hi)
        if not np.any(good):
            continue
        r, j, alpha = r[good], j[good], alpha[good]
        gl = R.lifted(j, alpha)
        gr = R.lifted(j + Lsrc[j], alpha)
        ln = np.minimum(gr - gl, m - 1)
        i = tgt[r]
        valid = np.mod(gl, m) == i
        i, ln, alpha, j = i[valid], ln[valid], alpha[valid], j[valid]
        better = ln < best_len[i]
        best_len[i[better]] = ln[better]
        best_alpha[i[better]] = alpha[better]
        best_src[i[better]] = j[better]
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
    for t, R in system.responses.items():
        if step_table(R) is None:
            raise ValueError(f"output_sensitive_plan needs shift responses (step maps of "
                             f"winding 1); mode {t!r} has {type(R).__name__}")

    def step(tr: Transition, cur: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if tr.angles is None:
            return _level_continuous(system, tr, cur, tol)
        return _level_modular(system, tr, cur)

    return level_search(system, step, tol, max_levels)
