"""Demo section: Push plan for a jaw (spec ch. 2)."""

from __future__ import annotations

from partfeeder.demo import Section
from partfeeder.feeders.jaw import MODEL, degrees, plan_push, push_plan_json

__all__ = ["demo_section"]


def demo_section(out):  # type: ignore[no-untyped-def]
    """Demo: push function and shortest push plan of the example part."""
    import json

    from partfeeder.io.parts import example_part
    from partfeeder.simulation.push import simulate_push_plan

    part = example_part()
    pp = plan_push(part)
    sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                             unstable=pp.function.unstable)
    data = push_plan_json(pp, sim.verified, MODEL)
    files = ["push-plan.json"]
    (out / "push-plan.json").write_text(json.dumps(data, indent=2))
    try:
        from partfeeder.render.push import plot_push_function, plot_push_plan

        files += [str(p.name) for p in plot_push_function(part, pp.function, out / "push-function")]
        files += [str(p.name) for p in plot_push_plan(part, pp, out / "push-plan")]
    except ImportError:
        pass
    lines = [
        f"part {part.name!r}: {part.n} vertices, {pp.function.n_stable} stable orientations, "
        f"period {degrees(pp.period):.1f}°",
        f"shortest push plan: {pp.plan.length} pushes, reorientations "
        + ", ".join(f"{degrees(a):.1f}°" for a in pp.reorientations),
        f"final orientation {degrees(pp.final_orientation):.1f}°; verified from "
        f"{len(sim.initial)} initial orientations: {sim.verified}",
    ]
    return Section("Push plan for a jaw (spec ch. 2)", lines, files, {"push_plan": data},
                   sim.verified)
