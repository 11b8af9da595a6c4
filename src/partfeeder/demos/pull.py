"""Demo section: Pull plans for an inside-out finger (spec ch. 4)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from partfeeder.demo import Section
from partfeeder.errors import NoDesignExists
from partfeeder.feeders.finger import plan_pull, pull_plan_json, verify
from partfeeder.geometry.part import Part

__all__ = ["demo_section"]


def demo_section(out: Path) -> Section:
    """Demo: pull plans for a convex part and for the (non-convex) example part."""
    import json

    from partfeeder.demo import Section
    from partfeeder.io.parts import example_part

    out.mkdir(parents=True, exist_ok=True)
    lines: list[str] = []
    files: list[str] = []
    data: dict[str, Any] = {}
    ok = True
    convex = Part.from_vertices([[0, 0], [5, 0], [6, 2], [2, 4], [0, 3]], name="pentagon")
    for tag, part in (("pull-plan-convex", convex), ("pull-plan", example_part())):
        try:
            pp = plan_pull(part)
        except NoDesignExists as exc:
            lines.append(f"part {part.name!r}: {exc}")
            continue
        sim = verify(pp)
        ok &= sim.verified
        d = pull_plan_json(pp, sim.verified)
        (out / f"{tag}.json").write_text(json.dumps(d, indent=2))
        files.append(f"{tag}.json")
        try:
            from partfeeder.render.pull import plot_pull_model, plot_pull_plan

            files += [p.name for p in plot_pull_model(pp.model, pp.functions, out / f"{tag}-model")]
            files += [p.name for p in plot_pull_plan(pp, out / f"{tag}-steps")]
        except ImportError:  # pragma: no cover
            pass
        data[tag.replace("-", "_")] = d
        lines.append(
            f"part {part.name!r}: {pp.model.m} stable vertices, pull functions "
            f"{'monotonic (Thm 4.5 holds)' if pp.monotonicity.monotone else 'not monotonic'}; "
            f"{pp.plan.length} pulls ({pp.planner}), directions "
            + ", ".join(f"{math.degrees(a):.1f}°" for a in pp.reorientations)
            + f"; final vertex ({pp.final_vertex[0]:.4g}, {pp.final_vertex[1]:.4g}); verified "
            f"from {len(sim.final)} initial configurations: {sim.verified}")
    return Section("Pull plans for an inside-out pulling finger (spec ch. 4)", lines, files, data,
                   ok)
