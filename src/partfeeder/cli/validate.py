"""``partfeeder validate DESIGN.json``: tolerances and physics."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from partfeeder.cli.common import console, emit_json, err_console, guarded

__all__ = ["register"]


def register(app: typer.Typer) -> None:
    @app.command("validate")
    @guarded
    def validate_cmd(
        design: Annotated[Path, typer.Argument(help="A design written by --json")],
        trials: Annotated[int, typer.Option(
            "--trials", help="Monte Carlo instances and physics runs.")] = 200,
        physics: Annotated[bool, typer.Option(
            "--physics", help="Also run the design in a physics engine "
                              "(fences, push, squeeze, pull: pymunk; plates: MuJoCo).")] = False,
        physics_tolerance: Annotated[bool, typer.Option(
            "--physics-tolerance", help="With --physics: every run on a feeder built with the "
                                        "--tolerance errors (fence angles, mount positions, "
                                        "friction).")] = False,
        tolerance: Annotated[str, typer.Option(
            "--tolerance",
            help="Tolerances NAME=VALUE,...: vertex, com, position (part units or % of the "
                 "part's diameter), angle (degrees, or rad), mu. Names not given keep their "
                 "default; start with 'none,' to vary only those given; 'none' alone skips "
                 "the Monte Carlo. Default: vertex=0.5%,com=0.5%,angle=0.5,position=0.5%,"
                 "mu=0.05.", show_default=False)] = "default",
        robust: Annotated[bool, typer.Option(
            "--robust", help="Also build the most robust among the shortest designs and "
                             "analyse it the same way.")] = False,
        robust_extra: Annotated[int, typer.Option(
            "--robust-extra", help="With --robust: allow this many more actions than the "
                                   "shortest design.")] = 0,
        sensitivity: Annotated[bool, typer.Option(
            "--sensitivity", help="Also run the Monte Carlo with each tolerance alone.")] = False,
        seed: Annotated[int, typer.Option("--seed", help="Random seed.")] = 0,
        json_out: Annotated[bool, typer.Option("--json", help="Print the report as JSON.")] = False,
        out: Annotated[Path | None, typer.Option(
            "--out", help="Write validation.json and the plot (PNG, SVG) here (default: nothing "
            "written).")] = None,
    ) -> None:
        """Success probability of a design under manufacturing tolerances and in physics."""
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

        from partfeeder.errors import InvalidInput
        from partfeeder.io.design_json import load_design
        from partfeeder.validation.report import summary_lines, validate_design, write_outputs
        from partfeeder.validation.tolerance import ToleranceSpec

        if trials < 1:
            raise InvalidInput(f"--trials must be at least 1, not {trials}")
        if robust_extra < 0:
            raise InvalidInput(f"--robust-extra must be >= 0, not {robust_extra}")
        spec = None if tolerance.strip().lower() == "none" else ToleranceSpec.parse(tolerance)
        if spec is None and not physics and not robust:
            raise InvalidInput("nothing to do: --tolerance none without --physics or --robust")
        data = load_design(design)
        tasks: dict[str, Any] = {}
        with Progress("[progress.description]{task.description}", BarColumn(),
                      MofNCompleteColumn(), TimeElapsedColumn(), console=err_console,
                      transient=True, disable=not err_console.is_terminal) as bar:

            def progress(task: str, advance: int, total: int) -> None:
                if task not in tasks:
                    tasks[task] = bar.add_task(task, total=total)
                if advance:
                    bar.advance(tasks[task], advance)

            rep = validate_design(data, trials=trials, seed=seed, spec=spec,
                                  physics=physics or physics_tolerance,
                                  physics_tolerance=physics_tolerance,
                                  robust=robust or robust_extra > 0, robust_extra=robust_extra,
                                  sensitivity=sensitivity, progress=progress)
        files = write_outputs(rep, out, design=data) if out is not None else []
        if json_out:
            emit_json(rep)
            return
        console.print(f"[bold]{design}[/]: model {rep['model']}")
        for line in summary_lines(rep):
            console.print(f"  {line}")
        if files:
            console.print(f"written to {out}: " + ", ".join(p.name for p in files))
