"""Demo section: the example part's planar plans run in pymunk
(docs/validation.md)."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["demo_section"]


def demo_section(out: Any) -> Any:
    """Demo: the example part's push, squeeze, push-grasp and pull plans run
    in pymunk (10 seeded runs each; ``validate DESIGN.json --physics``)."""
    import json
    from pathlib import Path

    from partfeeder.demo import Section
    from partfeeder.feeders.finger import MODEL as FINGER
    from partfeeder.feeders.finger import plan_pull, pull_plan_json
    from partfeeder.feeders.gripper import plan_grasp, squeeze_plan_json
    from partfeeder.feeders.jaw import MODEL as JAW
    from partfeeder.feeders.jaw import plan_push, push_plan_json
    from partfeeder.io.parts import example_part
    from partfeeder.validation.physics import run_physics

    part = example_part()
    designs = {
        "push": push_plan_json(plan_push(part), True, JAW),
        "squeeze": squeeze_plan_json(plan_grasp(part, "squeeze"), True),
        "push-grasp": squeeze_plan_json(plan_grasp(part, "push-grasp"), True),
        "pull": pull_plan_json(plan_pull(part), True, FINGER),
    }
    lines, data = [], {}
    for name, d in designs.items():
        res = run_physics(d, 10, seed=0)
        lo, hi = res.interval
        mm = d.get("min_margin")
        lines.append(f"{name} plan ({len(d['reorientations']) + 1} actions, smallest margin "
                     f"{math.degrees(mm):.2f}°): {res.successes}/{res.trials} pymunk runs end in "  # type: ignore[arg-type]
                     f"the predicted orientation (95% Wilson {lo:.0%}-{hi:.0%})")
        data[name.replace("-", "_")] = res.to_dict()
    (Path(out) / "planar-physics.json").write_text(json.dumps(data, indent=2))
    lines.append("where physics and the model disagree and why: docs/validation.md")
    return Section("Planar plans in physics (pymunk)", lines, ["planar-physics.json"], data, True)
