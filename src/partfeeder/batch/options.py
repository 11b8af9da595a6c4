"""Device options of a batch: an options file and ``--set`` overrides.

An options file is TOML or JSON with one table per device name or
``--devices`` label; a label's table (``trap:gap``) refines its device's
(``trap``).  Option names and units are those of the device's options
(the single-part command's options in snake case, e.g. ``friction``,
``max_same_side``, angles in degrees)::

    [fences]
    friction = 0.2
    alternate = true

    ["trap:gap"]
    track_width = 60

``--set fences.friction=0.3`` sets one option on the command line (the value
is read as JSON when it parses, else as a string) and wins over the file.
Per-part options in a manifest win over both.
"""

from __future__ import annotations

import json
import tomllib
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from partfeeder.errors import InvalidInput

__all__ = ["load_options", "parse_set", "merge_options"]

Options = dict[str, dict[str, Any]]


def _check(data: Any, where: str) -> Options:
    from partfeeder.batch.tasks import devices

    DEVICES = devices.DEVICES

    if not isinstance(data, dict):
        raise InvalidInput(f"{where}: must hold one table per device")
    out: Options = {}
    for k, v in data.items():
        if str(k).partition(":")[0] not in DEVICES:
            raise InvalidInput(f"{where}: unknown device {k!r}; choose from {', '.join(DEVICES)}")
        if not isinstance(v, dict):
            raise InvalidInput(f"{where}: {k!r} must be a table of options")
        out[str(k)] = dict(v)
    return out


def load_options(path: str | Path) -> Options:
    """Read an options file (``.toml`` or ``.json``).

    Raises
    ------
    InvalidInput
        Unreadable file, bad syntax, unknown device, or a device entry that
        is not a table.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     f = Path(d) / "o.toml"
    ...     _ = f.write_text("[fences]\\nfriction = 0.2\\n")
    ...     load_options(f)
    {'fences': {'friction': 0.2}}
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidInput(f"cannot read options file {str(p)!r}: {exc}") from exc
    try:
        if p.suffix.lower() == ".toml":
            data: Any = tomllib.loads(text)
        elif p.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            raise InvalidInput(f"options file {str(p)!r}: use .toml or .json")
    except tomllib.TOMLDecodeError as exc:
        raise InvalidInput(f"options file {str(p)!r} is not valid TOML: {exc}") from exc
    except json.JSONDecodeError as exc:
        raise InvalidInput(f"options file {str(p)!r} is not valid JSON: {exc.msg} at line "
                           f"{exc.lineno}") from exc
    return _check(data, f"options file {str(p)!r}")


def parse_set(items: Iterable[str]) -> Options:
    """``DEVICE.OPTION=VALUE`` settings (``--set``).

    Examples
    --------
    >>> parse_set(["fences.friction=0.3", "trap:gap.track_width=60", "fences.angles=-45,45"])
    {'fences': {'friction': 0.3, 'angles': '-45,45'}, 'trap:gap': {'track_width': 60}}
    """
    out: Options = {}
    for item in items:
        lhs, eq, value = item.partition("=")
        dev, dot, opt = lhs.strip().rpartition(".")
        if not eq or not dot or not dev or not opt:
            raise InvalidInput(f"--set {item!r}: use DEVICE.OPTION=VALUE, e.g. fences.friction=0.2")
        try:
            v: Any = json.loads(value)
        except json.JSONDecodeError:
            v = value.strip()
        out.setdefault(dev, {})[opt.strip()] = v
    return _check(out, "--set")


def merge_options(*layers: Options) -> Options:
    """Later layers win, option by option."""
    out: Options = {}
    for layer in layers:
        for k, v in layer.items():
            out.setdefault(k, {}).update(v)
    return out
