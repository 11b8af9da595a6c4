"""Demo section: Plates with fences (spec §5.4)."""

from __future__ import annotations

import math
from pathlib import Path

from partfeeder.demo import Section
from partfeeder.feeders.plates import design_plates, plate_design_json, verify_design

__all__ = ["demo_section"]


def demo_section(out: Path):  # type: ignore[no-untyped-def]
    """Demo: jaw plan and plate design of the embedded 3D example part."""
    import json

    from partfeeder.feeders.jaw3d import jaw3d_json, plan_jaw3d, verify_plan
    from partfeeder.io.mesh import example_polyhedron

    part = example_polyhedron("wedge")
    plan = plan_jaw3d(part)
    sj = verify_plan(plan, 1000)
    dj = jaw3d_json(plan, sj.verified, sj.n)
    design = design_plates(part)
    sp = verify_design(design, 1000)
    dp = plate_design_json(design, sp.verified, sp.n, "example_wedge.json (embedded)")
    (out / "jaw3d-plan.json").write_text(json.dumps(dj, indent=2))
    (out / "plate-design.json").write_text(json.dumps(dp, indent=2))
    files = ["jaw3d-plan.json", "plate-design.json"]
    try:
        from partfeeder.render.push3d import plot_jaw_plan, plot_plate_design, plot_resting_poses

        files += [p.name for p in plot_resting_poses(plan.model, out / "resting-poses")]
        files += [p.name for p in plot_jaw_plan(plan, out / "jaw3d-plan")]
        files += [p.name for p in plot_plate_design(design, out / "plate-design")]
    except ImportError:  # pragma: no cover - matplotlib missing
        pass
    m = plan.model
    lines = [
        f"part {part.name!r}: {len(part.hull_vertices)} hull vertices, {part.n_facets} facets, "
        f"{len(m.faces)} stable facets, {len(m.states)} stable orientations on the jaw",
        f"jaw plan ({plan.method}): {plan.length} applications; verified from {sj.n} initial "
        f"orientations: {sj.verified}",
        f"plate design: {len(design.plates)} plates, {design.n_fences} fences; slopes "
        + ", ".join(f"{math.degrees(p.slope):.1f}°" for p in design.plates)
        + f"; verified from {sp.n} initial orientations in spec 5.4's frictionless "
        f"plate model: {sp.verified}",
        "this design is the idealised model's, not one to build: `partfeeder plates "
        "src/partfeeder/data/example_wedge.json` (with MuJoCo) designs with hand-overs "
        "measured in MuJoCo and drops the part through before printing (docs/plates.md: "
        "every plate chosen by 60 seeded drops; 50/50 other drops for this wedge, 8 plates "
        "at most 20.0 D long)",
    ]
    return Section(
        "Polyhedral parts: two-plane jaw and plates with fences (spec ch. 5)",
        lines,
        files,
        {"jaw3d_plan": dj, "plate_design": dp},
        sj.verified and sp.verified,
    )
