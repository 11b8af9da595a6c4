"""Shared CLI plumbing: error handling, JSON output, the console."""

from __future__ import annotations

import functools
import json
import math
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Annotated, Any, TypeVar

import typer
from rich.console import Console
from rich.table import Table

from partfeeder.errors import InternalCheckFailed, PartfeederError
from partfeeder.tolerance import DEFAULT_TOLERANCE

if TYPE_CHECKING:
    from partfeeder.devices.record import unverified

__all__ = [
    "SolidOption", "FaceOption", "PlaneOption",
    "console", "err_console", "guarded", "emit_json", "fail", "deg", "length", "unverified",
    "plan_table",
]

console = Console()
err_console = Console(stderr=True)

F = TypeVar("F", bound=Callable[..., Any])


def fail(message: str, code: int = 2) -> None:
    """Print one line on stderr and exit."""
    sys.stderr.write(f"partfeeder: {message.splitlines()[0] if message else 'error'}\n")
    raise typer.Exit(code)


def guarded(func: F) -> F:
    """Turn partfeeder errors (and any unexpected error) into a one-line message.

    Bad input and infeasible requests exit with status 2; a design that fails
    its own verification (:class:`~partfeeder.errors.InternalCheckFailed`) and
    an unexpected internal error exit with status 1, still without a traceback.
    """

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        import warnings

        import numpy as np

        try:
            from partfeeder.limits import check_options

            check_options(kwargs)
            # library warnings (numpy overflow, svgpathtools, ...) never reach
            # the terminal: the one line below, or the result, is the answer
            with warnings.catch_warnings(record=True), np.errstate(all="ignore"):
                warnings.simplefilter("always")
                return func(*args, **kwargs)
        except typer.Exit:
            raise
        except InternalCheckFailed as exc:
            fail(str(exc), 1)
        except PartfeederError as exc:
            fail(str(exc), 2)
        except KeyboardInterrupt:
            fail("interrupted", 130)
        except RecursionError:
            fail("input is nested too deeply", 2)
        except MemoryError:
            fail("input is too large for memory", 2)
        except OSError as exc:  # a file or folder the command cannot read or write
            where = f" {exc.filename}" if exc.filename else ""
            fail(f"cannot use{where}: {exc.strerror or exc}", 2)
        except Exception as exc:  # noqa: BLE001 - last line of defence: no tracebacks
            fail(f"internal error: {type(exc).__name__}: {exc}", 1)

    return wrapper  # type: ignore[return-value]


def __getattr__(name: str) -> Any:
    """``unverified`` on first use (the device records import pydantic,
    which ``partfeeder --help`` does not need)."""
    if name == "unverified":
        from partfeeder.devices.record import unverified

        return unverified
    raise AttributeError(f"module 'partfeeder.cli.common' has no attribute {name!r}")


def emit_json(obj: dict[str, Any]) -> None:
    """Print exactly one JSON object on stdout (docs/formats.md)."""
    from partfeeder.io.jsonable import jsonable as _clean

    sys.stdout.write(json.dumps(_clean(obj), indent=2) + "\n")


def deg(a: float | None) -> str:
    """An angle for people: degrees with two decimals and a unit sign (no
    ``-0.00°``).

    >>> deg(math.pi / 3), deg(-1e-15), deg(None)
    ('60.00°', '0.00°', '—')
    """
    if a is None:
        return "—"
    d = math.degrees(a)
    return f"{0.0 if abs(d) < 0.005 else d:.2f}°"


def length(v: float | None, units: str = "mm", scale: float | None = None) -> str:
    """A length for people with its unit: four significant figures at most,
    one decimal from 100 up, no exponent for ordinary sizes, and values below
    1e-9 of ``scale`` (rounding noise, e.g. ``2e-15``) shown as 0.

    >>> length(17.980629012452866), length(19570.4, "mm"), length(2.1e-15, scale=80.0)
    ('17.98 mm', '19570.4 mm', '0 mm')
    >>> length(0.0123, "m")
    '0.0123 m'
    """
    if v is None or not math.isfinite(v):
        return "—"
    ref = abs(v) if scale is None else abs(scale)
    if abs(v) <= DEFAULT_TOLERANCE.length * ref or v == 0:
        return f"0 {units}"
    a = abs(v)
    if a >= 100:
        txt = f"{v:.1f}"
    elif a >= 1e-3:
        txt = f"{v:.4g}"
    else:
        txt = f"{v:.3g}"
    return f"{txt} {units}"


def plan_table(title: str, plan: Any, state_names: Sequence[str], *,
               action: str = "reorientation",
               states: str = "possible orientations after") -> Table:
    """The table of a :class:`partfeeder.planning.Plan`: step, reorientation
    (the ``action`` column), admissible interval, margin, and the possible
    states after the step, named by ``state_names``.

    Examples
    --------
    >>> from partfeeder.feeders.jaw import plan_push
    >>> from partfeeder.geometry import Part
    >>> pp = plan_push(Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]]))
    >>> t = plan_table("push plan", pp.plan, ["a", "b"])
    >>> t.row_count, [c.header for c in t.columns][1]
    (2, 'reorientation')
    """
    t = Table(title=title)
    t.add_column("step", justify="right")
    t.add_column(action, justify="right")
    t.add_column("admissible interval", justify="center")
    t.add_column("margin", justify="right")
    t.add_column(states, justify="left")
    for k, st in enumerate(plan.steps):
        iv = "—" if st.interval is None else f"({deg(st.interval[0])}, {deg(st.interval[1])})"
        t.add_row(
            str(k + 1),
            deg(st.reorientation) if st.reorientation is not None else "— (unknown start)",
            iv,
            "—" if st.reorientation is None else deg(st.margin),
            _state_list([state_names[i] for i in st.possible]),
        )
    return t


def _state_list(names: Sequence[str], most: int = 8) -> str:
    """Names joined by commas; a longer list as its count, first and last few
    (a table of hundreds of names per row is unreadable and slow to render).

    >>> _state_list(["a", "b"]), _state_list([str(k) for k in range(20)])
    ('a, b', '20 states: 0, 1, 2, 3, …, 17, 18, 19')
    """
    if len(names) <= most:
        return ", ".join(names)
    return f"{len(names)} states: {', '.join(names[:4])}, …, {', '.join(names[-3:])}"


#: STEP files: which solid (all part commands)
SolidOption = Annotated[str | None, typer.Option(
    "--solid", help="STEP files: the solid to use, by index (from 0) or product name; "
    "needed when the file holds several (default: its only solid).")]
#: STEP files: a planar face instead of the footprint (planar commands)
FaceOption = Annotated[int | None, typer.Option(
    "--face", help="STEP files: use planar face N (from 0) of the solid, seen from outside, "
    "instead of its footprint (default: the footprint).")]
#: STEP files: the plane of the footprint (planar commands)
PlaneOption = Annotated[str, typer.Option(
    "--plane", help="STEP files: the plane of the solid's footprint: xy (seen from +z), "
    "yz (from +x) or zx (from +y).")]
