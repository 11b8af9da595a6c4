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

R.-P. Berretty, *Geometric design of part feeders*, PhD thesis, Utrecht
University, 2000, §3.2 (the design graph and its edge intervals), §3.8
(quality measures on the same graph).
"""

from __future__ import annotations

from bisect import bisect_right
from typing import Any

from partfeeder.errors import NoDesignExists
from partfeeder.planning.intervals import build_plan
from partfeeder.planning.output_sensitive import SCALAR_MAX_STATES
from partfeeder.planning.plan import Plan
from partfeeder.planning.robust import (
    SAME_MODE,
    _interval_start_nodes,
    _is_goal,
    _start_nodes,
    layer_edges_fn,
    longest_run,
)
from partfeeder.planning.small import applies, small_build_plan
from partfeeder.planning.system import ScalarShift, TransferSystem
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["RobustLayers"]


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
        self._edges = layer_edges_fn(system, tol)
        # small systems of shift responses: plans built on Python scalars
        # (:func:`~partfeeder.planning.small.small_build_plan`, the same plans)
        self._scalar = ({t: ScalarShift.of(R)  # type: ignore[arg-type]
                         for t, R in system.responses.items()}
                        if self.monotone and applies(system, SCALAR_MAX_STATES) else None)
        self._out: dict[Any, list[tuple[Any, float, int, str, float]]] = {}
        # per node: (key, successions, sorted margins, parent, action); the key
        # is robust_plan's key of the label, computed once
        starts: list[Any] = (_interval_start_nodes(system) if self.monotone
                             else _start_nodes(system))
        self.max_length = None if max_length is None else int(max_length)
        self._dist: dict[Any, int] | None = None
        if self.max_length is not None:
            self._dist = self._distances(starts)
            far = self.max_length  # more actions than any plan asked for
            starts = [n for n in starts if self._dist.get(n, far) <= self.max_length - 1]
        first: dict[Any, tuple[Any, int, tuple[float, ...], Any, Any]] = {
            n: (self._key(0, ()), 0, (), None, (n[1], None)) for n in starts}
        self._layers = [first]

    def _key(self, succ: int, margins: tuple[float, ...]) -> Any:
        if self.same_mode == "ignore":
            return margins
        if self.same_mode == "tie-break":
            return (margins, -succ)
        return (-succ, margins)

    def _node_edges(self, node: Any) -> list[tuple[Any, float, int, str, float]]:
        """``(child, margin, same mode?, target mode, alpha)`` of the edges
        out of ``node`` that keep the margin floor, in the planner's order."""
        out = self._out.get(node)
        if out is None:
            out = self._edges(node)
            # every edge keeps more than tol.margin: a floor at or below it
            # keeps them all (the shared list itself)
            if self.min_margin > self.tol.margin:
                mm = self.min_margin
                out = [e for e in out if not e[1] < mm]
            self._out[node] = out
        return out

    def _distances(self, starts: list[Any]) -> dict[Any, int]:
        """Fewest actions from each node reachable from ``starts`` to a
        single state (a goal), over the edges that keep the margin floor."""
        seen = set(starts)
        todo = list(starts)
        rev: dict[Any, list[Any]] = {}
        while todo:
            node = todo.pop()
            for e in self._node_edges(node):
                child = e[0]
                rev.setdefault(child, []).append(node)
                if child not in seen:
                    seen.add(child)
                    todo.append(child)
        dist = {n: 0 for n in seen if _is_goal(n, self.monotone)}
        front = list(dist)
        while front:
            nxt = []
            for node in front:
                d = dist[node] + 1
                for par in rev.get(node, ()):
                    if par not in dist:
                        dist[par] = d
                        nxt.append(par)
            front = nxt
        return dist

    def _extend(self) -> None:
        nxt: dict[Any, tuple[Any, int, tuple[float, ...], Any, Any]] = {}
        mode_key = self.same_mode
        dist = self._dist
        # nodes of the new layer need a goal within this many actions
        left = 0 if self.max_length is None else self.max_length - 1 - len(self._layers)
        far = left + 1
        for node, (_k, succ, margins, _p, _a) in self._layers[-1].items():
            for child, mg, same, target, alpha in self._node_edges(node):
                if dist is not None and dist.get(child, far) > left:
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
                    nxt[child] = (kv, s, nm, node, (target, alpha))
        if len(nxt) > self.max_nodes:
            raise NoDesignExists(f"robust plan search exceeded {self.max_nodes} nodes in one "
                                 "layer")
        self._layers.append(nxt)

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
        goals = [n for n in last if _is_goal(n, self.monotone)]
        if not goals:
            raise NoDesignExists(f"no {self.system.name} plan of {k} actions brings all "
                                 "states together")
        node = max(goals, key=lambda n: last[n][0])
        actions: list[tuple[str, float | None]] = []
        path: list[Any] = []
        for layer in reversed(self._layers[:k]):
            _kv, _s, _m, parent, act = layer[node]
            actions.append(act)
            path.append(node[0])
            node = parent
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
