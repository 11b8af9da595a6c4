"""``partfeeder demo``: designs for the embedded example parts."""

from __future__ import annotations

from pathlib import Path

import typer

from partfeeder.cli.common import console, guarded

__all__ = ["register"]


def register(app: typer.Typer) -> None:
    @app.command("demo")
    @guarded
    def demo_cmd(
        out: Path = typer.Option(
            Path("partfeeder-demo"), "--out", help="Folder for figures and summary."
        ),
    ) -> None:
        """Run every feeder on the embedded example parts; write figures and a summary."""
        from partfeeder.demo import run_demo, section_title

        with console.status("running demo") as status:
            sections = run_demo(
                out, progress=lambda t: status.update(f"demo: {section_title(t)}"))
        for s in sections:
            console.rule(s.title)
            for line in s.lines:
                console.print(f"  {line}")
        ok = all(s.verified for s in sections)
        console.print(f"\n[bold]demo written to {out.resolve()}[/] (summary.md, summary.json, "
                      f"{sum(len(s.files) for s in sections)} files); all designs verified: {ok}")
        if not ok:
            raise typer.Exit(1)
