"""``partfeeder squeeze PART``: shortest squeeze and push-grasp plans for a
parallel-jaw gripper (Goldberg 1993)."""

from __future__ import annotations

from pathlib import Path

import typer

from partfeeder.cli.common import (
    FaceOption,
    PlaneOption,
    SolidOption,
    console,
    deg,
    emit_json,
    guarded,
)

__all__ = ["register"]

# option singletons (ruff B008)
_PART_ARG = typer.Argument(..., help="Part file: .json, .dxf, .svg or .step")
_GRASP_OPT = typer.Option(
    "squeeze", "--grasp", help="'squeeze' (both jaws at once) or 'push-grasp' (jaw 1 pushes first)."
)
_JSON_OPT = typer.Option(False, "--json", help="Print the design as JSON.")
_OUT_OPT = typer.Option(None, "--out", help="Also write figures and the JSON here (default: "
                        "nothing written).")
_CHORD_OPT = typer.Option(0.05, help="Chord tolerance for arcs in DXF/SVG, in the part's units.")


def register(app: typer.Typer) -> None:
    """Register the ``squeeze`` command."""

    @app.command("squeeze")
    @guarded
    def squeeze_cmd(
        part_file: Path = _PART_ARG,
        grasp: str = _GRASP_OPT,
        json_out: bool = _JSON_OPT,
        out: Path | None = _OUT_OPT,
        chord_tolerance: float = _CHORD_OPT,
        solid: SolidOption = None,
        face: FaceOption = None,
        plane: PlaneOption = "xy",
    ) -> None:
        """Shortest squeeze or push-grasp plan for a parallel-jaw gripper: orients
        the part up to the period of its squeeze (at most 180°) or push-grasp function."""
        from partfeeder.cli.push import push_plan_table
        from partfeeder.devices import get_device
        from partfeeder.feeders.gripper import goldberg_plan
        from partfeeder.io.parts import load_part
        from partfeeder.planning import PLANNERS

        dev = get_device("squeeze")
        opts = dev.parse_options(grasp=grasp)
        part = load_part(part_file, chord_tolerance=chord_tolerance, solid=solid,
                         face=face, plane=plane)
        d = dev.design(part, opts)
        gp, data, ver = d.raw, d.to_json(), d.verification
        if out is not None:
            _write_outputs(out, gp, data)
        if json_out:
            emit_json(data)
            return
        n_states = len(gp.stable_orientations)
        console.print(f"[bold]{part.name}[/]: {part.n} vertices, hull {len(part.hull)}, "
                      f"{n_states} stable {grasp} orientations in [0°, 360°)")
        if gp.plan.system.symmetry > 1:
            console.print(f"{grasp} function has period {deg(gp.period)} "
                          f"({gp.plan.system.symmetry}-fold symmetric on its "
                          f"{'180°' if grasp == 'squeeze' else '360°'} circle)")
        if gp.symmetric:
            console.print(f"oriented up to {deg(gp.period)}"
                          + (" (a squeeze cannot tell an orientation from its opposite)"
                             if grasp == "squeeze" else ""))
        console.print(push_plan_table(f"{grasp} plan: {gp.plan.length} "
                                      f"{'squeezes' if grasp == 'squeeze' else 'push-grasps'}",
                                      gp.plan, gp.plan.system.positions))
        if gp.plan.length > 1:
            console.print(f"smallest margin {deg(gp.plan.min_margin)}")
            from partfeeder.fragile import margin_warning

            if (w := margin_warning(gp.plan.min_margin)) is not None:
                console.print(f"[yellow]warning: {w}[/]")
        console.print(f"final orientation {deg(gp.final_orientation)} (contact direction of "
                      f"jaw 1; up to period {deg(gp.period)})")
        console.print(f"planner: {PLANNERS[gp.plan.planner]}")
        greedy = goldberg_plan(part, grasp)
        console.print(f"Goldberg's greedy algorithm: {greedy.length} actions (cross-check)")
        console.print(f"verified: {ver.starts} initial orientations (every basin + random) "
                      f"in the model: {ver.model}")
        if out is not None:
            console.print(f"figures and JSON written to {out}")


def _write_outputs(out: Path, gp, data) -> None:  # type: ignore[no-untyped-def]
    import json

    out.mkdir(parents=True, exist_ok=True)
    (out / f"{gp.kind}-plan.json").write_text(json.dumps(data, indent=2))
    try:
        from partfeeder.render.squeeze import plot_grasp_plan, plot_squeeze_function
    except ImportError:
        return
    plot_squeeze_function(gp.part, out / "squeeze-function")
    plot_grasp_plan(gp, out / f"{gp.kind}-plan")
