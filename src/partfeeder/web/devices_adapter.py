"""The devices as the web app sees them: names, part kinds, option models,
a design's ``--json`` text and the command line that writes its files.

The web app designs through :mod:`partfeeder.devices` (one front door for
every device, each with a pydantic model of its options) when it is
installed; this thin adapter keeps the app working on releases without it by
running the command-line commands in-process, with pydantic option models
that mirror their options.  Either way the JSON text is exactly what
``partfeeder <command> PART --json`` prints.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from partfeeder.errors import InvalidInput, PartfeederError

__all__ = ["DEVICE_NAMES", "devices", "options_model", "design_text", "cli_args", "run_cli",
           "json_text", "has_devices_api", "part_kind"]

#: every device the app offers, in the order of the page
DEVICE_NAMES = ("push", "squeeze", "fences", "pull", "trap", "jaw3d", "plates")

_Chord = Field(0.05, gt=0, description="Chord tolerance for arcs in DXF/SVG (part units).")


class _Opts(BaseModel):
    model_config = ConfigDict(extra="forbid")


class PushOptions(_Opts):
    """Shortest push plan for a jaw (spec 2.2.2)."""

    robust: bool = Field(False, description="The most robust among the shortest plans "
                         "(largest smallest margin).")
    robust_extra: int = Field(0, ge=0, description="Most robust plan with K more pushes "
                              "than the shortest (implies robust).")
    chord_tolerance: float = _Chord


class SqueezeOptions(_Opts):
    """Squeeze and push-grasp plans for a parallel-jaw gripper (Goldberg 1993)."""

    grasp: Literal["squeeze", "push-grasp"] = Field(
        "squeeze", description="'squeeze' (both jaws at once) or 'push-grasp' (jaw 1 pushes "
        "first).")
    chord_tolerance: float = _Chord


class FencesOptions(_Opts):
    """Fences over a conveyor belt (spec ch. 3, app. A)."""

    friction: float = Field(0.0, ge=0, description="Coulomb friction mu between part and "
                            "fences.")
    angles: str | None = Field(None, description="Modular fences: the only available angles, "
                               "degrees, comma-separated; negative = left, positive = right.")
    alternate: bool = Field(False, description="Prefer alternating belt sides.")
    min_angle: float = Field(0.0, ge=0, le=90, description="Smallest |fence angle|, degrees.")
    max_angle: float = Field(90.0, ge=0, le=90, description="Largest |fence angle|, degrees.")
    max_same_side: int | None = Field(None, ge=1, description="At most K consecutive fences "
                                      "on one side.")
    belt_width: float | None = Field(None, gt=0, description="Belt width (part units); "
                                     "refused if too small.")
    algorithm: Literal["output-sensitive", "graph", "bfs"] = Field(
        "output-sensitive", description="Planner (all give shortest designs).")
    exit_angle: str = Field("0", description="Direction of the part's edge leaving a fence "
                            "tip, degrees (one value, LEFT,RIGHT, or 'measured').")
    robust: bool = Field(False, description="The most robust among the shortest designs.")
    robust_extra: int = Field(0, ge=0, description="Most robust design with K more fences "
                              "than the shortest.")
    chord_tolerance: float = _Chord


class PullOptions(_Opts):
    """Pull plans for an inside-out pulling finger (spec ch. 4)."""

    max_nodes: int = Field(200_000, ge=1, description="Effort bound of the search for "
                           "non-monotonic parts (sets of stable vertices visited).")
    trials: int = Field(1000, ge=0, description="Random initial configurations simulated "
                        "(besides every basin).")
    chord_tolerance: float = _Chord


class TrapOptions(_Opts):
    """A bowl-feeder trap that feeds exactly one orientation (spec ch. 6)."""

    kind: Literal["balcony", "reverse-balcony", "balcony-pair", "gap", "canyon", "slot",
                  "polygon", "analyse"] = Field(
        "gap", description="Trap kind to design, or 'analyse' to analyse the trap given "
        "below.")
    analyse: str | None = Field(None, description="Trap JSON to analyse (kind 'analyse'): "
                                "a design written by --json or {\"kind\", \"parameters\"}.")
    track_width: float | None = Field(None, gt=0, description="Track width (part units); "
                                      "default 1.25 x the tallest stable orientation.")
    feed: float | None = Field(None, description="Feed this stable orientation (degrees); "
                               "default: the one with the largest margin.")
    vertices: int = Field(4, ge=3, le=12, description="Polygon traps: at most this many "
                          "vertices.")
    seed: int = Field(0, description="Polygon traps: search seed.")
    chord_tolerance: float = _Chord


class Jaw3dOptions(_Opts):
    """Push plans for the generic two-plane jaw (spec 5.2-5.3)."""

    units: str = Field("mm", description="Length units of the mesh file.")
    trials: int = Field(1000, ge=1000, description="Random initial orientations for "
                        "verification.")
    seed: int = Field(0, description="Random seed of the verification.")


class PlatesOptions(_Opts):
    """Plates with fences for a polyhedral part (spec 5.4)."""

    units: str = Field("mm", description="Length units of the mesh file.")
    min_slope: float = Field(15.0, description="Smallest plate slope, degrees.")
    max_slope: float = Field(75.0, description="Largest plate slope, degrees.")
    min_fence: float = Field(5.0, description="Smallest |fence angle|, degrees.")
    max_fence: float = Field(85.0, description="Largest |fence angle|, degrees.")
    friction: float = Field(0.0, ge=0, description="Part-plate friction coefficient the "
                            "design must slide with.")
    trials: int = Field(1000, ge=1000, description="Random initial orientations for "
                        "verification.")
    seed: int = Field(0, description="Random seed of the verification.")


_MODELS: dict[str, type[BaseModel]] = {
    "push": PushOptions, "squeeze": SqueezeOptions, "fences": FencesOptions,
    "pull": PullOptions, "trap": TrapOptions, "jaw3d": Jaw3dOptions, "plates": PlatesOptions,
}
_KINDS = {"push": "planar", "squeeze": "planar", "fences": "planar", "pull": "planar",
          "trap": "planar", "jaw3d": "polyhedral", "plates": "polyhedral"}


def has_devices_api() -> bool:
    """Whether :mod:`partfeeder.devices` is installed."""
    try:
        import partfeeder.devices  # noqa: F401
    except ImportError:
        return False
    return True


def _check(name: str) -> str:
    if name not in _MODELS:
        raise InvalidInput(f"unknown device {name!r}; choose from {', '.join(DEVICE_NAMES)}")
    return name


def part_kind(name: str) -> str:
    """``"planar"`` or ``"polyhedral"``: the parts device ``name`` takes."""
    return _KINDS[_check(name)]


def options_model(name: str) -> type[BaseModel]:
    """The pydantic model of device ``name``'s options (the form the page shows)."""
    return _MODELS[_check(name)]


def devices() -> list[dict[str, Any]]:
    """Every device: name, part kind, one-line summary and the JSON schema of
    its options."""
    out = []
    for name in DEVICE_NAMES:
        model = _MODELS[name]
        out.append({"name": name, "part_kind": _KINDS[name],
                    "summary": (model.__doc__ or name).strip().splitlines()[0],
                    "options": model.model_json_schema()})
    return out


def validate_options(name: str, options: dict[str, Any]) -> dict[str, Any]:
    """The options of device ``name`` checked by its model; empty strings mean
    "not given".  Raises :class:`InvalidInput` with one line."""
    from pydantic import ValidationError

    model = options_model(name)
    clean = {k: v for k, v in (options or {}).items() if v is not None and v != ""}
    try:
        return model(**clean).model_dump()
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(x) for x in err.get("loc", ())) or "options"
        raise InvalidInput(f"--{where.replace('_', '-')}: {err.get('msg', 'invalid value')}") \
            from exc


def _fmt(v: Any) -> str:
    if isinstance(v, float) and v.is_integer() and abs(v) < 1e15:
        return repr(v)
    return str(v)


def cli_args(name: str, part_file: Path, options: dict[str, Any],
             aux_dir: Path | None = None) -> list[str]:
    """The ``partfeeder`` command line of this design (without ``--json`` or
    ``--out``): options at their defaults are left out."""
    model = options_model(name)
    opts = validate_options(name, options)
    args = [name, str(part_file)]
    for key, value in opts.items():
        default = model.model_fields[key].default
        if value is None or value == default and not (name == "trap" and key == "kind"):
            continue
        flag = "--" + key.replace("_", "-")
        if name == "trap" and key == "kind":
            if value == "analyse":
                continue
            args += ["--kind", str(value)]
        elif name == "trap" and key == "analyse":
            if opts["kind"] != "analyse":
                continue
            if aux_dir is None:  # pragma: no cover - callers give one
                raise InvalidInput("trap analysis needs a trap file")
            trap_file = aux_dir / "trap.json"
            trap_file.write_text(str(value), encoding="utf-8")
            args += ["--analyse", str(trap_file)]
        elif isinstance(value, bool):
            if value:
                args.append(flag)
        else:
            args.append(f"{flag}={_fmt(value)}")
    if name == "trap" and opts["kind"] == "analyse" and not opts.get("analyse"):
        raise InvalidInput("give the trap JSON to analyse (option 'analyse')")
    return args


def run_cli(args: list[str]) -> str:
    """Run ``partfeeder ARGS`` in this process; its stdout, or
    :class:`PartfeederError` with the one line it printed on stderr."""
    import click

    from partfeeder.cli.main import app

    out, err = io.StringIO(), io.StringIO()
    code: Any = 0
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = app(args, standalone_mode=False, prog_name="partfeeder") or 0
        except SystemExit as exc:
            code = exc.code
        except click.exceptions.Exit as exc:
            code = exc.exit_code
        except click.ClickException as exc:
            raise InvalidInput(exc.format_message().splitlines()[0]) from None
    if code:
        line = (err.getvalue().strip().splitlines() or ["error"])[0]
        raise PartfeederError(line.removeprefix("partfeeder: "))
    return out.getvalue()


def json_text(obj: dict[str, Any]) -> str:
    """``obj`` exactly as ``--json`` prints it."""
    from partfeeder.cli.common import _clean

    return json.dumps(_clean(obj), indent=2) + "\n"


def design_text(name: str, part_file: Path, options: dict[str, Any],
                aux_dir: Path) -> str:
    """The ``--json`` text of device ``name``'s design for the part in
    ``part_file`` with ``options`` (the command-line options), byte for byte
    what ``partfeeder NAME PART_FILE ... --json`` prints."""
    args = cli_args(name, part_file, options, aux_dir)
    return run_cli(args + ["--json"])


_ = math
