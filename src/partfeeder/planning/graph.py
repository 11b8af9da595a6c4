"""Graph algorithms over intervals of states (spec 3.2, 3.7.2, 3.8).

Nodes are ``(mode, start, length)``: the possible states form the cyclic
interval of ``length + 1`` states from ``start``, and the last action had
``mode``.  A source connects to every cut of the initial sets and a node of
length 0 is the sink (the part is oriented up to the system's symmetry).

* :func:`graph_plan` — breadth-first search on the **reduced** graph of spec
  Lemma 3.3/3.4: from every node, per target mode and target start, only the
  edge to the shortest reachable interval.  O(m^2) nodes and O(m^3) edges; the
  edges of a node are generated when BFS reaches it (each node once), so the
  whole search is O(m^3) vectorised work and stops at the first oriented node.
  Modular transitions (``Transition.angles``) give one edge per angle: the
  O(a m^2) algorithm of spec 3.7.2.
* :func:`reduced_graph` — the same reduced graph built explicitly as a
  :class:`networkx.DiGraph` (for inspection and small systems).
* :func:`cheapest_plan` — Dijkstra for quality costs (spec 3.8).  Costs may
  depend on the reorientation, so Lemma 3.3 no longer applies and the graph is
  *not* reduced: every distinct image is an edge.  A node's out-edges are one
  per cell of reorientations on which the images of both end points are
  constant (O(m) cells per transition, since the two end points have O(m)
  breakpoints).  Edges to strict supersets of an image, which the spec's
  unreduced graph also contains, are dominated (everything reachable from a
  superset is reachable from the image with the same reorientation and cost)
  and left out; so the graph has O(m^3) edges rather than O(m^4), and a
  200-vertex hull stays practical.  An optional limit on consecutive actions of
  one mode (a long cascade of fences on one belt side) adds a counter to the
  node.

All three work for any monotonic :class:`~partfeeder.planning.TransferSystem`
(not only fences) and return a :class:`~partfeeder.planning.Plan` built by
:func:`~partfeeder.planning.build_plan`.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from partfeeder.errors import InvalidInput, NoDesignExists
from partfeeder.planning.intervals import _INF, build_plan, reduced_edges
from partfeeder.planning.plan import Plan
from partfeeder.planning.system import TransferSystem, Transition
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

if TYPE_CHECKING:  # pragma: no cover
    import networkx as nx

__all__ = ["graph_plan", "reduced_graph", "cheapest_plan", "EdgeCost", "SOURCE", "SINK"]

#: cost of actions: ``cost(source_mode, target_mode, lo, hi)`` where ``lo``,
#: ``hi`` are arrays of cells of reorientations, one per edge (``lo == hi`` for
#: a modular angle); returns an array (or scalar) of costs >= 0
EdgeCost = Callable[[str, str, np.ndarray, np.ndarray], "np.ndarray | float"]

SOURCE = "source"
SINK = "sink"

_CHUNK = 1 << 21  # entries of an (sources x m) edge block per numpy call
_MAX_NODES = 40_000_000  # node ids (with run counters) Dijkstra indexes in arrays


def _check(system: TransferSystem) -> None:
    if not system.is_monotone:
        raise ValueError("graph planners need a monotonic transfer system; use exhaustive_plan")


def _initial_nodes(system: TransferSystem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    ts, ss, ls = [], [], []
    for k, t in enumerate(system.modes):
        st, ln = system.initial_cuts(t)
        ts.append(np.full(len(st), k, dtype=np.int64))
        ss.append(st)
        ls.append(ln)
    return np.concatenate(ts), np.concatenate(ss), np.concatenate(ls)


def _plan_from_tree(
    system: TransferSystem, parent: np.ndarray, palpha: np.ndarray, goal: int, width: int,
    tol: Tolerance, recenter: bool = True,
) -> Plan:
    """Backtrack node ``goal`` of a search tree (``parent[id]``, -1 at a root;
    ``palpha[id]`` the reorientation of the edge into ``id``) into a
    :class:`Plan` by :func:`build_plan`.  Node ids are
    ``((mode * m + start) * m + length) * width + run`` (``width`` 1 without
    run counters); with ``recenter`` the intervals are passed on, so every
    reorientation is re-centred in the whole admissible interval."""
    m = system.m
    actions: list[tuple[str, float | None]] = []
    intervals: list[tuple[int, int]] = []
    nid = goal
    while nid >= 0:
        node = nid // width
        p = int(parent[nid])
        actions.append((system.modes[node // (m * m)], None if p < 0 else float(palpha[nid])))
        intervals.append((int((node // m) % m), int(node % m)))
        nid = p
    actions.reverse()
    intervals.reverse()
    return build_plan(system, actions, intervals if recenter else None, tol)


def _edges_of(
    system: TransferSystem, tr: Transition, S: np.ndarray, Ls: np.ndarray, tol: Tolerance
):  # type: ignore[no-untyped-def]
    """Yield (source row offset, length block, alpha block) in chunks."""
    m = system.m
    step = max(1, _CHUNK // max(m, 1))
    for a in range(0, len(S), step):
        ln, al = reduced_edges(system, tr, S[a : a + step], Ls[a : a + step], tol)
        yield a, ln, al


def graph_plan(system: TransferSystem, tol: Tolerance = DEFAULT_TOLERANCE) -> Plan:
    """A shortest plan by breadth-first search on the reduced graph (spec 3.2,
    Theorem 3.5/3.6; modular transitions: spec 3.7.2, Theorem 3.14).

    Raises
    ------
    NoDesignExists
        If no node of length 0 is reachable (the whole reduced graph searched).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.feeders.jaw import jaw_system
    >>> graph_plan(jaw_system(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))).length
    2
    """
    _check(system)
    m = system.m
    modes = system.modes
    nm = len(modes)
    n_nodes = nm * m * m
    seen = np.zeros(n_nodes, dtype=bool)
    parent = np.full(n_nodes, -1, dtype=np.int64)
    palpha = np.zeros(n_nodes)
    T, S, Ls = _initial_nodes(system)
    ids = (T * m + S) * m + Ls
    seen[ids] = True
    frontier = np.unique(ids)
    mode_index = {t: k for k, t in enumerate(modes)}
    goal = frontier[frontier % m == 0]
    while len(goal) == 0:
        if len(frontier) == 0:
            raise NoDesignExists(f"no {system.name} plan exists: the reduced graph has no path "
                                 "to an oriented state")
        new_ids, new_par, new_alpha = [], [], []
        ft = frontier // (m * m)
        fs = (frontier // m) % m
        fl = frontier % m
        for tr in system.transitions:
            k_src, k_dst = mode_index[tr.source], mode_index[tr.target]
            sel = ft == k_src
            if not np.any(sel):
                continue
            Ssel, Lsel, Isel = fs[sel], fl[sel], frontier[sel]
            for off, ln, al in _edges_of(system, tr, Ssel, Lsel, tol):
                r, c = np.nonzero(ln < _INF)
                if len(r) == 0:
                    continue
                nid = (k_dst * m + c) * m + ln[r, c]
                fresh = ~seen[nid]
                new_ids.append(nid[fresh])
                new_par.append(Isel[off + r[fresh]])
                new_alpha.append(al[r[fresh], c[fresh]])
        if not new_ids:
            frontier = np.zeros(0, dtype=np.int64)
            continue
        nid = np.concatenate(new_ids)
        uniq, first = np.unique(nid, return_index=True)
        seen[uniq] = True
        parent[uniq] = np.concatenate(new_par)[first]
        palpha[uniq] = np.concatenate(new_alpha)[first]
        frontier = uniq
        goal = frontier[frontier % m == 0]
    return _plan_from_tree(system, parent, palpha, int(goal[0]), 1, tol)


def reduced_graph(system: TransferSystem, tol: Tolerance = DEFAULT_TOLERANCE) -> nx.DiGraph:
    """The reduced graph of spec Lemma 3.4 as a :class:`networkx.DiGraph`.

    Nodes are ``(mode, start, length)`` plus :data:`SOURCE` and :data:`SINK`;
    edges carry ``alpha`` (a reorientation realising them).  A shortest
    ``SOURCE``-``SINK`` path has (number of actions + 1) edges.  Builds all
    O(m^3) edges at once: meant for small systems and tests.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.feeders.jaw import jaw_system
    >>> g = reduced_graph(jaw_system(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])))
    >>> import networkx as nx
    >>> nx.shortest_path_length(g, SOURCE, SINK) - 1
    2
    """
    import networkx as nx  # only this inspection helper needs networkx (0.2 s to import)

    _check(system)
    m = system.m
    g = nx.DiGraph()
    g.add_node(SOURCE)
    g.add_node(SINK)
    starts = np.repeat(np.arange(m, dtype=np.int64), m)
    lens = np.tile(np.arange(m, dtype=np.int64), m)
    for t in system.modes:
        st, ln = system.initial_cuts(t)
        for i, L in zip(st.tolist(), ln.tolist(), strict=True):
            g.add_edge(SOURCE, (t, i, L))
        for i in range(m):
            g.add_edge((t, i, 0), SINK)
    for tr in system.transitions:
        for off, ln, al in _edges_of(system, tr, starts, lens, tol):
            r, c = np.nonzero(ln < _INF)
            for rr, cc in zip(r.tolist(), c.tolist(), strict=True):
                src = (tr.source, int(starts[off + rr]), int(lens[off + rr]))
                g.add_edge(src, (tr.target, cc, int(ln[rr, cc])), alpha=float(al[rr, cc]))
    return g


class _Pieces:
    """Per transition and state: the reorientations (in the transition's
    interval) at which the state's image changes, and the image on each piece
    between them (modular transitions: the image per angle), padded into
    arrays so that a batch of nodes is expanded with a few numpy calls."""

    def __init__(self, system: TransferSystem, tr: Transition, tol: Tolerance) -> None:
        self.tr = tr
        self.m = m = system.m
        self.margin = tol.margin
        R = system.responses[tr.target]
        C = system.circumference
        states = np.arange(m)
        if tr.angles is not None:
            a = np.asarray(tr.angles, dtype=np.float64)
            self.cuts = np.broadcast_to(a, (m, len(a)))
            self.images = R.lifted(np.repeat(states, len(a)).reshape(m, len(a)), self.cuts)
            return
        cuts = []
        for st in range(m):
            bps = np.asarray(R.breakpoints(st), dtype=np.float64)
            if len(bps):
                k0 = math.floor((tr.lo - float(bps.max())) / C)
                k1 = math.ceil((tr.hi - float(bps.min())) / C)
                lifted = (bps[None, :] + C * np.arange(k0, k1 + 1)[:, None]).ravel()
                cuts.append(np.unique(lifted[(lifted > tr.lo) & (lifted < tr.hi)]))
            else:
                cuts.append(np.zeros(0))
        P = max(1, max(len(c) for c in cuts))
        self.pad = tr.hi + 1.0  # beyond every reorientation of the transition
        self.cuts = np.full((m, P), self.pad)
        for st, c in enumerate(cuts):
            self.cuts[st, : len(c)] = c
        b = np.concatenate([np.full((m, 1), tr.lo), np.minimum(self.cuts, tr.hi),
                            np.full((m, 1), tr.hi)], axis=1)
        mids = 0.5 * (b[:, :-1] + b[:, 1:])
        self.images = R.lifted(np.repeat(states, P + 1).reshape(m, P + 1), mids)
        self.offset = (tr.hi + 2.0 - tr.lo) + 1.0

    def _count_below(self, rows: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Per row ``r`` of ``x``: how many cuts of state ``rows[r]`` are < x."""
        cu = self.cuts[rows]
        B, P = cu.shape
        off = self.offset * np.arange(B)[:, None]
        flat = (cu + off).ravel()
        return np.searchsorted(flat, (x + off).ravel(), side="left").reshape(x.shape) - \
            P * np.arange(B)[:, None]

    def edges(self, I: np.ndarray, L: np.ndarray):  # type: ignore[no-untyped-def]
        """Edges of the interval nodes ``(I[r], L[r])``: one per cell on which
        both end points' images are constant (modular: per angle).  Returns
        flat arrays (row, lo, hi, alpha, target start, target length)."""
        m = self.m
        J = I + L
        Jm, Jw = np.mod(J, m), np.floor_divide(J, m)
        if self.tr.angles is not None:
            lo = hi = mid = np.asarray(self.cuts[I])
            gl = self.images[I]
            gr = self.images[Jm] + m * Jw[:, None]
            ok = np.ones(gl.shape, dtype=bool)
        else:
            cu = np.sort(np.concatenate([self.cuts[I], self.cuts[Jm]], axis=1), axis=1)
            B = len(I)
            b = np.concatenate([np.full((B, 1), self.tr.lo), np.minimum(cu, self.tr.hi),
                                np.full((B, 1), self.tr.hi)], axis=1)
            lo, hi = b[:, :-1], b[:, 1:]
            ok = hi - lo > 2 * self.margin
            mid = 0.5 * (lo + hi)
            gl = np.take_along_axis(self.images[I], self._count_below(I, mid), axis=1)
            gr = np.take_along_axis(self.images[Jm], self._count_below(Jm, mid), axis=1) \
                + m * Jw[:, None]
        rows = np.broadcast_to(np.arange(len(I))[:, None], ok.shape)[ok]
        gl, gr = gl[ok], gr[ok]
        return (rows, lo[ok], hi[ok], mid[ok], np.mod(gl, m), np.minimum(gr - gl, m - 1))


def cheapest_plan(
    system: TransferSystem,
    cost: EdgeCost | None = None,
    *,
    max_same_mode: int | None = None,
    recenter: bool = True,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> Plan:
    """A minimum-cost plan by Dijkstra's algorithm (spec 3.8).

    Parameters
    ----------
    system : TransferSystem
        Monotonic.
    cost : callable, optional
        ``cost(source_mode, target_mode, lo, hi) -> costs >= 0``, called with
        *arrays* ``lo``, ``hi`` of cells of reorientations (one edge each;
        ``lo == hi`` for modular angles) and returning an array (or a scalar)
        of their costs: write it with numpy operations.  The default, 1 per
        action, gives a shortest plan.  The first action costs nothing (it is
        in every plan).
    max_same_mode : int, optional
        At most this many consecutive actions of one mode (for fences: a limit
        on a cascade of fences on one belt side).
    recenter : bool
        Re-centre each reorientation in the whole interval that maps the
        previous possible interval into the next (largest margin).  Right when
        the cost depends on the modes only; with ``False`` the reorientation
        stays the midpoint of the chosen cell, as the cost assumed.
    tol : Tolerance

    Raises
    ------
    NoDesignExists
        If no plan satisfies the constraints.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.feeders.jaw import jaw_system
    >>> cheapest_plan(jaw_system(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))).length
    2
    """
    _check(system)
    if max_same_mode is not None and max_same_mode < 1:
        raise InvalidInput("the limit on consecutive actions of one mode must be at least 1")
    m = system.m
    modes = system.modes
    nm = len(modes)
    # A run of one mode longer than its m^2 interval nodes repeats a node; cutting
    # the cycle costs nothing more, so a larger limit cannot bind.  A limit too
    # large to index is solved unlimited and checked afterwards.
    K = max_same_mode if max_same_mode is not None and max_same_mode < m * m else None
    if K is not None and nm * m * m * (K + 1) > _MAX_NODES:
        K = None
    width = (K + 1) if K else 1
    n_ids = nm * m * m * width
    pieces: dict[int, list[_Pieces]] = {k: [] for k in range(nm)}
    for tr in system.transitions:
        pieces[modes.index(tr.source)].append(_Pieces(system, tr, tol))
    dist = np.full(n_ids, np.inf)
    done = np.zeros(n_ids, dtype=bool)
    parent = np.full(n_ids, -1, dtype=np.int64)
    palpha = np.zeros(n_ids)
    T, S, Ls = _initial_nodes(system)
    ids = ((T * m + S) * m + Ls) * width + (1 if K else 0)
    dist[ids] = 0.0
    heap = [(0.0, nid) for nid in np.unique(ids).tolist()]
    heapq.heapify(heap)
    goal = -1
    while heap:
        # expand every node at the smallest distance at once (exact: they are
        # all final; with unit costs a batch is a BFS level)
        d = heap[0][0]
        batch = []
        while heap and heap[0][0] == d:
            nid = heapq.heappop(heap)[1]
            if not done[nid]:
                batch.append(nid)
        if not batch:
            continue
        bid = np.unique(np.asarray(batch, dtype=np.int64))
        done[bid] = True
        node = bid // width
        run = bid % width
        bk, bi, bl = node // (m * m), (node // m) % m, node % m
        hit = np.flatnonzero(bl == 0)
        if len(hit):
            goal = int(bid[hit[0]])
            break
        c_ids, c_nd, c_par, c_alpha = [], [], [], []
        for k in range(nm):
            sel = np.flatnonzero(bk == k)
            if len(sel) == 0:
                continue
            for pc in pieces[k]:
                k2 = modes.index(pc.tr.target)
                run2 = (run[sel] + 1 if k2 == k else np.ones(len(sel), dtype=np.int64)) \
                    if K else np.zeros(len(sel), dtype=np.int64)
                keep = sel[run2 <= K] if K else sel
                if K:
                    run2 = run2[run2 <= K]
                if len(keep) == 0:
                    continue
                rows, lo, hi, mid, starts, lens = pc.edges(bi[keep], bl[keep])
                if len(rows) == 0:
                    continue
                if cost is None:
                    c = np.ones(len(rows))
                else:
                    c = np.broadcast_to(np.asarray(cost(modes[k], pc.tr.target, lo, hi),
                                                   dtype=np.float64), rows.shape)
                    if not np.all(c >= 0):
                        raise InvalidInput(f"edge costs must be >= 0, got {c.min()!r}")
                c_ids.append(((k2 * m + starts) * m + lens) * width + run2[rows])
                c_nd.append(d + c)
                c_par.append(bid[keep][rows])
                c_alpha.append(mid)
        if not c_ids:
            continue
        ids, nd = np.concatenate(c_ids), np.concatenate(c_nd)
        par, alpha = np.concatenate(c_par), np.concatenate(c_alpha)
        order = np.lexsort((nd, ids))  # the cheapest edge into each node
        ids, nd, par, alpha = ids[order], nd[order], par[order], alpha[order]
        first = np.ones(len(ids), dtype=bool)
        first[1:] = ids[1:] != ids[:-1]
        ids, nd, par, alpha = ids[first], nd[first], par[first], alpha[first]
        better = (nd < dist[ids]) & ~done[ids]
        ids, nd = ids[better], nd[better]
        dist[ids] = nd
        parent[ids] = par[better]
        palpha[ids] = alpha[better]
        for a, b in zip(nd.tolist(), ids.tolist(), strict=True):
            heapq.heappush(heap, (a, b))
    if goal < 0:
        extra = f" with at most {max_same_mode} consecutive actions of one mode" \
            if max_same_mode else ""
        raise NoDesignExists(f"no {system.name} plan exists{extra}")
    plan = _plan_from_tree(system, parent, palpha, goal, width, tol, recenter)
    if max_same_mode is not None and K is None:
        longest = max(len(list(g)) for _, g in itertools.groupby(s.mode for s in plan.steps))
        if longest > max_same_mode:  # pragma: no cover - only for huge limits on big systems
            raise InvalidInput(f"a limit of {max_same_mode} consecutive actions is too large to "
                               f"search for {m} states; use at most "
                               f"{_MAX_NODES // (nm * m * m) - 1}")
    return plan
