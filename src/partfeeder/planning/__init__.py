"""The generic planner over discrete monotonic transfer functions (spec
Theorem 3.5), shared by every device: jaw, gripper, fences, finger, plates."""

import dataclasses

from partfeeder.planning.exhaustive import candidate_actions, exhaustive_plan
from partfeeder.planning.graph import EdgeCost, cheapest_plan, graph_plan
from partfeeder.planning.intervals import build_plan, level_search, shortest_plan
from partfeeder.planning.output_sensitive import output_sensitive_plan
from partfeeder.planning.plan import Plan, PlanStep
from partfeeder.planning.robust import SAME_MODE, most_robust_plan, robust_plan
from partfeeder.planning.system import (
    Response,
    ShiftResponse,
    TransferSystem,
    Transition,
    step_table,
    winding_of,
)
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "Plan",
    "PlanStep",
    "Response",
    "ShiftResponse",
    "TransferSystem",
    "Transition",
    "winding_of",
    "shortest_plan",
    "output_sensitive_plan",
    "graph_plan",
    "cheapest_plan",
    "exhaustive_plan",
    "robust_plan",
    "most_robust_plan",
    "SAME_MODE",
    "level_search",
    "candidate_actions",
    "build_plan",
    "find_plan",
    "METHODS",
    "PLANNERS",
]

#: the planners behind :func:`find_plan`
METHODS = ("output-sensitive", "graph", "bfs", "exhaustive")

#: what each planner is, for people (spec section and running time)
PLANNERS = {
    "output-sensitive": "output-sensitive (spec 3.3, O(k m log m))",
    "graph": "reduced graph BFS (spec 3.2, O(m^3))",
    "bfs": "interval BFS (spec 3.3.1, O(k m^2))",
    "exhaustive": "exhaustive search over sets of states",
}


def find_plan(
    system: TransferSystem,
    method: str | None = None,
    tol: Tolerance = DEFAULT_TOLERANCE,
    *,
    robust: bool = False,
    length: int | None = None,
    extra: int = 0,
    min_margin: float = 0.0,
    same_mode: str = "ignore",
    max_same_mode: int | None = None,
    cost: EdgeCost | None = None,
) -> Plan:
    """A plan for any transfer system: the front door to the planners.

    Without options, a shortest plan.  ``robust=True`` asks for the most
    robust plan (leximin margins, :func:`robust_plan`); ``cost`` and
    ``max_same_mode`` for the cheapest plan under quality costs
    (:func:`cheapest_plan`, spec 3.8).

    Parameters
    ----------
    system : TransferSystem
    method : {"output-sensitive", "graph", "bfs", "exhaustive"}, optional
        Default: the output-sensitive algorithm (spec 3.3, O(k m log m)) when
        every response is a :class:`ShiftResponse`; else the interval BFS
        (spec 3.3.1, O(k m^2); responses of any winding, e.g. the pulling
        finger on a symmetric part) when the system is monotonic; else the
        exhaustive search over sets of states.  All return plans of the same
        (shortest) length; the plan's ``planner`` says which one ran.  With
        ``robust`` it finds the shortest length.
    tol : Tolerance
    robust : bool
        The plan of ``length`` actions whose margins are leximin-largest
        (largest smallest margin, then second smallest, ...; spec 3.2's edge
        intervals).  Implied by ``length``, ``extra``, ``min_margin`` and
        ``same_mode``.
    length : int, optional
        Number of actions of the robust plan (default: the shortest plus
        ``extra``); at most :data:`partfeeder.limits.LIMITS` ``.robust_extra``
        more than the shortest.
    extra : int
        Actions more than the shortest (when ``length`` is not given).
    min_margin : float
        Robust plans only: every action keeps at least this margin (radians).
    same_mode : {"ignore", "tie-break", "fewest"}
        Robust plans only: how same-mode successions (consecutive actions of
        one mode) count, :func:`robust_plan`.
    max_same_mode : int, optional
        At most this many consecutive actions of one mode (for fences: a
        cascade on one belt side).
    cost : callable, optional
        Quality cost of an edge, as :func:`cheapest_plan` takes it: the
        minimum-cost plan (Dijkstra, spec 3.8); not with ``robust``.

    Raises
    ------
    NoDesignExists
        If no plan exists (that meets the options).
    InvalidInput
        A robust ``length`` too far above the shortest.
    ValueError
        An unknown ``method`` or ``same_mode``, or ``cost`` with ``robust``.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.feeders.jaw import jaw_system
    >>> jaw = jaw_system(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))
    >>> [find_plan(jaw, method).length for method in METHODS]
    [2, 2, 2, 2]
    >>> find_plan(jaw).planner
    'output-sensitive'
    >>> r = find_plan(jaw, robust=True, extra=1)
    >>> r.length, r.min_margin >= find_plan(jaw).min_margin
    (3, True)
    """
    robust = (robust or length is not None or extra != 0 or min_margin != 0.0
              or same_mode != "ignore")
    if robust and cost is not None:
        raise ValueError("a robust plan takes no edge cost (use min_margin / same_mode)")
    if not robust and (cost is not None or max_same_mode is not None):
        return cheapest_plan(system, cost, max_same_mode=max_same_mode, tol=tol)
    if method is None:
        if system.is_monotone and all(step_table(r) is not None
                                      for r in system.responses.values()):
            method = "output-sensitive"
        elif system.is_monotone:
            method = "bfs"
        else:
            method = "exhaustive"
    planners = {"output-sensitive": output_sensitive_plan, "graph": graph_plan,
                "bfs": shortest_plan, "exhaustive": exhaustive_plan}
    if method not in planners:
        raise ValueError(f"unknown planning method {method!r}; use one of {', '.join(METHODS)}")
    plan = dataclasses.replace(planners[method](system, tol), planner=method)
    if not robust:
        return plan
    from partfeeder.planning.robust import check_robust_length

    k = plan.length + int(extra) if length is None else int(length)
    check_robust_length(k, plan.length)
    return robust_plan(system, k, tol, min_margin=min_margin, same_mode=same_mode,
                       max_same_mode=max_same_mode)
