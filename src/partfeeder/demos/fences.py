"""Demo section: the fence design to build for the example part (spec ch. 3)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

__all__ = ["demo_section"]


def _layout_figure(part: Any, design: Any, data: dict[str, Any], base: Path,
                   cut: bool = False) -> list[str]:
    """Overhead view of the belt with three pymunk traversals (spec Fig. 3.1),
    when the layout, physics and render modules are installed; with ``cut``
    also the layout as DXF (``base.dxf``, to cut the fences) and an animated
    GIF of the first traversal (``base-traversal.gif``)."""
    try:
        from partfeeder.feeders.fences.design import belt_layout, physical_traversals
        from partfeeder.render.fences import plot_layout
    except ImportError:  # pragma: no cover
        return []
    layout = belt_layout(design, data.get("belt_width"))
    if layout is None:  # pragma: no cover
        return []
    try:
        runs = [r.poses for r in physical_traversals(design, layout)]
    except ImportError:  # pragma: no cover - pymunk is an optional extra
        runs = []
    paths = plot_layout(part, layout, runs, base,
                        title=f"{part.name}: {design.length} fences, μ = "
                              f"{design.model.friction:g}")
    if cut:
        from partfeeder.io.layout_dxf import write_layout_dxf
        from partfeeder.render.fences import animate_traversal

        paths.append(write_layout_dxf(layout, base.with_name(base.name + ".dxf"),
                                      units=part.units))
        if runs:
            paths.append(animate_traversal(part, layout, runs[0],
                                           base.with_name(base.name + "-traversal.gif")))
    return [Path(p).name for p in paths]


def _margins(design: Any) -> str:
    return ", ".join(f"{math.degrees(f.margin):.2f}°" for f in design.fences[1:]) or "—"


def demo_section(out: Path) -> Any:
    """The fence design to build for the example part, frictionless and with
    friction 0.3 (:func:`partfeeder.feeders.fences.tradeoff.design_to_build`:
    margin floor, practical angles, compact belt, checked on the pymunk belt
    before it is printed), and the spec's shortest design for comparison,
    each verified in its exact model, with its trade-off and physics figures
    and the layout drawing."""
    from partfeeder.demo import Section
    from partfeeder.feeders.fences.tradeoff import design_to_build, practical_model
    from partfeeder.io.parts import example_part

    part = example_part()
    lines: list[str] = []
    files: list[str] = []
    data: dict[str, Any] = {}
    ok = True
    cases = ((0.0, False, "fence-design", "mu=0, design to build"),
             (0.3, False, "fence-design-friction", "mu=0.3, design to build"),
             (0.0, True, "fence-design-shortest", "mu=0, shortest (spec 3.3)"))
    for mu, shortest, name, label in cases:
        model = practical_model(mu, **({"min_angle": 0.0, "max_angle": math.pi / 2}  # type: ignore[arg-type]
                                       if shortest else {}))
        design, sim, d, rec = design_to_build(part, model, shortest=shortest,
                                              physics_trials=12, seed=0)
        (out / f"{name}.json").write_text(json.dumps(d, indent=2))
        files.append(f"{name}.json")
        data[name.replace("-", "_")] = d
        ok &= sim.verified and (shortest or rec.recommended)
        fences = ", ".join(f"{f.side} {math.degrees(f.angle):.1f}°" for f in design.fences)
        lines.append(f"{label}: {design.length} fences ({fences}); margins {_margins(design)}; "
                     f"final orientation {math.degrees(design.final_orientation):.1f}°; "
                     f"verified from {len(sim.initial)} initial orientations: {sim.verified}")
        lines.append(f"{label}: belt {d['belt_width']:.0f} x {d['belt_length']:.0f} {part.units} "
                     f"({d['belt_width_diameters']:.1f} x {d['belt_length_diameters']:.1f} part "
                     "diameters)")
        if rec.physics is not None:
            lines.append(f"{label}: physics {rec.physics.sentence()}"
                         + ("" if rec.physics.passed else " — FAILS"))
        lines += [f"{label}: note: {n}" for n in rec.notes]
        files += _layout_figure(part, design, d, out / f"{name}-layout",
                                cut=name == "fence-design")
    return Section("Conveyor fence design (spec ch. 3)", lines, files, data, ok)
