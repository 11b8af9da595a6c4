"""Entry point of the ``partfeeder`` command.

Each command lives in its own module ``partfeeder.cli.<name>`` with a
``register(app)`` function; this file only lists them.
"""

from __future__ import annotations

import importlib

import typer

__all__ = ["app", "main"]

app = typer.Typer(
    name="partfeeder",
    help="Sensorless part-feeder design from a part's geometry (push plans, fences, "
    "pulling fingers, plates, bowl-feeder traps). Every design printed is verified "
    "by an exact simulation of its idealised model.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

COMMAND_MODULES = (
    "demo",
    "push",
    "squeeze",
    "fences",
    "pull",
    "trap",
    "plates",
    "simulate",
    "validate",
    "batch",
)

for _name in COMMAND_MODULES:
    importlib.import_module(f"partfeeder.cli.{_name}").register(app)


def main() -> None:
    """Console-script entry point."""
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
