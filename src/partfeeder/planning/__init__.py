"""The generic planner over discrete monotonic transfer functions (spec
Theorem 3.5), shared by every device: jaw, gripper, fences, finger, plates."""

import dataclasses

from partfeeder.planning.exhaustive import candidate_actions, exhaustive_plan
from partfeeder.planning.graph import cheapest_plan, graph_plan
from partfeeder.planning.intervals import build_plan, level_search, shortest_plan
from partfeeder.planning.output_sensitive import output_sensitive_plan
from partfeeder.planning.plan import Plan, PlanStep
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
    system: TransferSystem, method: str | None = None, tol: Tolerance = DEFAULT_TOLERANCE
) -> Plan:
    """A shortest plan for any transfer system: the front door to the planners.

    Parameters
    ----------
    system : TransferSystem
    method : {"output-sensitive", "graph", "bfs", "exhaustive"}, optional
        Default: the output-sensitive algorithm (spec 3.3, O(k m log m)) when
        every response is a :class:`ShiftResponse`; else the interval BFS
        (spec 3.3.1, O(k m^2); responses of any winding, e.g. the pulling
        finger on a symmetric part) when the system is monotonic; else the
        exhaustive search over sets of states.  All return plans of the same
        (shortest) length; the plan's ``planner`` says which one ran.
    tol : Tolerance

    Raises
    ------
    NoDesignExists
        If no plan exists.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.feeders.jaw import jaw_system
    >>> jaw = jaw_system(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))
    >>> [find_plan(jaw, method).length for method in METHODS]
    [2, 2, 2, 2]
    >>> find_plan(jaw).planner
    'output-sensitive'
    """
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
    return dataclasses.replace(planners[method](system, tol), planner=method)
