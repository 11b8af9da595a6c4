"""Demo section: a verified fence design for the example part (spec ch. 3)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

__all__ = ["demo_section"]


def _layout_figure(part: Any, design: Any, data: dict[str, Any], base: Path) -> list[str]:
    """Overhead view of the belt with three pymunk traversals (spec Fig. 3.1),
    when the layout, physics and render modules are installed."""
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
                              f"{design.model.friction:g} (pymunk traversals)")
    return [Path(p).name for p in paths]


def _margins(design: Any) -> str:
    return ", ".join(f"{math.degrees(f.margin):.2f}°" for f in design.fences[1:]) or "—"


def demo_section(out: Path) -> Any:
    """Frictionless and frictional shortest fence designs of the example part,
    and the most robust frictionless design with one more fence (its
    smallest margin against the shortest's: docs/validation.md, physics leaves
    the model within about 0.8° of an unstable equilibrium), each verified in
    its exact model, with the layout drawing when available."""
    from partfeeder.demo import Section
    from partfeeder.feeders.fences.design import design_and_verify
    from partfeeder.feeders.fences.model import FenceModel
    from partfeeder.io.parts import example_part

    part = example_part()
    lines: list[str] = []
    files: list[str] = []
    data: dict[str, Any] = {}
    ok = True
    cases = ((0.0, 0, "fence-design", "mu=0"), (0.3, 0, "fence-design-friction", "mu=0.3"),
             (0.0, 1, "fence-design-robust", "mu=0, most robust, +1 fence"))
    for mu, extra, name, label in cases:
        design, sim, d = design_and_verify(
            part, FenceModel(friction=mu), **({"robust_extra": extra} if extra else {}))
        (out / f"{name}.json").write_text(json.dumps(d, indent=2))
        files.append(f"{name}.json")
        data[name.replace("-", "_")] = d
        ok &= sim.verified
        fences = ", ".join(f"{f.side} {math.degrees(f.angle):.1f}°" for f in design.fences)
        lines.append(f"{label}: {design.length} fences ({fences}); margins {_margins(design)}; "
                     f"final orientation {math.degrees(design.final_orientation):.1f}°; "
                     f"verified from {len(sim.initial)} initial orientations: {sim.verified}")
        if d.get("belt_length") is not None:
            lines.append(f"{label}: belt width {d['belt_width']:.1f}, length "
                         f"{d['belt_length']:.1f} {part.units}")
        files += _layout_figure(part, design, d, out / f"{name}-layout")
    return Section("Conveyor fence design (spec ch. 3)", lines, files, data, ok)
