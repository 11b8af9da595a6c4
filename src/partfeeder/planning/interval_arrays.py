"""The whole interval graph of a small system of shift responses, in arrays.

The layered robust programme (:class:`~partfeeder.planning.layered.RobustLayers`,
spec 3.2) needs the edges of nearly every interval node ``((i, L), mode)`` of
a fence system: one per admissible reorientation cell of the transition, the
best margin per target interval.  :class:`~partfeeder.planning.robust._ScalarEdges`
computes them node by node on Python scalars; :func:`interval_graph` computes
those of *all* ``m^2`` nodes of a transition at once, with numpy, by the same
IEEE operations on the same floats:

- a node's cuts are the transition's ends and both end states' breakpoints
  inside it (``_ScalarEdges.end_cuts``); sorted per row, with duplicates
  kept (they only add cells of width 0, which are never tried) and rows
  padded with the transition's upper end (more such cells);
- a cell wider than ``2 * tol.margin`` is tried at its midpoint
  ``0.5 * (a + b)``; the images of its end states are read off their own
  cells (``bisect_right`` as a count of the cuts at or below the midpoint);
- the preimage of the target range, ``max``/``min`` with the transition's
  ends, the margin ``0.5 * (hi - lo)``: exact IEEE operations, the same
  values as the scalar code;
- per target interval the first cell of the largest margin, the targets in
  the order they first appear (the scalar code's dict).

The edges of one node are those of the system's transitions out of its mode
in the system's order, as :func:`~partfeeder.planning.robust.layer_edges_fn`
lists them.  The tests compare both, edge for edge, on every node of random
parts.  Modular transitions (``tr.angles``) and bigger or other systems keep
the per-node path.

R.-P. Berretty, *Geometric design of part feeders*, PhD thesis, Utrecht
University, 2000, §3.2 (interval nodes and the intervals of their edges).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.planning.system import ScalarShift, ShiftResponse, TransferSystem
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["IntervalGraph", "interval_graph"]

#: the distance of a node that reaches no single state (within the bound asked)
FAR = 2**31


class IntervalGraph:
    """Every interval node's edges, in CSR arrays (:func:`interval_graph`).

    Node ``u = mode_index * m * m + i * m + L`` is ``((i, L), modes[mode_index])``
    for ``0 <= i, L < m``.  The edges out of ``u`` are ``ptr[u] .. ptr[u + 1]``:
    child node ``dst``, margin ``mg``, reorientation ``alpha``, whether the
    child's mode is ``u``'s (``same``) and the child's mode index ``target``.
    """

    def __init__(self, m: int, modes: tuple[str, ...], src: NDArray[np.int64],
                 dst: NDArray[np.int64], mg: NDArray[np.float64], alpha: NDArray[np.float64],
                 same: NDArray[np.int64], target: NDArray[np.int64]) -> None:
        self.m = m
        self.modes = modes
        self.n_nodes = len(modes) * m * m
        self.src, self.dst, self.mg, self.same = src, dst, mg, same
        self.alpha, self.target = alpha, target
        self._csr: dict[float | None, Any] = {}
        self.ptr: list[int] = np.searchsorted(src, np.arange(self.n_nodes + 1)).tolist()
        #: the edges as Python lists (child, margin, same), when first asked
        self._lists: tuple[list[int], list[float], list[int]] | None = None
        #: ``(child, margin, same, edge)`` per node, built when first asked
        self.lists: dict[int, list[tuple[int, float, int, int]]] = {}

    def node_id(self, node: tuple[tuple[int, int], str]) -> int:
        """The index of the interval node ``((i, L), mode)``."""
        (i, L), mode = node
        m = self.m
        return (self.modes.index(mode) * m + int(i) % m) * m + int(L)

    def node(self, u: int) -> tuple[tuple[int, int], str]:
        """The interval node ``((i, L), mode)`` of index ``u``."""
        m = self.m
        t, r = divmod(u, m * m)
        return (divmod(r, m), self.modes[t])

    def edges(self, u: int) -> list[tuple[int, float, int, int]]:
        """``(child, margin, same mode?, edge index)`` of the edges out of
        node ``u``, in the planner's order."""
        out = self.lists.get(u)
        if out is None:
            if self._lists is None:
                self._lists = (self.dst.tolist(), self.mg.tolist(), self.same.tolist())
            dst, mg, same = self._lists
            a, b = self.ptr[u], self.ptr[u + 1]
            out = self.lists[u] = list(zip(dst[a:b], mg[a:b], same[a:b], range(a, b),
                                           strict=True))
        return out

    def action(self, e: int) -> tuple[str, float]:
        """``(mode, reorientation)`` of edge ``e``."""
        return (self.modes[int(self.target[e])], float(self.alpha[e]))

    def csr(self, floor: float | None) -> tuple[NDArray[np.int64], NDArray[np.int64],
                                                NDArray[np.int64], NDArray[np.float64],
                                                NDArray[np.int64]]:
        """``(ptr, edge, dst, mg, same)`` of the edges whose margin is not
        below ``floor`` (all for ``None``), grouped by source node in order;
        ``edge`` the index of each among all edges."""
        key = floor
        hit = self._csr.get(key)
        if hit is None:
            if floor is None:
                edge = np.arange(len(self.src), dtype=np.int64)
            else:
                edge = np.flatnonzero(~(self.mg < floor))
            src = self.src[edge]
            ptr = np.searchsorted(src, np.arange(self.n_nodes + 1)).astype(np.int64)
            hit = self._csr[key] = (ptr, edge, self.dst[edge], self.mg[edge], self.same[edge])
        return hit

    def distances(self, floor: float | None, limit: int) -> NDArray[np.int64]:
        """Fewest actions from every node to a single state (a node ``(i,
        0)``), over the edges whose margin is not below ``floor`` (all of them
        for ``None``); :data:`FAR` beyond ``limit`` actions."""
        nn, m = self.n_nodes, self.m
        dist = np.full(nn, FAR, dtype=np.int64)
        goal = np.zeros(nn, dtype=bool)
        goal[::m] = True  # L == 0
        dist[goal] = 0
        src, dst = self.src, self.dst
        if floor is not None:
            keep = ~(self.mg < floor)
            src, dst = src[keep], dst[keep]
        front = goal
        for d in range(1, limit + 1):
            hit = src[front[dst]]
            new = hit[dist[hit] == FAR]
            if len(new) == 0:
                break
            dist[new] = d
            front = np.zeros(nn, dtype=bool)
            front[new] = True
        return dist


class _Crossing(Exception):
    """The images of an interval's end states cross (a response that is not
    monotonic): no interval node to number."""


def _end_cuts(R: ScalarShift, los: NDArray[np.float64], his: NDArray[np.float64], C: float,
               two: float, m: int) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """:meth:`~partfeeder.planning.robust._ScalarEdges.end_cuts` of the lifted
    states ``0 .. 2m - 2`` of transitions ``(los[t], his[t])`` into one
    response ``R``, at once: each state's breakpoints inside the transition,
    sorted, as rows ``cut[t, s]`` padded with the transition's upper end
    (equal cuts kept: they only add cells of width 0), and the state's image
    on each cell (``img[t, s, c]`` is the image on the cell after ``c``
    cuts; a cell too narrow to be tried gets 0, never read).  The same
    floats: the breakpoints ``(lower - x) % C_R % C`` of state ``s mod m``,
    lifted by ``C k`` over a range of ``k`` that holds every lift inside the
    transitions (the others are rejected, as there), and ``R.lifted`` at the
    cells' midpoints by its operations."""
    nt = len(los)
    lo = los[:, None, None]
    hi = his[:, None, None]
    pos = np.asarray(R.pos, dtype=np.float64)
    lower = np.asarray(R.lower, dtype=np.float64)
    RC, N = R.C, R.N
    x = pos + RC * 0  # R.x(s) of s < m
    bps = (lower[None, :] - x[:, None]) % RC % C
    k0 = math.floor((float(los.min()) - float(bps.max())) / C) - 1
    k1 = math.ceil((float(his.max()) - float(bps.min())) / C) + 1
    lifts = (bps[:, :, None] + C * np.arange(k0, k1 + 1)[None, None, :]).reshape(1, m, -1)
    inside = (lo < lifts) & (lifts < hi)
    lifts = np.where(inside, lifts, hi)
    lifts.sort(axis=2)
    width = int(inside.sum(axis=2).max())
    cut = np.concatenate([lifts[:, :, :width], lifts[:, :m - 1, :width]], axis=1)  # s mod m
    rows = 2 * m - 1
    ends = np.concatenate([np.broadcast_to(lo, (nt, rows, 1)), cut,
                           np.broadcast_to(hi, (nt, rows, 1))], axis=2)
    a, b = ends[:, :, :-1], ends[:, :, 1:]
    wide = b - a > two
    mid = 0.5 * (a + b)
    # R.lifted(s, mid): phi = x_s + mid, w = floor((phi - lower[0]) / C_R),
    # j = bisect_right(lower, phi - w C_R) - 1 + N w
    sl = np.arange(rows)
    xs = pos[sl % m] + RC * (sl // m)
    phi = xs[None, :, None] + mid
    w = np.floor((phi - lower[0]) / RC)
    j = np.searchsorted(lower, phi - w * RC, side="right") - 1 + N * w.astype(np.int64)
    sos = np.asarray(R.sos, dtype=np.int64)
    img = np.where(wide, sos[j % N] + m * (j // N), 0)
    return cut, img


def _transition_edges(R: ScalarShift, los: NDArray[np.float64], his: NDArray[np.float64],
                      C: float, tol: Tolerance, m: int,
                      ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64],
                                 NDArray[np.float64], NDArray[np.float64]]:
    """``(transition t, source i*m+L, target g*m+ln, margin, alpha)`` of
    every node's edges of the continuous transitions ``(los[t], his[t])``
    into ``R``, grouped by transition and source node, in the planner's
    order (:meth:`~partfeeder.planning.robust._ScalarEdges.__call__` of every
    node at once)."""
    two, eps = 2 * tol.margin, float(tol.margin)
    cut, img = _end_cuts(R, los, his, C, two, m)
    nt = len(los)
    ii = np.repeat(np.arange(m), m)
    jj = ii + np.tile(np.arange(m), m)
    n = m * m
    width = cut.shape[2]
    rows = np.concatenate([np.broadcast_to(los[:, None, None], (nt, n, 1)),
                           np.broadcast_to(his[:, None, None], (nt, n, 1)),
                           cut[:, ii], cut[:, jj]], axis=2)
    order = np.argsort(rows, axis=2, kind="stable")
    rows = np.take_along_axis(rows, order, axis=2)
    a, b = rows[:, :, :-1], rows[:, :, 1:]
    ok = b - a > two
    tt, node, cell = np.nonzero(ok)
    alpha = 0.5 * (a[ok] + b[ok])
    si, sj = ii[node], jj[node]
    # each end state's cuts at or below a cell's left end (so below its
    # midpoint: bisect_right there), counted along the sorted row
    below_i = np.cumsum((order >= 2) & (order < 2 + width), axis=2)
    below_j = np.cumsum(order >= 2 + width, axis=2)
    gl = img[tt, si, below_i[tt, node, cell]]
    gr = img[tt, sj, below_j[tt, node, cell]]
    ln = np.minimum(gr - gl, m - 1)
    if len(ln) and int(ln.min()) < 0:
        raise _Crossing  # not monotonic: the per-node path
    ht = gl + ln
    # R.step of both ends of the target range, the steps' lifted ends
    sos = np.asarray(R.sos, dtype=np.int64)
    lower = np.asarray(R.lower, dtype=np.float64)
    upper = np.asarray(R.upper, dtype=np.float64)
    N, RC, M = R.N, R.C, R.m
    jl = np.searchsorted(sos, gl % M, side="left") + N * (gl // M)
    jh = np.searchsorted(sos, (ht + 1) % M, side="left") + N * ((ht + 1) // M) - 1
    p0 = lower[jl % N] + RC * (jl // N)
    p1 = upper[jh % N] + RC * (jh // N)
    pos = np.asarray(R.pos, dtype=np.float64)
    xi = pos[si % M] + RC * (si // M)
    xj = pos[sj % M] + RC * (sj // M)
    lo = np.maximum(np.maximum(p0 - xi, p0 - xj), los[tt])
    hi = np.minimum(np.minimum(p1 - xi, p1 - xj), his[tt])
    mg = 0.5 * (hi - lo)
    keep = (lo < alpha) & (alpha < hi) & (mg > eps)
    if not bool(keep.any()):
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty, np.zeros(0), np.zeros(0)
    tt, node, alpha, mg = tt[keep], node[keep], alpha[keep], mg[keep]
    gl, ln = gl[keep], ln[keep]
    child = (gl % m) * m + ln
    tn = tt * n + node
    # the margin is a function of (transition, node, gl, ln); for a monotonic
    # response the cells of one (node, gl, ln) are consecutive (gl, then ln
    # within one gl, never decrease along a node's cells): their first cell
    # is the one the scalar code keeps.  Only when gl wraps by m inside one
    # node do two runs share a target interval (gl mod m)
    same = tn[1:] == tn[:-1]
    dgl = gl[1:] - gl[:-1]
    dln = ln[1:] - ln[:-1]
    if bool(np.all(~same | (dgl > 0) | ((dgl == 0) & (dln >= 0)))):
        run = np.flatnonzero(np.r_[True, ~same | (dgl != 0) | (dln != 0)])
        tt, node, tn, child, mg, alpha, gl = (v[run] for v in (tt, node, tn, child, mg, alpha,
                                                                 gl))
        f_idx = np.flatnonzero(np.r_[True, tn[1:] != tn[:-1]])
        l_idx = np.r_[f_idx[1:] - 1, len(tn) - 1]
        if bool(np.all(gl[l_idx] - gl[f_idx] < m)):
            return tt, node, child, mg, alpha
    # the general case: per (transition, node, child) the largest margin,
    # first among equal ones (a stable sort by decreasing margin inside each
    # group); the groups in the order of their first cell
    group = tn * n + child
    order = np.lexsort((-mg, group))
    g_sorted = group[order]
    starts = np.flatnonzero(np.r_[True, g_sorted[1:] != g_sorted[:-1]])
    best = order[starts]
    first = np.minimum.reduceat(order, starts)
    best = best[np.argsort(first, kind="stable")]
    return tt[best], node[best], child[best], mg[best], alpha[best]


def interval_graph(system: TransferSystem, tol: Tolerance = DEFAULT_TOLERANCE,
                   cache: dict[Any, Any] | None = None) -> IntervalGraph | None:
    """Every interval node's edges of a system of shift responses (spec 3.2).

    Parameters
    ----------
    system : TransferSystem
        Every response a :class:`~partfeeder.planning.ShiftResponse`, no
        modular transition.
    tol : Tolerance
        A cell narrower than ``2 * tol.margin`` is not tried, an edge keeps
        a margin above ``tol.margin``.
    cache : dict, optional
        Where the graph is kept (the system's edge cache).

    Returns
    -------
    IntervalGraph or None
        ``None`` for any other system (the per-node path).  The transitions
        into one response are computed together.

    Examples
    --------
    >>> from partfeeder.feeders.jaw import jaw_system
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.planning.robust import layer_edges_fn
    >>> sysm = jaw_system(Part.from_vertices([[0, 0], [60, 0], [60, 12], [24, 12],
    ...                                       [24, 40], [8, 40], [0, 28]]))
    >>> g = interval_graph(sysm)
    >>> g.n_nodes, len(g.src)
    (25, 208)
    >>> u = g.node_id(((0, 4), "push"))
    >>> [(g.node(c), round(mg, 3)) for c, mg, _same, _e in g.edges(u)][:2]
    [(((2, 4), 'push'), 0.187), (((3, 4), 'push'), 0.294)]
    >>> ([(g.node(c), mg, same, *g.action(e)) for c, mg, same, e in g.edges(u)]
    ...  == layer_edges_fn(sysm, DEFAULT_TOLERANCE)(((0, 4), "push")))
    True
    """
    if cache is not None and "interval-graph" in cache:
        return cache["interval-graph"]  # type: ignore[no-any-return]
    m = system.m
    graph: IntervalGraph | None = None
    trs = system.transitions
    if (m > 0 and trs and all(type(R) is ShiftResponse for R in system.responses.values())
            and all(tr.angles is None for tr in trs)):
        modes = tuple(system.modes)
        C = float(system.circumference)
        n = m * m
        by_response: dict[int, list[int]] = {}
        for k, tr in enumerate(trs):
            by_response.setdefault(id(system.responses[tr.target]), []).append(k)
        parts: list[Any] = [None] * len(trs)
        for ks in by_response.values():
            R = ScalarShift.of(system.responses[trs[ks[0]].target])  # type: ignore[arg-type]
            los = np.array([float(trs[k].lo) for k in ks])
            his = np.array([float(trs[k].hi) for k in ks])
            try:
                tt, node, child, mg, alpha = _transition_edges(R, los, his, C, tol, m)
            except _Crossing:
                break
            for t, k in enumerate(ks):
                sel = tt == t
                src = modes.index(trs[k].source)
                tgt = modes.index(trs[k].target)
                cnt = int(sel.sum())
                parts[k] = (node[sel] + src * n, child[sel] + tgt * n, mg[sel], alpha[sel],
                            np.full(cnt, int(src == tgt), dtype=np.int64),
                            np.full(cnt, tgt, dtype=np.int64))
        else:
            cat = [np.concatenate([p[c] for p in parts]) for c in range(6)]
            order = np.argsort(cat[0], kind="stable")  # per node, transitions in order
            src_, dst, mg_, alpha_, same, target = (c[order] for c in cat)
            graph = IntervalGraph(m, modes, src_, dst, mg_, alpha_, same, target)
    if cache is not None:
        cache["interval-graph"] = graph
    return graph
