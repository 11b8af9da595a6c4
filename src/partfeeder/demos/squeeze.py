"""Demo section: Squeeze and push-grasp plans (Goldberg 1993)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from partfeeder.demo import Section
from partfeeder.feeders.gripper import KINDS, goldberg_plan, plan_grasp, squeeze_plan_json, verify
from partfeeder.mechanics.squeeze import squeeze_function

__all__ = ["demo_section"]


def demo_section(out: Path) -> Section:
    """Demo: diameter and squeeze functions, shortest squeeze and push-grasp
    plans of the example part, each verified by simulation; writes
    ``squeeze-plan.json``, ``push-grasp-plan.json`` and figures into ``out``."""
    import json

    from partfeeder.demo import Section
    from partfeeder.io.parts import example_part

    out.mkdir(parents=True, exist_ok=True)
    part = example_part()
    lines: list[str] = []
    files: list[str] = []
    data: dict[str, Any] = {}
    ok = True
    S = squeeze_function(part)
    lines.append(f"part {part.name!r}: {S.n_stable} squeeze-stable orientations in [0°, 180°), "
                 f"squeeze period {math.degrees(S.period()):.1f}°")
    for kind in KINDS:
        gp = plan_grasp(part, kind)
        sim = verify(gp)
        ok = ok and sim.verified
        d = squeeze_plan_json(gp, sim.verified)
        name = f"{kind}-plan.json"
        (out / name).write_text(json.dumps(d, indent=2))
        files.append(name)
        data[kind.replace("-", "_") + "_plan"] = d
        greedy = goldberg_plan(part, kind)
        lines.append(
            f"shortest {kind} plan: {gp.plan.length} actions, reorientations "
            + (", ".join(f"{math.degrees(a):.1f}°" for a in gp.reorientations) or "none")
            + f"; final orientation {math.degrees(gp.final_orientation):.1f}° up to "
            f"{math.degrees(gp.period):.1f}°; Goldberg's greedy plan: {greedy.length} actions; "
            f"verified from {len(sim.initial)} initial orientations: {sim.verified}"
        )
    try:
        from partfeeder.render.squeeze import plot_grasp_plan, plot_squeeze_function

        files += [p.name for p in plot_squeeze_function(part, out / "squeeze-function")]
        for kind in KINDS:
            files += [p.name for p in plot_grasp_plan(plan_grasp(part, kind), out / f"{kind}-plan")]
    except ImportError:
        pass
    return Section("Squeeze and push-grasp plans for a parallel-jaw gripper (Goldberg 1993)",
                   lines, files, data, ok)
