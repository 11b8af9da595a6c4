"""Robust plans of several lengths from one layered programme.

The layered dynamic programme of spec 3.2 (interval nodes, or sets of
states for a system that is not monotonic; edges the admissible
reorientation cells; labels ``(same-mode successions, sorted margins)``)
runs from the first layer up to the requested length.  Its layers do not
depend on that length: the plan of ``n`` actions is read off layer ``n``.
:class:`RobustLayers` keeps the layers and extends them on demand, so a
caller that asks for the lengths ``k, k + 1, ..., k + 4`` in turn (the
fence trade-off, :func:`partfeeder.feeders.fences.tradeoff.candidate_designs`)
pays ``k + 4`` layers, not ``k + (k + 1) + ... + (k + 4)``;
:func:`partfeeder.planning.robust_plan` is the same programme asked for one
length.  The tests compare it with the former one-length programme, kept
there verbatim (same ties, same reorientations, same margins).

Nodes are numbered.  On a small system of shift responses (at least
:data:`ARRAY_MIN_STATES` states, no modular transition) every interval
node's edges come at once from
:func:`~partfeeder.planning.interval_arrays.interval_graph`, and a layer
whose nodes have at least :data:`ARRAY_MIN_EDGES` edges is screened in
arrays (:meth:`RobustLayers._extend_arrays`); otherwise the edges are the
per-node ones of :func:`~partfeeder.planning.robust.layer_edges_fn` and the
layer is built edge by edge (:meth:`RobustLayers._extend_loop`).  Both give
the same layers, entry for entry: the same nodes in the same order, labels,
parents and reorientations (``tests/planning/test_interval_arrays.py``).

R.-P. Berretty, *Geometric design of part feeders*, PhD thesis, Utrecht
University, 2000, §3.2 (the design graph and its edge intervals), §3.8
(quality measures on the same graph).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.errors import NoDesignExists
from partfeeder.planning.interval_arrays import FAR, interval_graph
from partfeeder.planning.intervals import build_plan
from partfeeder.planning.output_sensitive import SCALAR_MAX_STATES
from partfeeder.planning.plan import Plan
from partfeeder.planning.robust import (
    SAME_MODE,
    _edge_cache,
    _interval_start_nodes,
    _is_goal,
    _start_nodes,
    layer_edges_fn,
    longest_run,
)
from partfeeder.planning.small import applies, small_build_plan
from partfeeder.planning.system import ScalarShift, TransferSystem
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["RobustLayers", "ARRAY_MIN_STATES", "ARRAY_MIN_EDGES", "ARRAY_TIES"]

#: small systems of at least this many states get every node's edges at once
#: (:func:`~partfeeder.planning.interval_arrays.interval_graph`); below it
#: numpy's cost per call exceeds the per-node scalar code
ARRAY_MIN_STATES = 5

#: a layer whose nodes have at least this many edges is screened in arrays
#: (:meth:`RobustLayers._extend_arrays`), a smaller one edge by edge
ARRAY_MIN_EDGES = 300

#: :meth:`RobustLayers._extend_arrays` screens this many entries of the
#: labels entry by entry, then sorts the candidates still tied by their
#: whole keys
ARRAY_TIES = 2

#: a node's entry in a layer: (key, successions, sorted margins, parent, action)
_Entry = tuple[Any, int, tuple[float, ...], "int | None", int]


class _ArrayLayer:
    """A layer made by :meth:`RobustLayers._extend_arrays`, in arrays (its
    nodes in order, their successions, sorted margins as rows, parents and
    actions), read like the loop's dict ``node -> (key, successions, sorted
    margins, parent, action)``: an entry is built when asked for."""

    def __init__(self, nodes: NDArray[np.int64], succ: NDArray[np.int64],
                 marg: NDArray[np.float64], parent: NDArray[np.int64], act: NDArray[np.int64],
                 key: Any) -> None:
        self.nodes, self.succ, self.marg, self.parent, self.act = nodes, succ, marg, parent, act
        self._key = key
        self._index: dict[int, int] | None = None

    def __len__(self) -> int:
        return len(self.nodes)

    def __iter__(self) -> Any:
        return iter(self.nodes.tolist())

    def __getitem__(self, u: int) -> _Entry:
        if self._index is None:
            self._index = dict(zip(self.nodes.tolist(), range(len(self.nodes)), strict=True))
        j = self._index[u]
        s = int(self.succ[j])
        nm = tuple(self.marg[j].tolist())
        return (self._key(s, nm), s, nm, int(self.parent[j]), int(self.act[j]))

    def items(self) -> Any:
        """``(node, entry)`` in order (every entry built)."""
        key = self._key
        for u, s, row, p, a in zip(self.nodes.tolist(), self.succ.tolist(), self.marg.tolist(),
                                   self.parent.tolist(), self.act.tolist(), strict=True):
            nm = tuple(row)
            yield u, (key(s, nm), s, nm, p, a)


class RobustLayers:
    """:func:`~partfeeder.planning.robust_plan` for every length, one pass.

    Parameters
    ----------
    system : TransferSystem
        Interval nodes for a monotonic system (spec 3.2), sets of states
        otherwise.
    tol : Tolerance
    min_margin : float
        Every action after the first keeps at least this margin (radians).
    same_mode : {"ignore", "tie-break", "fewest"}
        As :func:`~partfeeder.planning.robust_plan`.
    max_length : int, optional
        The longest plan that will be asked for.  With it, a node is left out
        of layer ``i`` when no path of the interval graph leads from it to a
        single state in ``max_length - 1 - i`` actions (distances by one
        backward breadth-first search over the nodes reachable from the
        start).  Exact: every parent of a node that is kept is kept, so the
        layers' labels and iteration order on the kept nodes are unchanged.
    max_nodes : int
        Bound on the nodes of one layer (:class:`NoDesignExists` beyond it).

    Examples
    --------
    >>> from partfeeder.feeders.jaw import jaw_system
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.planning import robust_plan
    >>> sysm = jaw_system(Part.from_vertices([[0, 0], [60, 0], [60, 12], [24, 12],
    ...                                       [24, 40], [8, 40], [0, 28]]))
    >>> layers = RobustLayers(sysm)
    >>> [layers.plan(n).min_margin == robust_plan(sysm, n).min_margin for n in (3, 4)]
    [True, True]
    """

    def __init__(self, system: TransferSystem, tol: Tolerance = DEFAULT_TOLERANCE, *,
                 min_margin: float = 0.0, same_mode: str = "ignore",
                 max_length: int | None = None, max_nodes: int = 200_000) -> None:
        if same_mode not in SAME_MODE:
            raise ValueError(f"unknown same_mode {same_mode!r}; use one of {', '.join(SAME_MODE)}")
        self.monotone = system.is_monotone
        self.max_nodes = int(max_nodes)
        self.system = system
        self.tol = tol
        self.min_margin = float(min_margin)
        self.same_mode = same_mode
        small = self.monotone and applies(system, SCALAR_MAX_STATES)
        # small systems of shift responses: plans built on Python scalars
        # (:func:`~partfeeder.planning.small.small_build_plan`, the same plans)
        self._scalar = ({t: ScalarShift.of(R)  # type: ignore[arg-type]
                         for t, R in system.responses.items()} if small else None)
        # nodes are numbered: the interval graph's numbers (every node's
        # edges computed at once, :mod:`~partfeeder.planning.interval_arrays`)
        # or in the order they are met (the per-node edges of
        # :func:`~partfeeder.planning.robust.layer_edges_fn`)
        self._graph = (interval_graph(system, tol, _edge_cache(system, tol))
                       if small and system.m >= ARRAY_MIN_STATES else None)
        self._edges = layer_edges_fn(system, tol) if self._graph is None else None
        # the floor the edges are filtered by (None: every edge keeps it)
        self._floor = self.min_margin if self.min_margin > tol.margin else None
        self._deg: list[int] | None = None
        if self._graph is not None:
            ptr = self._graph.csr(self._floor)[0]
            self._deg = np.diff(ptr).tolist()
        self._ids: dict[Any, int] = {}
        self._nodes: list[Any] = []
        self._acts: list[tuple[str, float]] = []
        #: per node number: ``(child, margin, same mode?, action)`` of the edges
        #: that keep the margin floor, in the planner's order
        self._out: dict[int, list[tuple[int, float, int, int]]] = {}
        if self._graph is not None:
            # the start nodes' numbers, once per system (the trade-off's two
            # programmes share them)
            cache = _edge_cache(system, tol)
            if "start-ids" not in cache:
                cache["start-ids"] = [self._id(n) for n in _interval_start_nodes(system)]
            starts: list[int] = list(cache["start-ids"])
        else:
            starts = [self._id(n) for n in (_interval_start_nodes(system) if self.monotone
                                            else _start_nodes(system))]
        self.max_length = None if max_length is None else int(max_length)
        self._dist: list[int] | None = None
        self._dist_np: NDArray[np.int64] | None = None
        if self.max_length is not None:
            self._dist = self._distances(starts)
            starts = [n for n in starts if self._dist[n] <= self.max_length - 1]
        # per node: (key, successions, sorted margins, parent, action); the key
        # is robust_plan's key of the label, computed once
        first: dict[int, _Entry] = {
            n: (self._key(0, ()), 0, (), None, -1) for n in starts}
        self._layers: list[Any] = [first]

    def _id(self, node: Any) -> int:
        """The number of ``node``."""
        if self._graph is not None:
            return self._graph.node_id(node)
        u = self._ids.get(node)
        if u is None:
            u = self._ids[node] = len(self._nodes)
            self._nodes.append(node)
        return u

    def _node(self, u: int) -> Any:
        """The node of number ``u``."""
        return self._graph.node(u) if self._graph is not None else self._nodes[u]

    def _action(self, u: int, a: int) -> tuple[str, float | None]:
        """``(mode, reorientation)`` of the action ``a`` into node ``u``
        (``a < 0``: a first action, no reorientation)."""
        if a < 0:
            return (self._node(u)[1], None)
        return self._graph.action(a) if self._graph is not None else self._acts[a]

    def _key(self, succ: int, margins: tuple[float, ...]) -> Any:
        if self.same_mode == "ignore":
            return margins
        if self.same_mode == "tie-break":
            return (margins, -succ)
        return (-succ, margins)

    def _node_edges(self, u: int) -> list[tuple[int, float, int, int]]:
        """``(child, margin, same mode?, action)`` of the edges out of node
        ``u`` that keep the margin floor, in the planner's order."""
        out = self._out.get(u)
        if out is None:
            if self._graph is not None:
                out = self._graph.edges(u)
            else:
                out = []
                acts = self._acts
                for child, mg, same, target, alpha in self._edges(self._nodes[u]):  # type: ignore[misc]
                    out.append((self._id(child), mg, same, len(acts)))
                    acts.append((target, alpha))
            # every edge keeps more than tol.margin: a floor at or below it
            # keeps them all (the shared list itself)
            if self.min_margin > self.tol.margin:
                mm = self.min_margin
                out = [e for e in out if not e[1] < mm]
            self._out[u] = out
        return out

    def _distances(self, starts: list[int]) -> list[int]:
        """Fewest actions from each node reachable from ``starts`` to a
        single state (a goal), over the edges that keep the margin floor;
        :data:`~partfeeder.planning.interval_arrays.FAR` for a node that
        reaches none within ``max_length - 1`` actions (or is not reached)."""
        limit = int(self.max_length or 0) - 1
        if self._graph is not None:
            # over the whole graph: the distances of the nodes reachable from
            # the starts are those of the subgraph they span (it holds every
            # path out of them)
            self._dist_np = self._graph.distances(self._floor, limit)
            return self._dist_np.tolist()  # type: ignore[no-any-return]
        seen = set(starts)
        todo = list(starts)
        rev: dict[int, list[int]] = {}
        while todo:
            node = todo.pop()
            for e in self._node_edges(node):
                child = e[0]
                rev.setdefault(child, []).append(node)
                if child not in seen:
                    seen.add(child)
                    todo.append(child)
        dist = [FAR] * len(self._nodes)
        front = [n for n in seen if _is_goal(self._nodes[n], self.monotone)]
        for n in front:
            dist[n] = 0
        while front:
            nxt = []
            for node in front:
                d = dist[node] + 1
                for par in rev.get(node, ()):
                    if dist[par] == FAR:
                        dist[par] = d
                        nxt.append(par)
            front = nxt
        return dist

    def _extend(self) -> None:
        # nodes of the new layer need a goal within this many actions
        left = 0 if self.max_length is None else self.max_length - 1 - len(self._layers)
        prev = self._layers[-1]
        deg = self._deg
        nxt: Any
        if deg is not None and prev and sum(map(deg.__getitem__, prev)) >= ARRAY_MIN_EDGES:
            nxt = self._extend_arrays(prev, left)
        else:
            nxt = self._extend_loop(prev, left)
        if len(nxt) > self.max_nodes:
            raise NoDesignExists(f"robust plan search exceeded {self.max_nodes} nodes in one "
                                 "layer")
        self._layers.append(nxt)

    def _extend_loop(self, prev: Any, left: int) -> dict[int, _Entry]:
        """The next layer, edge by edge."""
        nxt: dict[int, _Entry] = {}
        mode_key = self.same_mode
        dist = self._dist
        for node, (_k, succ, margins, _p, _a) in prev.items():
            for child, mg, same, act in self._node_edges(node):
                if dist is not None and dist[child] > left:
                    continue
                s = succ + same
                cur = nxt.get(child)
                if cur is not None:
                    if mode_key == "fewest":
                        if s > cur[1]:
                            continue  # more successions: worse whatever the margins
                        if s == cur[1] and margins:
                            lo = mg if mg < margins[0] else margins[0]
                            if lo < cur[2][0]:
                                continue  # a smaller smallest margin
                    elif margins:
                        lo = mg if mg < margins[0] else margins[0]
                        if lo < cur[2][0]:
                            continue
                i = bisect_right(margins, mg)
                nm = (*margins[:i], mg, *margins[i:])
                kv = (nm if mode_key == "ignore" else (nm, -s) if mode_key == "tie-break"
                      else (-s, nm))
                if cur is None or kv > cur[0]:
                    nxt[child] = (kv, s, nm, node, act)
        return nxt

    def _extend_arrays(self, prev: Any, left: int) -> _ArrayLayer:
        """The next layer of :meth:`_extend_loop`, its labels compared in
        arrays.  A candidate's sorted margins are its parent's ``A`` with its
        edge's margin ``x`` inserted: entry ``t`` is ``min(max(x, A[t - 1]),
        A[t])`` (``A[-1] = -inf``, ``A[k] = inf``), exact.  Per child the
        candidates are screened entry by entry in the order of the label's
        key (successions first for ``"fewest"``, the margins, successions
        last for ``"tie-break"``), keeping those equal to the best, until one
        per child is left, or the first of those left (the loop's first best
        on ties).  The children keep the order of their first candidate."""
        graph = self._graph
        assert graph is not None
        ptr, edge, dst, mgs, same = graph.csr(self._floor)
        n = len(prev)
        if isinstance(prev, _ArrayLayer):
            par, succ, marg = prev.nodes, prev.succ, prev.marg
        else:
            ents = list(prev.values())
            par = np.fromiter(prev, dtype=np.int64, count=n)
            succ = np.fromiter((v[1] for v in ents), dtype=np.int64, count=n)
            marg = np.array([v[2] for v in ents], dtype=np.float64).reshape(n, -1)
        width = marg.shape[1]
        ext = np.empty((n, width + 2))
        ext[:, 0] = -math.inf
        ext[:, -1] = math.inf
        ext[:, 1:-1] = marg
        a = ptr[par]
        cnt = ptr[par + 1] - a
        pos = np.repeat(np.arange(n), cnt)
        k = np.arange(len(pos)) + np.repeat(a - (np.cumsum(cnt) - cnt), cnt)
        d = dst[k]
        if self._dist_np is not None:
            ok = self._dist_np[d] <= left
            pos, k, d = pos[ok], k[ok], d[ok]
        nc = len(d)
        if nc == 0:
            empty = np.zeros(0, dtype=np.int64)
            return _ArrayLayer(empty, empty, np.zeros((0, width + 1)), empty, empty, self._key)
        x = mgs[k]
        s = succ[pos] + same[k]
        nn = graph.n_nodes
        first = np.full(nn, nc, dtype=np.int64)
        np.minimum.at(first, d, np.arange(nc))
        kids = np.flatnonzero(first < nc)
        kids = kids[np.argsort(first[kids], kind="stable")]
        nk = len(kids)

        def keep_max(alive: NDArray[np.int64], v: NDArray[Any]) -> NDArray[np.int64]:
            g = np.full(nn, -math.inf)
            da = d[alive]
            np.maximum.at(g, da, v)
            return alive[v == g[da]]

        alive = np.arange(nc)
        if self.same_mode == "fewest":
            alive = keep_max(alive, -s)
        for t in range(width + 1):
            if len(alive) == nk:
                break
            if t == ARRAY_TIES:
                # the few candidates still tied: sorted by their whole keys
                # (label, then successions for "tie-break", then the loop's
                # order), the last of each child's is its best
                da = d[alive]
                multi = np.bincount(da, minlength=nn)[da] > 1
                rest = alive[multi]
                pa = pos[rest]
                rows = np.minimum(np.maximum(x[rest][:, None], ext[pa, :-1]), ext[pa, 1:])
                keys: list[NDArray[Any]] = [-rest]
                if self.same_mode == "tie-break":
                    keys.append(-s[rest])
                keys += [rows[:, c] for c in range(width, -1, -1)]
                keys.append(d[rest])
                order = np.lexsort(keys)
                dr = d[rest][order]
                last = np.r_[dr[1:] != dr[:-1], True]
                alive = np.concatenate([alive[~multi], rest[order[last]]])
                break
            pa = pos[alive]
            alive = keep_max(alive, np.minimum(np.maximum(x[alive], ext[pa, t]),
                                               ext[pa, t + 1]))
        if len(alive) > nk and self.same_mode == "tie-break":
            alive = keep_max(alive, -s[alive])
        if len(alive) > nk:  # the loop's first best
            g = np.full(nn, nc, dtype=np.int64)
            da = d[alive]
            np.minimum.at(g, da, alive)
            alive = alive[alive == g[da]]
        win = np.empty(nn, dtype=np.int64)
        win[d[alive]] = alive
        w = win[kids]
        pa = pos[w]
        marg = np.minimum(np.maximum(x[w][:, None], ext[pa, :-1]), ext[pa, 1:])
        return _ArrayLayer(kids, s[w], marg, par[pa], edge[k[w]], self._key)

    def plan(self, length: int, *, max_same_mode: int | None = None) -> Plan:
        """The plan :func:`~partfeeder.planning.robust_plan` returns for
        ``length`` (and ``max_same_mode``), from the kept layers.

        Raises
        ------
        NoDesignExists
            No plan of that length meets the constraints.
        """
        k = int(length)
        if k < 1:
            raise NoDesignExists("plan length must be at least 1")
        if self.max_length is not None and k > self.max_length:
            raise ValueError(f"plans of at most {self.max_length} actions were prepared for")
        while len(self._layers) < k:
            self._extend()
        last = self._layers[k - 1]
        if self._graph is not None:  # interval nodes (i, 0)
            m = self._graph.m
            goals = [n for n in last if n % m == 0]
        else:
            goals = [n for n in last if _is_goal(self._node(n), self.monotone)]
        if not goals:
            raise NoDesignExists(f"no {self.system.name} plan of {k} actions brings all "
                                 "states together")
        node = max(goals, key=lambda n: last[n][0])
        actions: list[tuple[str, float | None]] = []
        path: list[Any] = []
        for layer in reversed(self._layers[:k]):
            _kv, _s, _m, parent, act = layer[node]
            actions.append(self._action(node, act))
            path.append(self._node(node)[0])
            node = parent  # type: ignore[assignment]
        actions.reverse()
        path.reverse()
        if self._scalar is not None:  # the same plan, on Python scalars
            plan = small_build_plan(self.system, actions, path, self._scalar)
        else:
            plan = build_plan(self.system, actions, path if self.monotone else None, self.tol)
        if max_same_mode is not None and longest_run([s.mode for s in plan.steps]) \
                > max_same_mode:
            raise NoDesignExists(f"the best {self.system.name} plan of {k} actions has more "
                                 f"than {max_same_mode} consecutive actions of one mode")
        return plan
