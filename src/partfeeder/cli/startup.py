"""What the ``partfeeder`` command does before any command runs, kept cheap.

Start-up is what a user waits for on every command (docs/performance.md,
"Start-up"; ``benchmarks/bench_startup.py`` measures it).  Three things here
cut it without changing what a command does:

* :func:`single_threaded_blas`: numpy's OpenBLAS starts one thread per core
  when numpy is imported, and each spins on its core for a while, which costs
  tens of milliseconds of CPU per core on every run.  The designs use small
  arrays (a few hundred numbers per call), where a thread pool buys nothing,
  so the command asks for one thread unless the user set a number.
* :func:`no_pydantic_plugins`: the first pydantic model (a device's options)
  makes pydantic look for plugins in the entry points of every installed
  distribution, which reads a file per distribution; the options of a
  partfeeder command need no plugin, so the command turns the search off
  unless the user set ``PYDANTIC_DISABLE_PLUGINS`` (to ``""`` to keep it).
* :func:`plain_value_coercion`: typer converts every command-line value (a
  number, a string, a path) through a pydantic ``TypeAdapter``, importing
  pydantic's validation machinery and building one adapter per option on every
  run.  For the plain types (``int``, ``float``, ``str``, ``pathlib.Path``
  without constraints, and on/off flags) a value that parses is converted directly; anything
  else (a value that does not parse, a choice, a range, a list) goes through
  typer's own conversion, so the values and the error messages are the same.
"""

from __future__ import annotations

import os
import re
from typing import Any

__all__ = ["single_threaded_blas", "no_pydantic_plugins", "plain_value_coercion"]

#: a decimal integer as typer (pydantic) accepts it, e.g. ``-3``, ``+12``
_INT = re.compile(r"[+-]?\d+")
#: a decimal number, e.g. ``0.5``, ``-1e-3``, ``.25``, ``3.``
_FLOAT = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def single_threaded_blas() -> None:
    """Ask numpy's BLAS for one thread unless the user chose a number
    (``OPENBLAS_NUM_THREADS`` / ``OMP_NUM_THREADS``); call it before numpy is
    imported."""
    if "OPENBLAS_NUM_THREADS" not in os.environ and "OMP_NUM_THREADS" not in os.environ:
        os.environ["OPENBLAS_NUM_THREADS"] = "1"


def no_pydantic_plugins() -> None:
    """Skip pydantic's search for plugins unless the user chose
    (``PYDANTIC_DISABLE_PLUGINS``)."""
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")


def plain_value_coercion() -> None:
    """Convert plain option values without pydantic (see the module notes).

    Does nothing if typer's internals are not the ones this was written for
    (then typer converts every value itself, as before)."""
    try:
        from pathlib import Path

        from typer import _coercion, core
        from typer._param_types import coerce_cli_path
    except ImportError:  # pragma: no cover - another typer release
        return
    param_cls: Any = getattr(core, "_TyperParameter", None)
    runtime_cls: Any = getattr(_coercion, "RuntimeParam", None)
    build: Any = getattr(_coercion, "build_runtime_param", None)
    if param_cls is None or runtime_cls is None or build is None or \
            getattr(param_cls, "_partfeeder_plain", False):
        return
    original = param_cls.get_runtime_param

    def plain_kind(desc: Any) -> str | None:
        """``int``/``float``/``bool``/``str``/``path`` if a value of this parameter can
        be converted without typer's adapters, else None."""
        info = desc.parameter_info
        if desc.file_annotation is not None or getattr(info, "parser", None) is not None:
            return None
        ann = desc.annotation
        if ann in (int, float):
            ranged = info.min is not None or info.max is not None or info.clamp
            return None if ranged else ann.__name__
        if ann is bool:
            return "bool"
        if ann is str and not getattr(desc, "is_choice", True):
            return "str"
        if ann is Path and info.path_type is None:
            return "path"
        return None

    class PlainRuntimeParam(runtime_cls):  # type: ignore[misc, valid-type]
        """A value that parses converted directly; else typer's conversion."""

        def _coerce_value(self, value: Any, param: Any, ctx: Any) -> Any:
            kind = plain_kind(param.type_descriptor)
            if kind == "bool" and isinstance(value, bool):
                return value
            if kind == "int" and type(value) is int:
                return value
            if kind == "float" and type(value) in (int, float):
                return float(value)
            if kind == "path" and isinstance(value, Path):
                return coerce_cli_path(value, param.type_descriptor.parameter_info,
                                       path_type=Path, param=param, ctx=ctx)
            if isinstance(value, str):
                text = value.strip()
                if kind == "int" and _INT.fullmatch(text):
                    return int(text)
                if kind == "float" and _FLOAT.fullmatch(text):
                    return float(text)
                if kind == "str":
                    return value
                if kind == "path":
                    return coerce_cli_path(Path(value), param.type_descriptor.parameter_info,
                                           path_type=Path, param=param, ctx=ctx)
            return build(param.type_descriptor)._coerce_value(value, param=param, ctx=ctx)

    def get_runtime_param(self: Any) -> Any:
        if getattr(self, "_runtime_param", None) is None:
            desc = self.type_descriptor
            if plain_kind(desc) is not None:
                self._runtime_param = PlainRuntimeParam(
                    parameter_info=desc.parameter_info, annotation=desc.annotation)
        return original(self)

    param_cls.get_runtime_param = get_runtime_param
    param_cls._partfeeder_plain = True
