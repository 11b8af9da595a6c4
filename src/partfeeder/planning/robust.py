"""The most robust among the shortest plans of any transfer system.

Spec 3.2 labels every edge of the design graph with the open interval of
reorientations that realise it, and picks its midpoint; the width of that
interval is how much action error the step tolerates.  Among all plans of the
shortest length there are often many, with very different margins.  This
module finds, for any :class:`~partfeeder.planning.TransferSystem` (jaw,
gripper, fences, finger: spec Theorem 3.5), a shortest plan whose *smallest*
margin is as large as possible (a widest-path problem on the layered graph of
possible-state sets).  It is built on the generic planner, not beside it:

- the length ``k`` comes from :func:`partfeeder.planning.shortest_plan`;
- the candidate actions from a set of possible states are the cells of the
  transition's admissible interval cut at the breakpoints of those states'
  responses (the cells of :func:`partfeeder.planning.candidate_actions`,
  restricted to the states that are actually possible);
- the chosen sequence is turned into a :class:`~partfeeder.planning.Plan` by
  :func:`partfeeder.planning.build_plan`, whose margins are exactly the
  half-widths maximised here.

For a monotonic system the possible sets are cyclic intervals (spec 3.2), so
each layer has at most ``m^2 |modes|`` nodes; ``max_nodes`` bounds the search
for others.
"""

from __future__ import annotations

import bisect
import math
import weakref
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from partfeeder.errors import NoDesignExists
from partfeeder.planning.intervals import shortest_plan
from partfeeder.planning.plan import Plan
from partfeeder.planning.system import ScalarShift, ShiftResponse, TransferSystem, Transition
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["SAME_MODE", "set_cells", "interval_edges", "scalar_interval_edges",
           "robust_plan", "most_robust_plan",
           "check_robust_length", "longest_run", "brute_force_max_min_margin"]


def set_cells(
    system: TransferSystem,
    tr: Transition,
    states: tuple[int, ...],
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> list[tuple[float, float, tuple[int, ...]]]:
    """The cells of ``tr``'s admissible interval for the given possible states.

    Returns ``(alpha, margin, image)`` per maximal open interval of
    reorientations on which the transfer map of ``states`` is constant:
    ``alpha`` its midpoint, ``margin`` its half-width, ``image`` the sorted
    tuple of distinct states after the action.  Cells narrower than
    ``2 * tol.margin`` are dropped (not realisable).  For a modular transition
    (``tr.angles``, spec 3.7) there is one candidate per available angle,
    with the distance to the ends of its cell as margin (as in
    :func:`~partfeeder.planning.build_plan`).
    """
    cuts = [float(c) for c in _cuts(system, tr, states)]
    arr = np.asarray(states, dtype=np.int64)
    out: list[tuple[float, float, tuple[int, ...]]] = []
    if tr.angles is not None:
        ca = np.asarray(cuts)
        for a in tr.angles:
            j = int(np.searchsorted(ca, a, side="right"))
            if not 0 < j < len(ca):
                continue
            mg = min(float(a) - float(ca[j - 1]), float(ca[j]) - float(a))
            if mg <= tol.margin:
                continue
            img = tuple(int(x) for x in np.unique(system.apply(arr, tr.target, float(a))))
            out.append((float(a), mg, img))
        return out
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        if b - a <= 2 * tol.margin:
            continue
        img = tuple(int(x) for x in np.unique(system.apply(arr, tr.target, 0.5 * (a + b))))
        out.append((0.5 * (a + b), 0.5 * (b - a), img))
    return out


def _cuts(system: TransferSystem, tr: Transition, states: tuple[int, ...]) -> np.ndarray:
    """The transition's ends and every breakpoint of the given states'
    responses inside it, sorted."""
    R = system.responses[tr.target]
    C = system.circumference
    bps = np.unique(np.mod(np.concatenate([R.breakpoints(int(s)) for s in states]), C))
    cuts = [np.array([tr.lo, tr.hi])]
    if len(bps):
        k0 = int(np.floor((tr.lo - bps.max()) / C))
        k1 = int(np.ceil((tr.hi - bps.min()) / C))
        lifted = (bps[None, :] + C * np.arange(k0, k1 + 1)[:, None]).ravel()
        cuts.append(lifted[(lifted > tr.lo) & (lifted < tr.hi)])
    return np.unique(np.concatenate(cuts))


def interval_edges(
    system: TransferSystem,
    tr: Transition,
    src: tuple[int, int],
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> list[tuple[float, float, tuple[int, int]]]:
    """Candidate actions from an interval of states, for a monotonic system.

    ``src = (start, length)`` is a cyclic interval of states (spec 3.2).  The
    interval it is mapped to depends only on the images of its two end
    states, so the candidates are the cells between the breakpoints of those
    two responses.  One candidate per target interval ``dst``: returns
    ``(alpha, margin, dst)`` where the margin is that of
    :func:`partfeeder.planning.build_plan` for the step ``src -> dst`` (half
    the open interval of reorientations mapping every state of ``src`` into
    ``dst``, as :func:`partfeeder.planning.intervals.admissible_interval`
    computes it; for a modular angle, its distance to the nearer end), and
    ``alpha`` a reorientation in the cell that produces ``dst``
    (``build_plan`` recentres it).  The best margin per ``dst`` is kept.
    Vectorised over the cells.
    """
    R = system.responses[tr.target]
    m = system.m
    i, L = src
    if tr.angles is not None:
        alpha = np.asarray(tr.angles, dtype=np.float64)
    else:
        cuts = _cuts(system, tr, (i % m, (i + L) % m))
        w = np.diff(cuts)
        alpha = (0.5 * (cuts[:-1] + cuts[1:]))[w > 2 * tol.margin]
    if len(alpha) == 0:
        return []
    si = np.full(len(alpha), i, dtype=np.int64)
    sj = si + L
    gl = R.lifted(si, alpha)
    gr = R.lifted(sj, alpha)
    ln = np.minimum(gr - gl, m - 1)
    hi_t = gl + ln
    a1, b1 = R.preimage(si, gl, hi_t)
    a2, b2 = R.preimage(sj, gl, hi_t)
    lo = np.maximum(np.maximum(a1, a2), tr.lo)
    hi = np.minimum(np.minimum(b1, b2), tr.hi)
    if tr.angles is None:
        mg = 0.5 * (hi - lo)
    else:
        mg = np.minimum(alpha - lo, hi - alpha)
    ok = (lo < alpha) & (alpha < hi) & (mg > tol.margin)
    best: dict[tuple[int, int], tuple[float, float]] = {}
    for a, g, length, marg in zip(alpha[ok], np.mod(gl[ok], m), ln[ok], mg[ok], strict=True):
        key = (int(g), int(length))
        if key not in best or marg > best[key][1]:
            best[key] = (float(a), float(marg))
    return [(a, mg_, d) for d, (a, mg_) in best.items()]


#: systems of at most this many states take :func:`scalar_interval_edges`
SCALAR_MAX_STATES = 40


def scalar_interval_edges(
    system: TransferSystem, tr: Any, src: tuple[int, int], tol: Tolerance = DEFAULT_TOLERANCE,
    cache: dict[Any, Any] | None = None,
) -> list[tuple[float, float, tuple[int, int]]]:
    """:func:`interval_edges` for a system of
    :class:`~partfeeder.planning.ShiftResponse` responses, on Python scalars:
    the same candidates (same cells, same arithmetic, same order), several
    times faster on the small systems of a part's trade-off, where numpy's
    cost per call exceeds the work (the tests compare the two on random parts).
    ``cache`` keeps each transition's :class:`_ScalarEdges` between calls."""
    return _scalar_edges(system, tr, tol, {} if cache is None else cache)(*src)


def _scalar_edges(system: TransferSystem, tr: Any, tol: Tolerance,
                  cache: dict[Any, Any]) -> _ScalarEdges:
    """The :class:`_ScalarEdges` of ``tr``, kept in ``cache`` (per system)."""
    key = ("scalar-edges", id(tr))
    hit = cache.get(key)
    if hit is None or hit.tr is not tr:
        R = cache.get(("scalar", tr.target))
        if R is None:
            R = cache[("scalar", tr.target)] = ScalarShift(
                system.responses[tr.target])  # type: ignore[arg-type]
        hit = cache[key] = _ScalarEdges(R, tr, system.m, float(system.circumference), tol)
    return hit  # type: ignore[no-any-return]


class _ScalarEdges:
    """:func:`scalar_interval_edges` of one transition, with what depends on
    one end state only kept between calls: its breakpoints lifted into the
    transition (the cuts of an interval are the union of its two end
    states' cuts: the same floats as cutting at both ends' breakpoints at
    once) and its image on each of its own cells (constant there: the
    reorientations tried are midpoints of the finer cells of both ends, more
    than ``tol.margin`` from every cut), and the lifted ends of the steps
    mapping into a target range (functions of integers, shared by both
    ends: the preimages are those ends minus each state's position)."""

    def __init__(self, R: ScalarShift, tr: Any, m: int, C: float, tol: Tolerance) -> None:
        self.R, self.tr, self.m, self.C = R, tr, m, C
        self.lo, self.hi = float(tr.lo), float(tr.hi)
        self.eps = float(tol.margin)
        self.two = 2 * tol.margin
        self.tol = tol
        self.cuts: dict[int, tuple[list[float], list[int]]] = {}
        self.pre: dict[tuple[int, int], tuple[float, float]] = {}

    def end_cuts(self, s: int) -> tuple[list[float], list[int]]:
        """The breakpoints of the lifted state ``s`` inside the transition
        (sorted; every lift ``b + C k`` that falls inside, the floats of the
        former per-interval loop) and ``s``'s image on each cell between them
        (``images[bisect_right(cuts, alpha)]`` is ``R.lifted(s, alpha)`` for
        every ``alpha`` more than ``tol.margin`` from the cuts)."""
        hit = self.cuts.get(s)
        if hit is not None:
            return hit
        R, C, lo_tr, hi_tr = self.R, self.C, self.lo, self.hi
        bps = R.breakpoints(s % R.m, C)
        cuts: set[float] = set()
        if bps:
            # a wider range of lifts than the union's of both ends: the lifts
            # outside it lie a circumference outside the transition
            k0 = math.floor((lo_tr - max(bps)) / C) - 1
            k1 = math.ceil((hi_tr - min(bps)) / C) + 1
            for k in range(k0, k1 + 1):
                for b in bps:
                    v = b + C * k
                    if lo_tr < v < hi_tr:
                        cuts.add(v)
        cs = sorted(cuts)
        ends = [lo_tr, *cs, hi_tr]
        two = self.two
        # the image on each cell, at its midpoint (a cell too narrow to be
        # tried gets a value never read)
        images = [R.lifted(s, 0.5 * (x + y)) if y - x > two else 0
                  for x, y in zip(ends[:-1], ends[1:], strict=True)]
        hit = self.cuts[s] = (cs, images)
        return hit

    def step_ends(self, lo_t: int, hi_t: int) -> tuple[float, float]:
        """The lifted ends of the steps mapping into the targets ``lo_t ..
        hi_t``: :meth:`ScalarShift.preimage` before it subtracts the state's
        position (the same operations)."""
        R = self.R
        jl = R.step(lo_t)
        jh = R.step(hi_t + 1) - 1
        return (R.lower[jl % R.N] + R.C * (jl // R.N), R.upper[jh % R.N] + R.C * (jh // R.N))

    def __call__(self, i: int, L: int) -> list[tuple[float, float, tuple[int, int]]]:
        tr, m = self.tr, self.m
        j = i + L
        if tr.angles is not None:
            return _modular_interval_edges(self.R, m, tr, i, j, self.tol)
        lo_tr, hi_tr, two, eps = self.lo, self.hi, self.two, self.eps
        ci, gi = self.end_cuts(i)
        cj, gj = self.end_cuts(j)
        cs = sorted({lo_tr, hi_tr, *ci, *cj})
        pre = self.pre
        R = self.R
        right = bisect.bisect_right
        best: dict[tuple[int, int], tuple[float, float]] = {}
        m1 = m - 1
        last: Any = None  # (gl, gr) of the previous cell and what follows from them
        xi, xj = R.x(i), R.x(j)
        for a, b in zip(cs[:-1], cs[1:], strict=True):
            if not b - a > two:
                continue
            a = 0.5 * (a + b)
            gl = gi[right(ci, a)]
            gr = gj[right(cj, a)]
            if last is not None and last[0] == gl and last[1] == gr:
                _gl, _gr, lo, hi, mg, d = last  # the same ends: the same numbers
            else:
                ln = gr - gl
                if ln > m1:
                    ln = m1
                ht = gl + ln
                # R.preimage(i, gl, ht) and R.preimage(j, gl, ht): the steps'
                # lifted ends, shared, minus each state's position
                p = pre.get((gl, ht))
                if p is None:
                    p = pre[(gl, ht)] = self.step_ends(gl, ht)
                lo = max(p[0] - xi, p[0] - xj, lo_tr)
                hi = min(p[1] - xi, p[1] - xj, hi_tr)
                mg = 0.5 * (hi - lo)
                d = (gl % m, ln)
                last = (gl, gr, lo, hi, mg, d)
            if not (lo < a < hi and mg > eps):
                continue
            if d not in best or mg > best[d][1]:
                best[d] = (a, mg)
        return [(a, mg_, d) for d, (a, mg_) in best.items()]


def _modular_interval_edges(R: ScalarShift, m: int, tr: Any, i: int, j: int,
                            tol: Tolerance) -> list[tuple[float, float, tuple[int, int]]]:
    """:func:`scalar_interval_edges` of a modular transition (its angles)."""
    lo_tr, hi_tr = float(tr.lo), float(tr.hi)
    best: dict[tuple[int, int], tuple[float, float]] = {}
    for a in tr.angles:
        a = float(a)
        gl = R.lifted(i, a)
        ln = min(R.lifted(j, a) - gl, m - 1)
        a1, b1 = R.preimage(i, gl, gl + ln)
        a2, b2 = R.preimage(j, gl, gl + ln)
        lo = max(a1, a2, lo_tr)
        hi = min(b1, b2, hi_tr)
        mg = min(a - lo, hi - a)
        if not (lo < a < hi and mg > tol.margin):
            continue
        d = (gl % m, ln)
        if d not in best or mg > best[d][1]:
            best[d] = (a, mg)
    return [(a, mg_, d) for d, (a, mg_) in best.items()]


def _start_nodes(system: TransferSystem) -> list[tuple[tuple[int, ...], str]]:
    return [(tuple(int(x) for x in system.initial_states(t)), t) for t in system.modes]


def _interval_start_nodes(system: TransferSystem) -> list[tuple[tuple[int, int], str]]:
    out = []
    for t in system.modes:
        starts, lengths = system.initial_cuts(t)
        out += [((int(a), int(b)), t) for a, b in zip(starts, lengths, strict=True)]
    return out


#: how :func:`robust_plan` weighs same-mode successions (consecutive actions
#: of one mode: for fences, a cascade on one belt side that widens the belt)
SAME_MODE = ("ignore", "tie-break", "fewest")


def robust_plan(
    system: TransferSystem,
    length: int,
    tol: Tolerance = DEFAULT_TOLERANCE,
    *,
    min_margin: float = 0.0,
    same_mode: str = "ignore",
    max_same_mode: int | None = None,
    max_nodes: int = 200_000,
) -> Plan:
    """The best plan of exactly ``length`` actions by leximin margins (spec 3.2).

    A layered dynamic programme over the nodes of spec 3.2 (interval nodes
    ``(interval, mode)`` for a monotonic system, sets of states otherwise),
    whose edges are the admissible reorientation cells
    (:func:`interval_edges`, :func:`set_cells`).  A path's label is its
    number of same-mode successions and its margins sorted ascending;
    appending the same edge to two paths keeps their order, so one label per
    node is exact.  The programme is
    :class:`~partfeeder.planning.layered.RobustLayers`, asked for one length.

    Parameters
    ----------
    system : TransferSystem
    length : int
        Number of actions (at least 1).
    tol : Tolerance
    min_margin : float
        Every action after the first keeps at least this margin (radians):
        cells narrower than ``2 * min_margin`` are not used.
    same_mode : {"ignore", "tie-break", "fewest"}
        ``"ignore"``: leximin margins only (the most robust plan); ties keep
        the first plan found.  ``"tie-break"``: leximin margins, then the
        fewest same-mode successions.  ``"fewest"``: the fewest same-mode
        successions first, then leximin margins (spec 3.8's quality cost of a
        cascade of fences on one side).
    max_same_mode : int, optional
        At most this many consecutive actions of one mode; checked on the
        best plan (raises if it violates it).
    max_nodes : int
        Bound on the nodes of one layer.

    Raises
    ------
    NoDesignExists
        No plan of that length meets the constraints, or a layer exceeded
        ``max_nodes``.
    ValueError
        An unknown ``same_mode``.

    Examples
    --------
    >>> from partfeeder.feeders.jaw import jaw_system
    >>> from partfeeder.geometry import Part
    >>> sysm = jaw_system(Part.from_vertices([[0, 0], [60, 0], [60, 12], [24, 12],
    ...                                       [24, 40], [8, 40], [0, 28]]))
    >>> p = robust_plan(sysm, 3)
    >>> p.length, round(p.min_margin, 3)
    (3, 0.006)
    """
    from partfeeder.planning.layered import RobustLayers

    return RobustLayers(system, tol, min_margin=min_margin, same_mode=same_mode,
                        max_nodes=max_nodes).plan(length, max_same_mode=max_same_mode)


def longest_run(modes: Sequence[str]) -> int:
    """The most consecutive equal entries of ``modes`` (0 if empty)."""
    best = run = 0
    prev = None
    for m in modes:
        run = run + 1 if m == prev else 1
        best = max(best, run)
        prev = m
    return best


def most_robust_plan(
    system: TransferSystem,
    tol: Tolerance = DEFAULT_TOLERANCE,
    *,
    length: int | None = None,
    max_nodes: int = 200_000,
) -> Plan:
    """A shortest plan maximising the minimum margin over its actions.

    Ties are broken by the second smallest margin, and so on (leximin order):
    :func:`robust_plan` of the shortest length (or ``length``), the
    ``robust=True`` option of :func:`partfeeder.planning.find_plan`.

    Parameters
    ----------
    system : TransferSystem
    tol : Tolerance
    length : int, optional
        Plan length to optimise over (default: the shortest, from
        :func:`~partfeeder.planning.shortest_plan`).
    max_nodes : int
        Bound on the nodes of one layer.

    Returns
    -------
    Plan
        Its reorientations are the midpoints of their cells, so every
        ``step.margin`` is half the cell's width; ``plan.min_margin`` is the
        largest possible among plans of this length.

    Raises
    ------
    NoDesignExists
        No plan of that length exists, or a layer exceeded ``max_nodes``.
    InvalidInput
        ``length`` exceeds the shortest by more than
        :data:`partfeeder.limits.LIMITS` ``.robust_extra``.

    Examples
    --------
    >>> from partfeeder.feeders.jaw import jaw_system
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.planning import shortest_plan
    >>> sysm = jaw_system(Part.from_vertices([[0, 0], [60, 0], [60, 12], [24, 12],
    ...                                       [24, 40], [8, 40], [0, 28]]))
    >>> p = most_robust_plan(sysm)
    >>> p.length == shortest_plan(sysm).length, round(p.min_margin, 3)
    (True, 0.006)
    """
    shortest = shortest_plan(system, tol).length
    k = shortest if length is None else int(length)
    if k < 1:
        raise NoDesignExists("plan length must be at least 1")
    check_robust_length(k, shortest)
    return robust_plan(system, k, tol, max_nodes=max_nodes)


def check_robust_length(k: int, shortest: int) -> None:
    """Raise :class:`~partfeeder.errors.InvalidInput` when a robust plan of
    ``k`` actions exceeds the ``shortest`` by more than
    :data:`partfeeder.limits.LIMITS` ``.robust_extra`` (the search grows
    exponentially with it)."""
    from partfeeder.limits import LIMITS

    if k > shortest + LIMITS.robust_extra:
        from partfeeder.errors import InvalidInput

        raise InvalidInput(
            f"a robust plan of {k} actions is {k - shortest} more than the shortest "
            f"({shortest}); the limit is {LIMITS.robust_extra} more (the search grows "
            "exponentially with it)")


def _is_goal(node: Any, monotone: bool) -> bool:
    return bool(node[0][1] == 0) if monotone else len(node[0]) == 1


#: edge caches per (live) system and tolerance
_EDGE_CACHES: dict[tuple[int, Tolerance], dict[Any, list[Any]]] = {}


def _edge_cache(system: TransferSystem, tol: Tolerance) -> dict[Any, list[Any]]:
    key = (id(system), tol)
    if key not in _EDGE_CACHES:
        _EDGE_CACHES[key] = {}
        weakref.finalize(system, _EDGE_CACHES.pop, key, None)
    return _EDGE_CACHES[key]


def _edges_fn(system: TransferSystem, tol: Tolerance) -> Callable[[Any], list[Any]]:
    """``node -> [(transition, alpha, margin, child)]``, cached: interval nodes
    for monotonic systems, set nodes otherwise.  The cache lives as long as
    the system (plans of several lengths over one system share it)."""
    cache = _edge_cache(system, tol)
    monotone = system.is_monotone
    # small systems of shift responses: Python scalars beat numpy's per-call cost
    scalar = (monotone and system.m <= SCALAR_MAX_STATES
              and all(isinstance(r, ShiftResponse) for r in system.responses.values()))

    def edges(node: Any) -> list[Any]:
        if node in cache:
            return cache[node]
        states, mode = node
        out = []
        for tr in system.transitions:
            if tr.source != mode:
                continue
            if monotone:
                found = (scalar_interval_edges(system, tr, states, tol, cache) if scalar
                         else interval_edges(system, tr, states, tol))
                out += [(tr, a, mg, (d, tr.target)) for a, mg, d in found]
            else:
                out += [(tr, a, mg, (img, tr.target)) for a, mg, img in  # type: ignore[misc]
                        set_cells(system, tr, states, tol)]
        cache[node] = out
        return out

    return edges


def layer_edges_fn(system: TransferSystem,
                   tol: Tolerance) -> Callable[[Any], list[tuple[Any, float, int, str, float]]]:
    """``node -> [(child, margin, same mode?, target mode, alpha)]``: the
    edges of :func:`_edges_fn` in the layered programme's form
    (:class:`~partfeeder.planning.layered.RobustLayers`), in the same order,
    cached per system, so that the programmes over one system (the fence
    trade-off runs two) build each node's list once; a small system of shift
    responses goes straight to :func:`scalar_interval_edges`."""
    cache = _edge_cache(system, tol)
    lay: dict[Any, list[tuple[Any, float, int, str, float]]] = cache.setdefault(
        "layer-edges", {})  # type: ignore[assignment, arg-type]
    monotone = system.is_monotone
    scalar = (monotone and system.m <= SCALAR_MAX_STATES
              and all(isinstance(r, ShiftResponse) for r in system.responses.values()))
    plain = _edges_fn(system, tol)
    by_mode: dict[str, list[tuple[Any, str, int]]] = {}
    for tr in system.transitions:
        for mode in system.modes:
            if tr.source == mode and scalar:
                by_mode.setdefault(mode, []).append(
                    (_scalar_edges(system, tr, tol, cache), tr.target, int(tr.target == mode)))

    def edges(node: Any) -> list[tuple[Any, float, int, str, float]]:
        out = lay.get(node)
        if out is not None:
            return out
        if scalar:
            states, mode = node
            out = []
            for fn, target, same in by_mode.get(mode, ()):
                out += [((d, target), mg, same, target, a) for a, mg, d in fn(*states)]
        else:
            mode = node[1]
            out = [(child, mg, int(tr.target == mode), tr.target, alpha)
                   for tr, alpha, mg, child in plain(node)]
        lay[node] = out
        return out

    return edges


def brute_force_max_min_margin(system: TransferSystem, length: int,
                               tol: Tolerance = DEFAULT_TOLERANCE) -> tuple[float, ...]:
    """Reference for tests: the leximin-best sorted margins over *every*
    sequence of candidate actions of the given length (exponential; small
    systems only), enumerated without the dynamic programme.
    Its first entry is the best smallest margin.  Returns ``()`` when no
    sequence of that length orients the part."""
    best: tuple[float, ...] | None = None
    monotone = system.is_monotone
    edges = _edges_fn(system, tol)

    def rec(node: Any, depth: int, val: tuple[float, ...]) -> None:
        nonlocal best
        if depth == length:
            if _is_goal(node, monotone) and (best is None or val > best):
                best = val
            return
        for _tr, _alpha, mg, child in edges(node):
            rec(child, depth + 1, tuple(sorted((*val, mg))))

    for node in (_interval_start_nodes(system) if monotone else _start_nodes(system)):
        rec(node, 1, ())
    return best if best is not None else ()
