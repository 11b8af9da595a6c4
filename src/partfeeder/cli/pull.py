"""``partfeeder pull PART``: pull plans for an inside-out pulling finger (spec ch. 4)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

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

__all__ = ["register", "pull_plan_table"]


def pull_plan_table(title: str, pp: Any) -> Table:
    """Step, pull direction (degrees, ccw from the current pull direction),
    admissible interval, margin, possible stable vertices after the step."""
    from partfeeder.feeders.finger import vertex_names

    return plan_table(title, pp.plan, vertex_names(pp.model), action="pull direction",
                      states="possible vertices after")


def register(app: typer.Typer) -> None:
    @app.command("pull")
    @guarded
    def pull_cmd(
        part_file: Annotated[Path, typer.Argument(help="Part file: .json, .dxf, .svg or .step")],
        json_out: Annotated[bool, typer.Option(
            "--json", help="Print the design as JSON.")] = False,
        out: Annotated[Path | None, typer.Option(
            "--out", help="Also write figures and the JSON here (default: nothing "
            "written).")] = None,
        max_nodes: Annotated[int, typer.Option(
            help="Effort bound of the search for non-monotonic parts (sets of stable vertices "
            "visited).")] = 200_000,
        trials: Annotated[int, typer.Option(
            help="Random initial configurations simulated (besides every basin).")] = 32,
        chord_tolerance: Annotated[float, typer.Option(
            help="Chord tolerance for arcs in DXF/SVG, in the part's units.")] = 0.05,
        solid: SolidOption = None,
        face: FaceOption = None,
        plane: PlaneOption = "xy",
    ) -> None:
        """Shortest pull plan for an inside-out pulling finger: brings the finger to one
        stable vertex of the part (up to symmetry) from any initial configuration."""
        from partfeeder.devices import get_device
        from partfeeder.io.parts import load_part

        dev = get_device("pull")
        opts = dev.parse_options(max_nodes=max_nodes, trials=trials)
        part = load_part(part_file, chord_tolerance=chord_tolerance, solid=solid,
                         face=face, plane=plane)
        d = dev.design(part, opts)
        pp, data, ver = d.raw, d.to_json(), d.verification
        if out is not None:
            _write_outputs(out, pp, data)
        if json_out:
            emit_json(data)
            return
        mono = pp.monotonicity
        console.print(f"[bold]{part.name}[/]: {part.n} vertices, {pp.model.m} stable vertices "
                      f"for the finger ({'convex' if part.is_convex else 'non-convex'})")
        if mono.monotone:
            console.print(f"pull functions monotonic (spec Thm 4.5), checked on {mono.cells} "
                          f"direction cells")
        else:
            console.print(f"pull functions not monotonic (spec 4.4): {mono.witness}")
        if pp.symmetry > 1:
            console.print(f"{pp.symmetry}-fold rotational symmetry about the centre of mass: "
                          f"oriented up to symmetry (period {deg(pp.period)})")
        console.print(pull_plan_table(
            f"pull plan: {pp.plan.length} pulls ({pp.planner}); directions ccw from the "
            f"current pull direction", pp))
        if data.get("lemma_4_6_pulls") is not None:
            console.print(f"cross-check: the simple plan of spec Lemma 4.6 orients the part in "
                          f"{data['lemma_4_6_pulls']} pulls (>= {pp.plan.length})")
        if pp.plan.length > 1:
            console.print(f"smallest margin {deg(pp.plan.min_margin)}")
            from partfeeder.fragile import margin_warning

            if (w := margin_warning(pp.plan.min_margin)) is not None:
                console.print(f"[yellow]warning: {w}[/]")
        fv = pp.final_vertex
        sym = f" (up to {pp.symmetry}-fold symmetry)" if pp.symmetry > 1 else ""
        console.print(f"final vertex ({fv[0]:.6g}, {fv[1]:.6g}) {part.units}{sym}; "
                      f"orientation: pull "
                      f"direction {deg(pp.final_orientation)} in the part frame")
        console.print(f"verified: {ver.starts} initial configurations (every basin + "
                      f"random) in the model: {ver.model}")
        if out is not None:
            console.print(f"figures and JSON written to {out}")


def _write_outputs(out: Path, pp: Any, data: dict[str, Any]) -> None:
    import json

    out.mkdir(parents=True, exist_ok=True)
    (out / "pull-plan.json").write_text(json.dumps(data, indent=2))
    from partfeeder.render.pull import plot_pull_model, plot_pull_plan

    plot_pull_model(pp.model, pp.functions, out / "pull-model")
    plot_pull_plan(pp, out / "pull-plan")
