"""Conveyor fence designs (spec chapter 3).

``model`` (the transfer system, reorientations, friction), ``design`` (plans
to fences, JSON, re-simulation), ``layout`` (belt layout, by the layout
module), ``demo`` (the demo section).
"""

from partfeeder.feeders.fences.design import (
    FenceDesign,
    design_fences,
    fence_design_json,
    fences_from_plan,
    resimulate,
    verify_design,
)
from partfeeder.feeders.fences.model import (
    MEASURED_EXIT_ANGLES,
    SIDES,
    FenceModel,
    fence_angle,
    fence_functions,
    fence_system,
    reorientation,
    side_offset,
)

__all__ = [
    "FenceDesign",
    "design_fences",
    "fence_design_json",
    "fences_from_plan",
    "resimulate",
    "verify_design",
    "SIDES",
    "MEASURED_EXIT_ANGLES",
    "FenceModel",
    "fence_angle",
    "fence_functions",
    "fence_system",
    "reorientation",
    "side_offset",
]
