"""``partfeeder simulate DESIGN.json``: re-run a saved design in its exact model."""

from __future__ import annotations

from pathlib import Path

import typer

from partfeeder.cli.common import console, deg, emit_json, guarded

__all__ = ["register"]


def register(app: typer.Typer) -> None:
    @app.command("simulate")
    @guarded
    def simulate_cmd(
        design: Path = typer.Argument(..., help="A design written by --json"),
        trials: int = typer.Option(1000, help="Random initial orientations (besides every basin)."),
        seed: int = typer.Option(0, help="Random seed."),
        json_out: bool = typer.Option(False, "--json", help="Print the report as JSON."),
    ) -> None:
        """Re-run a saved design and report where each initial orientation ends."""
        import numpy as np

        from partfeeder.errors import InvalidInput
        from partfeeder.io.design_json import load_design
        from partfeeder.simulation.designs import resimulate

        if trials < 1:
            raise InvalidInput(f"--trials must be at least 1, not {trials}")
        data = load_design(design)
        rep = resimulate(data, n_random=trials, seed=seed)
        if json_out:
            emit_json(rep)
        else:
            console.print(f"design {design} ({rep['design_schema']}), model: {rep['model']}")
            fin = np.asarray(rep.get("final_orientations", []), dtype=float)
            if fin.size:
                period = float(rep.get("period", 2 * np.pi))
                vals, counts = np.unique(np.round(np.mod(fin, period), 6), return_counts=True)
                for v, c in zip(vals, counts, strict=True):
                    console.print(f"  {c:6d} initial orientations end in {deg(float(v))}")
            console.print(f"success rate {rep['success_rate']:.1%}; verified: {rep['verified']}")
        if not rep["verified"]:
            raise typer.Exit(1)
