"""``partfeeder fences PART``: conveyor fence designs (spec chapter 3)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.table import Table

from partfeeder.cli.common import (
    FaceOption,
    PlaneOption,
    SolidOption,
    console,
    deg,
    emit_json,
    guarded,
    length,
)

if TYPE_CHECKING:
    from partfeeder.devices.fences import parse_angles, parse_exit_angle

__all__ = ["register", "parse_angles", "parse_exit_angle"]


def __getattr__(name: str) -> Any:
    """``parse_angles`` and ``parse_exit_angle`` of :mod:`partfeeder.devices.fences`,
    imported on first use (pydantic is not needed for ``--help``)."""
    if name in ("parse_angles", "parse_exit_angle"):
        from partfeeder.devices import fences

        return getattr(fences, name)
    raise AttributeError(f"module 'partfeeder.cli.fences' has no attribute {name!r}")


def register(app: typer.Typer) -> None:
    @app.command("fences")
    @guarded
    def fences_cmd(
        part_file: Annotated[Path, typer.Argument(help="Part file: .json, .dxf, .svg or .step")],
        friction: Annotated[float, typer.Option(
            "--friction", help="Coulomb friction mu between part and fences.")] = 0.0,
        angles: Annotated[str | None, typer.Option(
            "--angles", help="Modular fences: the only available angles, degrees, "
            "comma-separated; negative = left fence, positive = right fence (default: any "
            "angle within --min-angle/--max-angle).")] = None,
        alternate: Annotated[bool, typer.Option(
            "--alternate", help="Prefer alternating belt sides (fewest same-side successions, "
            "then fewest fences).")] = False,
        min_angle: Annotated[float | None, typer.Option(
            "--min-angle", help="Smallest |fence angle|, degrees (default 10°, with friction "
            "arctan(mu) + 10°; --shortest: 0).")] = None,
        max_angle: Annotated[float | None, typer.Option(
            "--max-angle", help="Largest |fence angle|, degrees (default 80°; --shortest: "
            "90).")] = None,
        min_margin: Annotated[float, typer.Option(
            "--min-margin", help="Every fence margin at least this, degrees (fences are added "
            "where the shortest design cannot reach it).")] = 2.5,
        shortest: Annotated[bool, typer.Option(
            "--shortest", help="The shortest design (fewest fences, angles 0-90°), as the spec's "
            "algorithm computes it, instead of the design to build.")] = False,
        physics_trials: Annotated[int | None, typer.Option(
            "--physics-trials", help="Pymunk traversals of the laid-out design before it is "
            "printed (default 24; 0: skip the physics check).")] = None,
        seed: Annotated[int, typer.Option("--seed", help="Seed of the physics check.")] = 0,
        max_same_side: Annotated[int | None, typer.Option(
            "--max-same-side", help="At most K consecutive fences on one side (default: no "
            "limit).")] = None,
        belt_width: Annotated[float | None, typer.Option(
            "--belt-width", help="Belt width, in the part's units (default: the narrowest belt "
            "the layout fits on); refused if too small.")] = None,
        algorithm: Annotated[str | None, typer.Option(
            "--algorithm", help="graph | output-sensitive | bfs: the shortest design by this "
            "algorithm (implies --shortest; all give designs of equal length; default: the design "
            "to build).")] = None,
        exit_angle: Annotated[str, typer.Option(
            "--exit-angle", help="Measured direction of the part's edge leaving a fence tip, "
            "degrees ccw from the belt direction (0: the ideal tip): one value, LEFT,RIGHT per "
            "belt side, or 'measured' (the pymunk residual of ideal tractrix tips, which the "
            "layout then builds).")] = "0",
        robust: Annotated[bool, typer.Option(
            "--robust", help="The most robust among the shortest designs (largest smallest "
            "margin).")] = False,
        robust_extra: Annotated[int, typer.Option(
            "--robust-extra", help="Most robust design with K more fences than the shortest "
            "(implies --robust).")] = 0,
        tradeoff_table: Annotated[bool, typer.Option(
            "--tradeoff-table/--no-tradeoff-table", help="Lay out every candidate design "
            "for the trade-off table (default); --no-tradeoff-table: only those the choice "
            "needs (the same design, faster).")] = True,
        out: Annotated[Path | None, typer.Option(
            "--out", help="Also write the JSON, DXF and figures here (default: nothing "
            "written).")] = None,
        json_out: Annotated[bool, typer.Option(
            "--json", help="Print the design as JSON.")] = False,
        chord_tolerance: Annotated[float, typer.Option(
            help="Chord tolerance for arcs in DXF/SVG, in the part's units.")] = 0.05,
        solid: SolidOption = None,
        face: FaceOption = None,
        plane: PlaneOption = "xy",
        speed: Annotated[float | None, typer.Option(
            "--speed", help="Belt speed for the feed rate, part units/s (default: 150 mm/s).")
        ] = None,
        spacing: Annotated[float | None, typer.Option(
            "--spacing", help="Part spacing on the belt, centre to centre, part units "
            "(default: 2 part diameters).")] = None,
    ) -> None:
        """Fence design for a conveyor belt that orients the part up to symmetry: the
        design to build (margins, compact belt, checked in physics) or --shortest."""
        from partfeeder.devices import get_device
        from partfeeder.feeders.fences.design import fences_table_rows
        from partfeeder.feeders.fences.tradeoff import tradeoff_table_rows
        from partfeeder.io.parts import load_part

        dev = get_device("fences")
        opts = dev.parse_options(
            friction=friction, angles=angles, alternate=alternate, min_angle=min_angle,
            max_angle=max_angle, min_margin=min_margin, shortest=shortest,
            physics_trials=physics_trials, seed=seed, max_same_side=max_same_side,
            belt_width=belt_width, algorithm=algorithm, exit_angle=exit_angle, robust=robust,
            robust_extra=robust_extra, speed=speed, spacing=spacing,
            tradeoff_table=tradeoff_table)
        part = load_part(part_file, chord_tolerance=chord_tolerance, solid=solid,
                         face=face, plane=plane)
        d = dev.design(part, opts)
        design, data, ver = d.raw, d.to_json(), d.verification
        rec = d.extras["recommendation"]
        model = opts.fence_model()  # type: ignore[attr-defined]
        shortest = opts.is_shortest  # type: ignore[attr-defined]
        if out is not None:
            _write_outputs(out, part, design, data)
        if json_out:
            emit_json(data)
            return
        console.print(f"[bold]{part.name}[/]: {part.n} vertices, hull {len(part.hull)}, "
                      f"{design.system.m} stable orientations on the belt"
                      + (f" (left {len(data['stable_orientations_left'])}, right "
                         f"{len(data['stable_orientations_right'])})" if friction > 0 else ""))
        if design.system.symmetry > 1:
            console.print(f"transfer functions have period {deg(design.period)} "
                          f"({design.system.symmetry}-fold): oriented up to symmetry")
        kind = ("most robust fence design" + (
            f" (+{robust_extra} over the shortest)" if robust_extra else " of the shortest length")
            if design.robust_extra is not None else "shortest fence design" if shortest
            else f"fence design to build ({rec.chosen.label} on the trade-off)")
        t = Table(title=f"{kind}: {design.length} fences ({design.algorithm})")
        for col, just in (("fence", "right"), ("side", "left"), ("angle", "right"),
                          ("reorientation", "right"), ("margin", "right"),
                          ("possible orientations after", "left")):
            t.add_column(col, justify=just)  # type: ignore[arg-type]
        for row in fences_table_rows(design):
            t.add_row(*row)
        console.print(t)
        if design.length > 1:
            console.print(f"smallest margin {deg(design.plan.min_margin)}")
            from partfeeder.fragile import margin_warning

            if (w := margin_warning(design.plan.min_margin)) is not None:
                console.print(f"[yellow]warning: {w}[/]")
        console.print(f"final orientation {deg(design.final_orientation)} (contact direction of "
                      f"the last fence; up to period {deg(design.period)})")
        if data.get("belt_length") is not None:
            L = part.units
            console.print(f"belt: width {length(data['belt_width'], L)}, length "
                          f"{length(data['belt_length'], L)}, minimum width "
                          f"{length(data['min_belt_width'], L)}")
        console.print(f"verified: {ver.starts} initial orientations (every basin + random) "
                      f"in the model: {data['model']}")
        console.print(f"angles within {deg(model.magnitude_range()[0])}-"
                      f"{deg(model.magnitude_range()[1])}; margin floor {min_margin:g}°; belt "
                      f"{data['belt_width_diameters']:.1f} x {data['belt_length_diameters']:.1f} "
                      "part diameters")
        tt = Table(title="trade-off (pick another with --min-margin, --alternate, --shortest, "
                         "--robust-extra K)")
        for col in ("", "fences", "sides", "smallest margin", "belt width x length", "found as",
                    "pymunk"):
            tt.add_column(col)
        for row in tradeoff_table_rows(rec):
            tt.add_row(*row)
        console.print(tt)
        if rec.physics is not None:
            console.print(("physics: " if rec.recommended else "[bold red]physics: ")
                          + f"{rec.physics.sentence()} of the layout as built, parts entering "
                          f"at random in the entry zone (belt {rec.physics.belt_speed:.0f} "
                          f"{part.units}/s, mu_belt {rec.physics.mu_belt:g}); "
                          + ("passes" if rec.physics.passed else "FAILS"))
        for note in rec.notes:
            console.print(f"note: {note}")
        from partfeeder.throughput import FeedRate

        fr = data["feed_rate"]
        console.print(FeedRate(fr["speed"], fr["spacing"], fr["yield"], fr["basis"])
                      .text(part.units))
        if out is not None:
            console.print(f"JSON and figures written to {out}")


def _write_outputs(out: Path, part, design, data) -> list[Path]:  # type: ignore[no-untyped-def]
    """The JSON, the layout as DXF, an overhead figure with three pymunk
    traversals (spec Fig. 3.1) and a GIF of one (layout, physics and render
    modules; each skipped if not installed)."""
    import json

    from partfeeder.feeders.fences.design import belt_layout, physical_traversals

    out.mkdir(parents=True, exist_ok=True)
    written = [out / "fence-design.json"]
    written[0].write_text(json.dumps(data, indent=2))
    layout = belt_layout(design, data.get("belt_width"))
    if layout is None:  # pragma: no cover
        return written
    try:
        from partfeeder.io.layout_dxf import write_layout_dxf

        written.append(write_layout_dxf(layout, out / "fence-layout.dxf", units=part.units))
    except ImportError:  # pragma: no cover
        pass
    from partfeeder.cad.export import write_fence_cad

    cad = write_fence_cad(out, layout, part_name=part.name, units=part.units,
                          friction=float(data.get("friction") or 0.0),
                          model=str(data.get("model", "")))
    written += cad
    try:
        from partfeeder.render.fences import animate_traversal, plot_layout
    except ImportError:  # pragma: no cover
        return written
    try:
        runs = [r.poses for r in physical_traversals(design, layout)]
    except ImportError:  # pragma: no cover - pymunk is an optional extra
        runs = []
    written += plot_layout(part, layout, runs, out / "fence-layout",
                           title=f"{part.name}: {design.length} fences")
    if runs:
        written.append(animate_traversal(part, layout, runs[0], out / "fence-traversal.gif"))
    return written
