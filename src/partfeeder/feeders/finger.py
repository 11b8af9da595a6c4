"""Pull plans for the inside-out pulling finger (spec chapter 4).

The finger is a transfer system for the generic planner (spec Theorem 3.5,
:mod:`partfeeder.planning`): the states are the stable vertices
``v_1..v_m`` in counter-clockwise order along the rim, there is one mode
(``"pull"``), and an action is a pull direction ``theta`` measured
counter-clockwise from the current pull direction (docs/formats.md).  Every
direction is admissible; the transition interval is ``(0, 2*pi)``, cut at the
current pull direction, which never separates two steps of any pull function
(it lies inside every vertex's self-mapping interval ``(l_v(v), r_v(v))``).

Pull functions of different vertices are not shifts of one another (spec
4.5), so :class:`PullResponse` is table based: for every state it stores the
exact steps of ``varpi_v`` (:func:`partfeeder.mechanics.pull.pull_function`)
in lifted form, ``G(s, theta) = s + lifted``, with ``G(s + m, a) = G(s, a) +
m`` and ``G(s, a + 2*pi) = G(s, a) + w*m`` (``w = 1`` without symmetry).

* Convex (in general: monotonic) parts: Theorem 4.5 says the set of pull
  functions is monotonic; :func:`partfeeder.mechanics.pull.check_monotonicity`
  checks it on the part at hand, and :func:`planning.find_plan` (the
  interval BFS, :func:`planning.shortest_plan`) returns a shortest pull plan
  (spec 4.3, Theorem 4.7).
* Non-monotonic parts (spec 4.4): :func:`planning.exhaustive_plan`, a
  breadth-first search over sets of stable vertices with one candidate
  direction per distinct transfer map (exact breakpoints), bounded by
  ``max_nodes`` sets; it returns a shortest plan.  When no plan exists,
  :func:`feedability` says which stable vertices can never be brought
  together, from the pair graph of the transfer maps (a set can be collapsed
  only if every pair in it can).
* Parts with ``q``-fold rotational symmetry about the centre of mass are
  planned on the quotient (``m / q`` states, winding ``w = q``) and oriented
  up to symmetry; the interval planner tries every lift of a target state per
  turn of the pull direction (:func:`planning.winding_of`), so monotonic
  symmetric parts use it too (:func:`planning.find_plan`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from partfeeder.angles import TWO_PI
from partfeeder.errors import NoDesignExists
from partfeeder.geometry.part import Part
from partfeeder.mechanics.pull import (
    Monotonicity,
    PullFunction,
    PullModel,
    check_monotonicity,
    pull_functions,
    pull_model,
)
from partfeeder.planning import (
    Plan,
    TransferSystem,
    Transition,
    candidate_actions,
    exhaustive_plan,
    find_plan,
)
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "PullResponse",
    "Feedability",
    "PullPlan",
    "finger_system",
    "feedability",
    "plan_pull",
    "simple_pull_plan",
    "lemma_4_6_length",
    "verify",
    "vertex_names",
    "pull_steps",
    "pull_plan_json",
    "resimulate",
    "SCHEMA",
    "MODEL",
    "DEFAULT_MAX_NODES",
]

SCHEMA = "partfeeder/pull-plan@1"
MODEL = ("quasi-static inside-out pulling by a frictionless point finger, friction "
         "concentrated at the centre of mass (spec 4.1)")
#: default effort bound of the exhaustive search (sets of stable vertices visited)
DEFAULT_MAX_NODES = 200_000


@dataclass(frozen=True)
class PullResponse:
    """Table-based :class:`~partfeeder.planning.Response` of the finger.

    Attributes
    ----------
    cuts : tuple of (K_s + 1,) arrays
        Step boundaries of ``varpi_{v_s}`` in ``[0, 2*pi]`` per state.
    delta : tuple of (K_s,) arrays
        Lifted image minus ``s`` on each step, in ``[0, w*m]``.
    m : int
        Number of states (on the quotient, for a symmetric part).
    winding : int
        ``G(s, theta + 2*pi) = G(s, theta) + winding * m``.
    monotone : bool
        Non-decreasing in both arguments (checked, spec Theorem 4.5).
    """

    cuts: tuple[NDArray[np.float64], ...]
    delta: tuple[NDArray[np.int64], ...]
    m: int
    winding: int
    monotone: bool
    # flattened tables for vectorised look-ups (derived in __post_init__)
    _off: NDArray[np.int64] = field(init=False, repr=False, compare=False)
    _starts: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    _ends: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    _flat: NDArray[np.int64] = field(init=False, repr=False, compare=False)
    _skey: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    _dkey: NDArray[np.int64] = field(init=False, repr=False, compare=False)

    @classmethod
    def of(cls, functions: tuple[PullFunction, ...], m: int, winding: int,
           monotone: bool) -> PullResponse:
        """From the pull functions of the first ``m`` stable vertices (their
        ``lifted`` values are in units of the full set of ``m * winding``)."""
        fs = functions[:m]
        return cls(tuple(np.asarray(f.cuts) for f in fs),
                   tuple(np.asarray(f.lifted, dtype=np.int64) for f in fs), m, winding, monotone)

    def __post_init__(self) -> None:
        K = [len(d) for d in self.delta]
        span = self.m * self.winding
        derived = {
            "_off": np.concatenate([[0], np.cumsum(K)]).astype(np.int64),
            "_starts": np.concatenate([c[:-1] for c in self.cuts]),
            "_ends": np.concatenate([c[1:] for c in self.cuts]),
            "_flat": np.concatenate(self.delta).astype(np.int64),
            # row r of the tables lives in [4*pi*r, 4*pi*r + 2*pi) resp. [(span+2)*r, ...)
            "_skey": np.concatenate([c[:-1] + 2 * TWO_PI * r for r, c in enumerate(self.cuts)]),
            "_dkey": np.concatenate([d + (span + 2) * r for r, d in enumerate(self.delta)]),
        }
        for k, v in derived.items():
            object.__setattr__(self, k, v)

    @property
    def span(self) -> int:
        """Lifted increase of the image over one turn of the pull direction."""
        return self.m * self.winding

    def lifted(self, states: ArrayLike, alphas: ArrayLike) -> NDArray[np.int64]:
        s = np.asarray(states, dtype=np.int64)
        a = np.asarray(alphas, dtype=np.float64)
        s, a = np.broadcast_arrays(s, a)
        r = np.mod(s, self.m)
        k = np.floor(a / TWO_PI)
        phi = a - k * TWO_PI
        off = self._off
        j = np.searchsorted(self._skey, phi + 2 * TWO_PI * r, side="right") - 1
        j = np.clip(j, off[r], off[r + 1] - 1)
        return (s + self._flat[j] + self.span * k.astype(np.int64)).astype(np.int64)

    def preimage(
        self, states: ArrayLike, lo_targets: ArrayLike, hi_targets: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        if not self.monotone:
            raise ValueError("preimage is defined for a monotonic pull response only")
        s = np.asarray(states, dtype=np.int64)
        lo = np.asarray(lo_targets, dtype=np.int64)
        hi = np.asarray(hi_targets, dtype=np.int64)
        s, lo, hi = np.broadcast_arrays(s, lo, hi)
        r = np.mod(s, self.m)
        M = self.span
        off = self._off
        dkey = self._dkey
        # a: first direction with G >= lo
        q = lo - s
        ka = -np.floor_divide(-q, M) - 1  # ceil(q / M) - 1
        qa = q - M * ka  # in (0, M]
        ja = np.searchsorted(dkey, qa + (M + 2) * r, side="left")
        ja = np.clip(ja, off[r], off[r + 1] - 1)
        a = self._starts[ja] + TWO_PI * ka
        # b: last direction with G <= hi
        q = hi - s
        kb = np.floor_divide(q, M)
        qb = q - M * kb  # in [0, M)
        jb = np.searchsorted(dkey, qb + (M + 2) * r, side="right") - 1
        jb = np.clip(jb, off[r], off[r + 1] - 1)
        b = self._ends[jb] + TWO_PI * kb
        return a.astype(np.float64), b.astype(np.float64)

    def breakpoints(self, state: int) -> NDArray[np.float64]:
        return np.asarray(self.cuts[int(state) % self.m][1:-1])


# ------------------------------------------------------------- system
def finger_system(
    part: Part | PullModel, tol: Tolerance = DEFAULT_TOLERANCE
) -> tuple[TransferSystem, PullModel, tuple[PullFunction, ...], Monotonicity]:
    """The pulling finger as a transfer system on the stable vertices.

    Returns the system, the model, the pull functions of all stable vertices
    and the numerical check of Theorem 4.5.  ``system.positions`` are the rim
    coordinates of the states times ``2*pi`` (the order the planner uses);
    orientations for people are ``model.sigma``.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> sys_, mdl, fs, mono = finger_system(Part.from_vertices([[0, 0], [4, 0], [1, 2]]))
    >>> sys_.m, sys_.is_monotone, mono.monotone
    (3, True, True)
    >>> sys_.apply([0, 1, 2], "pull", 3.0).tolist()
    [1, 2, 1]
    """
    model = part if isinstance(part, PullModel) else pull_model(part, tol)
    fs = pull_functions(model)
    mono = check_monotonicity(model, fs)
    q = model.symmetry if model.m % model.symmetry == 0 else 1
    mq = model.m // q
    resp = PullResponse.of(fs, mq, q, mono.monotone)
    system = TransferSystem(
        positions=TWO_PI * np.asarray(model.stable_t[:mq]),
        circumference=TWO_PI,
        modes=("pull",),
        responses={"pull": resp},
        transitions=(Transition("pull", "pull", 0.0, TWO_PI),),
        symmetry=q,
        name="pull",
    )
    return system, model, fs, mono


# --------------------------------------------------------- feedability
@dataclass(frozen=True)
class Feedability:
    """Whether the stable vertices can all be brought together (spec 4.4).

    Attributes
    ----------
    feedable : bool
        Every pair of states can be collapsed by some sequence of pulls;
        then (and only then) a pull plan exists.
    separated : tuple of (int, int)
        Pairs of states (quotient indices) that no sequence of pulls brings
        together.
    reachable : tuple of tuple of int
        For every state, the states some sequence of pulls leads it to.
    maps : int
        Number of distinct transfer maps (candidate pull directions) used.
    """

    feedable: bool
    separated: tuple[tuple[int, int], ...]
    reachable: tuple[tuple[int, ...], ...]
    maps: int

    def reason(self, names: list[str]) -> str:
        """The reason in words, naming states by ``names``."""
        if self.feedable:
            return "every pair of stable vertices can be brought together"
        a, b = self.separated[0]
        ra = ", ".join(names[i] for i in self.reachable[a])
        rb = ", ".join(names[i] for i in self.reachable[b])
        more = f" ({len(self.separated)} such pairs)" if len(self.separated) > 1 else ""
        return (f"stable vertices {names[a]} and {names[b]} can never be brought together{more}: "
                f"from {names[a]} pulls only reach {{{ra}}}, from {names[b]} only {{{rb}}}, "
                f"and no pull direction maps both to one vertex")


def feedability(system: TransferSystem, tol: Tolerance = DEFAULT_TOLERANCE) -> Feedability:
    """Which stable vertices can never be brought together (spec 4.4, Fig. 4.10(b)).

    Exact: one pull direction per distinct transfer map
    (:func:`planning.candidate_actions`), then a backward search on the graph
    of unordered pairs of states: a pair can be collapsed iff some map sends it
    to a single state or to a pair that can.  A plan orients the part iff every
    pair can be collapsed (the maps are then applied pair by pair).  O(m^2)
    pairs times the number of maps.
    """
    m = system.m
    tr = system.transitions[0]
    maps = np.array([img for _a, img in candidate_actions(system, tr, tol)], dtype=np.int64)
    if m == 1:
        return Feedability(True, (), ((0,),), len(maps))
    reach = []
    for s in range(m):
        seen = {s}
        frontier = [s]
        while frontier:
            nxt = set(int(x) for x in maps[:, frontier].ravel()) - seen
            seen |= nxt
            frontier = sorted(nxt)
        reach.append(tuple(sorted(seen)))
    ii, jj = np.triu_indices(m, 1)
    pid = -np.ones((m, m), dtype=np.int64)
    pid[ii, jj] = np.arange(len(ii))
    pid[jj, ii] = np.arange(len(ii))
    good = np.zeros(len(ii), dtype=bool)
    a = maps[:, ii]
    b = maps[:, jj]
    same = a == b
    good |= np.any(same, axis=0)
    tgt = pid[a, b]  # (maps, pairs), -1 where collapsed
    changed = True
    while changed:
        ok = np.any((tgt >= 0) & good[np.maximum(tgt, 0)], axis=0) | good
        changed = bool(np.any(ok != good))
        good = ok
    sep = tuple((int(ii[k]), int(jj[k])) for k in np.flatnonzero(~good))
    return Feedability(len(sep) == 0, sep, tuple(reach), len(maps))


# ---------------------------------------------------------------- plans
@dataclass(frozen=True)
class PullPlan:
    """A pull plan with its part, model and the planner that found it."""

    part: Part
    model: PullModel
    functions: tuple[PullFunction, ...]
    plan: Plan
    monotonicity: Monotonicity
    planner: str

    @property
    def symmetry(self) -> int:
        return int(self.plan.system.symmetry)

    @property
    def period(self) -> float:
        """Period (radians) up to which the part is oriented: ``2*pi / q``."""
        return TWO_PI / self.symmetry

    @property
    def reorientations(self) -> list[float]:
        """The ``k - 1`` pull directions, ccw from the current pull direction, in ``(0, 2*pi)``."""
        return self.plan.reorientations

    @property
    def final_state(self) -> int:
        return int(self.plan.final_state)

    @property
    def final_vertex(self) -> NDArray[np.float64]:
        """Coordinates (part frame) of the stable vertex every run ends at."""
        return np.asarray(self.model.stable_points[self.final_state])

    @property
    def final_orientation(self) -> float:
        """``sigma`` of the final vertex: the part frame's direction of the
        final pull, in ``[0, 2*pi)``."""
        return float(self.model.sigma[self.final_state])


def plan_pull(
    part: Part, tol: Tolerance = DEFAULT_TOLERANCE, max_nodes: int = DEFAULT_MAX_NODES
) -> PullPlan:
    """A shortest pull plan that orients ``part`` (up to symmetry), spec 4.3-4.4.

    Monotonic parts (every convex part, Theorem 4.5 -- checked), symmetric
    ones included, use :func:`planning.find_plan` (the interval BFS,
    :func:`planning.shortest_plan`); others use
    :func:`planning.exhaustive_plan` over at most ``max_nodes`` sets of
    stable vertices.

    Raises
    ------
    NoDesignExists
        No pull plan exists; the message gives the reason (which stable
        vertices can never be brought together).  Also when the exhaustive
        search exceeds ``max_nodes`` (the message says so).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> pp = plan_pull(Part.from_vertices([[0, 0], [4, 0], [1, 2]]))
    >>> pp.plan.length, pp.planner, pp.final_vertex.tolist()
    (3, 'shortest_plan', [4.0, 0.0])
    """
    system, model, fs, mono = finger_system(part, tol)
    try:
        if mono.monotone:
            plan = find_plan(system, "bfs", tol)
            planner = "shortest_plan"
        else:
            plan = exhaustive_plan(system, tol, max_nodes=max_nodes)
            planner = "exhaustive_plan"
    except NoDesignExists as exc:
        if "exceeded" in str(exc):
            raise NoDesignExists(
                f"part {part.name!r}: pull-plan search gave up after {max_nodes} sets of stable "
                f"vertices (non-monotonic pull functions: {mono.witness})") from exc
        fe = feedability(system, tol)
        names = vertex_names(model)
        why = fe.reason(names) if not fe.feedable else str(exc)
        raise NoDesignExists(f"part {part.name!r} cannot be fed by pulling: {why}") from exc
    return PullPlan(part, model, fs, plan, mono, planner)


def vertex_names(model: PullModel) -> list[str]:
    """``"v1 (x, y)"`` labels of the stable vertices, for messages and tables."""
    return [f"v{i + 1} ({p[0]:.4g}, {p[1]:.4g})" for i, p in enumerate(model.stable_points)]


def simple_pull_plan(model: PullModel, functions: tuple[PullFunction, ...]) -> list[float] | None:
    """The simple plan of spec Lemma 4.6, or ``None`` where it does not apply.

    With ``lambda = max_i r_{v_i}(v_i)`` attained at a unique vertex ``v*``,
    pull ``m - 1`` times in a direction in ``(max_{i != *} r_{v_i}(v_i),
    lambda)`` (the midpoint), after the first pull.
    """
    r = np.array([f.right_keep for f in functions])
    if len(r) == 1:
        return []
    order = np.argsort(r)
    lam, second = float(r[order[-1]]), float(r[order[-2]])
    if lam - second <= 2 * DEFAULT_TOLERANCE.margin:
        return None
    return [0.5 * (lam + second)] * (len(r) - 1)


def lemma_4_6_length(pp: PullPlan) -> int | None:
    """Pulls of Lemma 4.6's simple plan (first pull + ``m - 1``), checked in the
    discrete model to orient the part; ``None`` where the lemma does not apply
    (non-monotonic or symmetric part, or ``max r_v(v)`` not unique)."""
    if pp.symmetry > 1 or not pp.monotonicity.monotone:
        return None
    simple = simple_pull_plan(pp.model, pp.functions)
    if simple is None:
        return None
    system = pp.plan.system
    states = np.arange(system.m)
    for th in simple:
        states = np.unique(system.apply(states, "pull", th))
    return 1 + len(simple) if states.size == 1 else None


# ------------------------------------------------------------ reporting
def pull_steps(pp: PullPlan) -> list[dict[str, Any]]:
    """Per-step detail: direction, admissible open interval, margin, possible
    stable vertices after the step (coordinates)."""
    pts = pp.model.stable_points
    out: list[dict[str, Any]] = []
    for k, st in enumerate(pp.plan.steps):
        out.append({
            "step": k + 1,
            "reorientation": st.reorientation,
            "interval": list(st.interval) if st.interval else None,
            "margin": None if st.reorientation is None else st.margin,
            "possible_vertices": [[float(x) for x in pts[i]] for i in st.possible],
            "possible_orientations": [float(pp.model.sigma[i]) for i in st.possible],
        })
    return out


def pull_plan_json(pp: PullPlan, verified: bool, model: str = MODEL) -> dict[str, Any]:
    """The ``partfeeder/pull-plan@1`` object (docs/formats.md; see ``docs/pull.md``).

    ``stable_vertices`` are in counter-clockwise rim order and
    ``vertex_orientations`` gives each one's ``sigma_i`` (the pull direction,
    part frame, while the finger holds ``v_i``); ``stable_orientations`` are
    the same angles sorted (docs/formats.md); ``final_orientation`` is the
    ``sigma`` of ``final_vertex``; ``reorientations`` are in ``(0, 2*pi)``,
    counter-clockwise from the current pull direction.
    """
    from partfeeder.io.design_json import common_fields

    d = common_fields(SCHEMA, pp.part, pp.model.sigma, pp.period, pp.final_orientation,
                      verified, model)
    d.update({
        "stable_vertices": [[float(x), float(y)] for x, y in pp.model.stable_points],
        "vertex_orientations": [float(a) for a in pp.model.sigma],
        "reorientations": pp.reorientations,
        "final_vertex": [float(x) for x in pp.final_vertex],
        "pulls": pp.plan.length,
        "symmetry_order": pp.symmetry,
        "oriented_up_to_symmetry": pp.symmetry > 1,
        "monotone": pp.monotonicity.monotone,
        "monotonicity_witness": pp.monotonicity.witness,
        "planner": pp.planner,
        "lemma_4_6_pulls": lemma_4_6_length(pp),
        "steps": pull_steps(pp),
        "min_margin": pp.plan.min_margin if pp.plan.length > 1 else None,
    })
    return d


def verify(pp: PullPlan, n_random: int = 32, seed: int = 0) -> Any:
    """Simulate the plan (exact model, :mod:`partfeeder.simulation.pull`)."""
    from partfeeder.simulation.pull import simulate_pull_plan

    vi = int(pp.model.stable[pp.final_state])
    return simulate_pull_plan(pp.part, pp.reorientations, vi, period=pp.period,
                              n_random=n_random, seed=seed)


def resimulate(data: dict[str, Any], n_random: int = 1000, seed: int = 0) -> dict[str, Any]:
    """Re-run a saved pull plan in the exact model (``partfeeder simulate``)."""
    from partfeeder.errors import InvalidDesign
    from partfeeder.io.design_json import part_from_design
    from partfeeder.simulation.pull import simulate_pull_plan

    part = part_from_design(data)
    try:
        reo = [float(a) for a in data["reorientations"]]
        period = float(data["period"])
        fv = np.asarray(data["final_vertex"], dtype=np.float64).reshape(2)
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidDesign(f"pull plan is missing or has a bad field: {exc}") from exc
    v = np.asarray(part.vertices)
    dist = np.hypot(*(v - fv).T)
    j = int(np.argmin(dist))
    if dist[j] > 10 * DEFAULT_TOLERANCE.length * part.scale:
        raise InvalidDesign("pull plan's final_vertex is not a vertex of its part")
    sim = simulate_pull_plan(part, reo, j, period=period, n_random=n_random, seed=seed)
    c = np.asarray(part.center_of_mass)
    ang = [float(math.atan2(*(v[k] - c)[::-1]) % TWO_PI) for k in sim.final]
    return {
        "schema": "partfeeder/simulation@1",
        "design_schema": SCHEMA,
        "model": MODEL,
        "initial_points": sim.points.tolist(),
        "initial_directions": sim.directions.tolist(),
        "final_vertices": [[float(x) for x in v[k]] for k in sim.final],
        "final_orientations": ang,
        "expected_final_vertex": [float(x) for x in fv],
        "expected_final_orientation": float(math.atan2(*(fv - c)[::-1]) % TWO_PI),
        "period": period,
        "success_rate": sim.success_rate,
        "verified": sim.verified,
    }
