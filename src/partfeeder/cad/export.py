"""What ``--out`` writes for the workshop: a STEP assembly (with the ``cad``
extra) and a dimensioned drawing (PDF and SVG, always) of a fence belt, a
trap insert or a plate cascade.

Each function returns the files written and, when Open CASCADE is missing,
a note saying how to install it instead of the STEP file.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from partfeeder.io.step import CAD_INSTALL_HINT, have_occ

if TYPE_CHECKING:  # pragma: no cover
    from partfeeder.feeders.fences.layout import BeltLayout

__all__ = ["write_fence_cad", "write_trap_cad", "write_plates_cad", "CadFiles"]


class CadFiles(list[Path]):
    """The files written, with ``note`` set when the STEP file was skipped."""

    note: str | None = None


def _fmt(v: float) -> str:
    return f"{v:g}"


def write_fence_cad(
    out: Path,
    layout: BeltLayout,
    *,
    part_name: str,
    units: str,
    friction: float = 0.0,
    model: str = "",
    stem: str = "fence-belt",
) -> CadFiles:
    """``<stem>.step`` (belt, rails and every fence as a solid with its mounting
    tab) and ``<stem>-drawing.pdf/.svg``."""
    from partfeeder.cad.solids import fence_hardware, fence_solids
    from partfeeder.render.drawings import fence_drawing

    hw = fence_hardware(layout)
    files = CadFiles()
    if have_occ():
        from partfeeder.io.step import write_step

        files.append(write_step(fence_solids(layout, hw), out / f"{stem}.step", units=units))
    else:
        files.note = CAD_INSTALL_HINT
    files += fence_drawing(layout, out / f"{stem}-drawing", part_name=part_name, units=units,
                           hardware=hw, parameters=[("friction", _fmt(friction))], model=model)
    return files


def write_trap_cad(
    out: Path,
    design: Any,
    *,
    units: str,
    model: str = "",
    track_thickness: float | None = None,
) -> CadFiles:
    """``trap-<kind>.step`` (the track insert with its cut-out, and the railing)
    and ``trap-<kind>-drawing.pdf/.svg`` for a
    :class:`~partfeeder.traps.design.TrapDesign`."""
    from partfeeder.cad.solids import trap_solids
    from partfeeder.render.drawings import trap_drawing

    W = float(design.trap.track_width)
    t = 0.1 * W if track_thickness is None else float(track_thickness)
    stem = f"trap-{design.kind}"
    files = CadFiles()
    if have_occ():
        from partfeeder.io.step import write_step

        files.append(write_step(trap_solids(design.trap, track_thickness=t,
                                            railing_height=0.5 * W),
                                out / f"{stem}.step", units=units))
    else:
        files.note = CAD_INSTALL_HINT
    params = {k: float(v) for k, v in design.parameters.items()
              if isinstance(v, int | float)}
    files += trap_drawing(design.trap, out / f"{stem}-drawing", part_name=design.part.name,
                          units=units, kind=design.kind, parameters=params,
                          track_thickness=t, model=model)
    return files


def write_plates_cad(
    out: Path,
    data: dict[str, Any],
    *,
    part_diameter: float,
    model: str = "",
    stem: str = "plates",
) -> CadFiles:
    """``<stem>.step`` (every plate with its curved tip and its fences) and
    ``<stem>-drawing.pdf/.svg`` from a plate design's JSON."""
    from partfeeder.cad.solids import plate_solids
    from partfeeder.render.drawings import plates_drawing

    units = str(data.get("part", {}).get("units") or data.get("part_mesh", {}).get("units")
                or "mm")
    name = str(data.get("part_mesh", {}).get("name") or data.get("part", {}).get("name")
               or "part")
    th = 0.05 * part_diameter
    fh = 0.5 * part_diameter
    files = CadFiles()
    if have_occ():
        from partfeeder.io.step import write_step

        files.append(write_step(plate_solids(data["plates"], thickness=th, fence_height=fh),
                                out / f"{stem}.step", units=units))
    else:
        files.note = CAD_INSTALL_HINT
    files += plates_drawing(data["plates"], out / f"{stem}-drawing", part_name=name,
                            units=units, thickness=th, fence_height=fh, model=model)
    return files


def demo_section(out: Path) -> Any:
    """Demo: the example bracket's fence belt and gap-trap insert as STEP
    assemblies (with the ``cad`` extra) and dimensioned drawings."""
    from partfeeder.demo import Section
    from partfeeder.feeders.fences.design import belt_layout, design_fences, verify_design
    from partfeeder.io.parts import example_part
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
