"""The robust planner moved to :mod:`partfeeder.planning.robust` (it is a
planner: ``partfeeder.planning.find_plan(system, robust=True)``); these names
stay importable from here."""

from partfeeder.planning.robust import (
    brute_force_max_min_margin,
    interval_edges,
    most_robust_plan,
    robust_plan,
    set_cells,
)

__all__ = ["set_cells", "interval_edges", "robust_plan", "most_robust_plan",
           "brute_force_max_min_margin"]
