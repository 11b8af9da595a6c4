"""Demo section: STEP solids and dimensioned drawings of the example bracket's
fence belt and gap-trap insert (docs/cad.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["demo_section"]


def demo_section(out: Path) -> Any:
    """Demo: the example bracket's fence belt and gap-trap insert as STEP
    assemblies (with the ``cad`` extra) and dimensioned drawings."""
    from partfeeder.cad.export import write_fence_cad, write_trap_cad
    from partfeeder.demo import Section
    from partfeeder.feeders.fences.design import belt_layout, design_fences, verify_design
    from partfeeder.io.parts import example_part
    from partfeeder.io.step import CAD_INSTALL_HINT
    from partfeeder.traps.design import design_trap
    from partfeeder.traps.model import MODEL as TRAP_MODEL

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    part = example_part()
    design = design_fences(part)
    ok = bool(verify_design(design).verified)
    layout = belt_layout(design)
    files = write_fence_cad(out, layout, part_name=part.name, units=part.units)
    trap = design_trap(part, "gap")
    files += write_trap_cad(out, trap, units=part.units, model=TRAP_MODEL)
    lines = [
        f"fence belt for {part.name}: {len(layout.fences)} fences on a "
        f"{layout.belt_width:.0f} x {layout.belt_length:.0f} {part.units} belt section",
        f"gap trap insert: gap length {trap.parameters['length']:.1f} {part.units}",
    ]
    steps = [p.name for p in files if p.suffix == ".step"]
    lines.append(f"STEP assemblies: {', '.join(steps)}" if steps else
                 f"no STEP files: {CAD_INSTALL_HINT}")
    return Section("CAD: STEP solids and dimensioned drawings", lines,
                   [p.name for p in files], verified=ok and trap.verified)
