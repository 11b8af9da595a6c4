"""``partfeeder push PART``: shortest push plans for a jaw (spec 2.2.2)."""

from __future__ import annotations

from pathlib import Path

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
    plan_table,
)

__all__ = ["register", "push_plan_table"]


def push_plan_table(title: str, plan, positions) -> Table:  # type: ignore[no-untyped-def]
    """The step table of a one-mode plan whose states are orientations."""
    return plan_table(title, plan, [deg(float(p)) for p in positions])


def register(app: typer.Typer) -> None:
    @app.command("push")
    @guarded
    def push_cmd(
        part_file: Path = typer.Argument(..., help="Part file: .json, .dxf, .svg or .step"),
        json_out: bool = typer.Option(False, "--json", help="Print the design as JSON."),
        out: Path | None = typer.Option(None, "--out", help="Also write figures and JSON here "
                                        "(default: nothing written)."),
        chord_tolerance: float = typer.Option(0.05, help="Chord tolerance for arcs in DXF/SVG, "
                                              "in the part's units."),
        solid: SolidOption = None,
        face: FaceOption = None,
        plane: PlaneOption = "xy",
        robust: bool = typer.Option(
            False, "--robust", help="The most robust among the shortest plans (largest "
            "smallest margin)."),
        robust_extra: int = typer.Option(
            0, "--robust-extra", help="Most robust plan with K more pushes than the shortest "
            "(implies --robust)."),
    ) -> None:
        """Shortest push plan for a pushing jaw: orients the part up to symmetry."""
        from partfeeder.devices import get_device
        from partfeeder.io.parts import load_part
        from partfeeder.planning import PLANNERS

        dev = get_device("push")
        opts = dev.parse_options(robust=robust, robust_extra=robust_extra)
        part = load_part(part_file, chord_tolerance=chord_tolerance, solid=solid,
                         face=face, plane=plane)
        d = dev.design(part, opts)
        pp, data, ver = d.raw, d.to_json(), d.verification
        robust = robust or robust_extra > 0
        if out is not None:
            _write_outputs(out, part, pp, data)
        if json_out:
            emit_json(data)
            return
        console.print(f"[bold]{part.name}[/]: {part.n} vertices, hull {len(part.hull)}, "
                      f"{pp.function.n_stable} stable orientations")
        if pp.symmetric:
            console.print(f"push function has period {deg(pp.period)} "
                          f"({pp.plan.system.symmetry}-fold): oriented up to symmetry")
        kind = ("most robust push plan" + (f" (+{robust_extra} over the shortest)"
                                           if robust_extra else " of the shortest length")
                if robust else "push plan")
        console.print(push_plan_table(f"{kind}: {pp.plan.length} pushes", pp.plan,
                                      pp.plan.system.positions))
        if pp.plan.length > 1:
            console.print(f"smallest margin {deg(pp.plan.min_margin)}")
            from partfeeder.fragile import margin_warning

            if (w := margin_warning(pp.plan.min_margin)) is not None:
                console.print(f"[yellow]warning: {w}[/]")
        if pp.plan.planner:
            console.print(f"planner: {PLANNERS[pp.plan.planner]}")
        console.print(f"final orientation {deg(pp.final_orientation)} (contact direction; up to "
                      f"period {deg(pp.period)})")
        console.print(f"verified: {ver.starts} initial orientations (every basin + random) "
                      f"in the model: {ver.model}")
        if out is not None:
            console.print(f"figures and JSON written to {out}")


def _write_outputs(out: Path, part, pp, data) -> None:  # type: ignore[no-untyped-def]
    import json

    out.mkdir(parents=True, exist_ok=True)
    (out / "push-plan.json").write_text(json.dumps(data, indent=2))
    try:
        from partfeeder.render.push import plot_push_function, plot_push_plan
    except ImportError:
        return
    plot_push_function(part, pp.function, out / "push-function")
    plot_push_plan(part, pp, out / "push-plan")
