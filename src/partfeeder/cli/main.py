"""Entry point of the ``partfeeder`` command.

Each command lives in its own module ``partfeeder.cli.<name>`` with a
``register(app)`` function; this file only lists them.  ``partfeeder COMMAND``
imports only that command's module, and :data:`app` (every command, for
``partfeeder --help``) is built on first use (start-up: docs/performance.md).
"""

from __future__ import annotations

import importlib
from typing import Any

import typer

from partfeeder.cli.startup import (
    no_pydantic_plugins,
    plain_value_coercion,
    single_threaded_blas,
)

__all__ = ["app", "main"]

#: the app with every command (built on first use, see :func:`__getattr__`)
app: typer.Typer


_APP_SETTINGS = {
    "name": "partfeeder",
    "help": "Sensorless part-feeder design from a part's geometry (push plans, fences, "
    "pulling fingers, plates, bowl-feeder traps). Every design printed is verified "
    "by an exact simulation of its idealised model.",
    "no_args_is_help": True,
    "add_completion": False,
    "pretty_exceptions_enable": False,
}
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
    "serve",
    "batch",
)


def _version(value: bool) -> None:
    if value:
        from partfeeder import __version__

        typer.echo(f"partfeeder {__version__}")
        raise typer.Exit()


def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    """Sensorless part-feeder design from a part's geometry."""


_FULL: list[typer.Typer] = []


def _full_app() -> typer.Typer:
    """The app with every command (built once)."""
    if not _FULL:
        full = typer.Typer(**_APP_SETTINGS)  # type: ignore[arg-type]
        full.callback()(_root)
        for name in COMMAND_MODULES:
            importlib.import_module(f"partfeeder.cli.{name}").register(full)
        for info in full.registered_commands:
            # the list of commands shows the first paragraph of each docstring
            # as one paragraph (typer keeps the docstring's line breaks)
            doc = info.help or (info.callback.__doc__ if info.callback else None) or ""
            if info.short_help is None and doc:
                info.short_help = " ".join(doc.strip().split("\n\n")[0].split())
        _FULL.append(full)
    return _FULL[0]


def __getattr__(name: str) -> Any:
    """:data:`app`, the ``partfeeder`` app with every command, on first use."""
    if name == "app":
        return _full_app()
    raise AttributeError(f"module 'partfeeder.cli.main' has no attribute {name!r}")

#: commands registered by a module of another name
_MODULE_OF = {"jaw3d": "plates"}


def _app_for(argv: list[str]) -> typer.Typer:
    """The app to run ``argv`` with: for ``partfeeder COMMAND ...`` one with
    only that command (typer builds every command's parameters before it
    runs one; this keeps the start-up of a command to its own), else
    :data:`app`."""
    name = argv[0] if argv else ""
    module = _MODULE_OF.get(name, name)
    if module not in COMMAND_MODULES:
        return _full_app()
    one = typer.Typer(**_APP_SETTINGS)  # type: ignore[arg-type]
    one.callback()(_root)
    importlib.import_module(f"partfeeder.cli.{module}").register(one)
    return one


def _flags_without_type() -> None:
    """Show on/off flags as flags in ``--help`` (typer labels them ``<bool>``,
    which reads as if ``--json true`` were expected)."""
    from typer.core import TyperOption

    shown = TyperOption.display_type_rich

    def display_type_rich(self: TyperOption, ctx: object) -> str | None:
        if getattr(self, "is_flag", False) and self.metavar is None:
            return None
        return shown(self, ctx)  # type: ignore[arg-type]

    TyperOption.display_type_rich = display_type_rich  # type: ignore[method-assign]


_flags_without_type()


def _click_exceptions() -> object:
    """The exceptions module of the click that typer runs on (recent typer
    releases carry their own copy of click)."""
    try:
        from typer._click import exceptions
    except ImportError:  # pragma: no cover - typer on the click package
        from click import exceptions  # type: ignore[no-redef]
    return exceptions


def _usage_line(exc: Exception) -> str:
    """One line for a command-line usage error: the message and where help is."""
    fmt = getattr(exc, "format_message", None)
    msg = " ".join((fmt() if fmt else str(exc)).split())
    ctx = getattr(exc, "ctx", None)
    path = ctx.command_path.split(" ", 1)[1] if ctx is not None and " " in ctx.command_path \
        else ""
    where = f"partfeeder {path} --help" if path else "partfeeder --help"
    return f"partfeeder: {msg} (see '{where}')"


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point.

    Usage errors (unknown option, bad value, missing argument) are one line on
    stderr with exit status 2, like every other bad input.
    """
    import sys

    # start-up (partfeeder.cli.startup): for this command's process only, not
    # on import, so that importing this module changes nothing elsewhere
    single_threaded_blas()
    no_pydantic_plugins()
    plain_value_coercion()
    cx = _click_exceptions()
    args = sys.argv[1:] if argv is None else list(argv)
    try:
        rv = _app_for(args)(args=args, prog_name="partfeeder", standalone_mode=False)
    except cx.NoArgsIsHelpError:  # type: ignore[attr-defined]
        sys.exit(0)  # the help was shown
    except cx.UsageError as exc:  # type: ignore[attr-defined]
        sys.stderr.write(_usage_line(exc) + "\n")
        sys.exit(2)
    except (typer.Abort, KeyboardInterrupt):
        sys.stderr.write("partfeeder: interrupted\n")
        sys.exit(130)
    except cx.ClickException as exc:  # type: ignore[attr-defined]  # pragma: no cover
        sys.stderr.write(_usage_line(exc) + "\n")
        sys.exit(getattr(exc, "exit_code", 2))
    sys.exit(rv if isinstance(rv, int) else 0)


if __name__ == "__main__":  # pragma: no cover
    main()
