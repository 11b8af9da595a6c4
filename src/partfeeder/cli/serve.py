"""``partfeeder serve``: the local web app (docs/web.md)."""

from __future__ import annotations

from typing import Annotated

import typer

from partfeeder.cli.common import err_console, guarded
from partfeeder.errors import InvalidInput

__all__ = ["register"]


def register(app: typer.Typer) -> None:
    @app.command("serve")
    @guarded
    def serve_cmd(
        host: Annotated[str, typer.Option(
            "--host", help="Address to bind; the default serves this machine only.")]
            = "127.0.0.1",
        port: Annotated[int, typer.Option("--port", help="TCP port.")] = 8000,
        workers: Annotated[int | None, typer.Option(
            "--workers", help="Worker processes for designs and validations (default: the "
            "CPU cores).")] = None,
        time_limit: Annotated[float, typer.Option(
            "--time-limit", help="Seconds a computation may run before it is stopped.")]
            = 300.0,
        physics_time_limit: Annotated[float, typer.Option(
            "--physics-time-limit", help="Seconds a physics-checked design or validation may "
            "run (plates dropped in MuJoCo, fences run in pymunk).")] = 1800.0,
    ) -> None:
        """A local web app: upload or draw a part, design every feeder, watch it work,
        validate it and download the design (JSON, DXF, SVG, PNG, GIF)."""
        import importlib

        import uvicorn

        # the web app is the layer above the CLI (it runs commands in-process),
        # loaded by name as cli/main.py loads the command modules
        create_app = importlib.import_module("partfeeder.web.app").create_app

        if not 0 < port < 65536:
            raise InvalidInput(f"--port must be in 1..65535, not {port}")
        if workers is not None and workers < 1:
            raise InvalidInput("--workers must be at least 1")
        if not time_limit > 0 or not physics_time_limit > 0:
            raise InvalidInput("--time-limit and --physics-time-limit must be positive")
        if host not in ("127.0.0.1", "localhost", "::1"):
            err_console.print(f"partfeeder serve: listening on {host}: other machines can "
                              "reach this server")
        err_console.print(f"partfeeder web app on http://{host}:{port}/ (Ctrl-C stops it)")
        uvicorn.run(create_app(workers=workers, time_limit=time_limit,
                               physics_time_limit=physics_time_limit),
                    host=host, port=port, log_level="warning")
