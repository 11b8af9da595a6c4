"""The devices as the web app offers them, over :mod:`partfeeder.devices`.

Each device's form is the JSON schema of its pydantic options model
(``dev.options.model_json_schema()``), with three additions the page needs:

- the option of reading the part file (``chord_tolerance`` for DXF/SVG
  outlines, ``units`` for meshes), which the command line takes besides the
  device's options;
- the choices of the options whose values are names (``grasp``, ``kind``,
  ``algorithm``), so that the page offers them as a list;
- for traps, the kind ``analyse`` with an ``analyse`` field holding a trap
  JSON: the exact analysis of a given trap (``partfeeder trap --analyse``).

:func:`design_text` designs through :func:`partfeeder.devices.design` and
returns the JSON text exactly as ``partfeeder <command> PART --json`` prints
it; :func:`cli_args` gives the command line of the same design, which the
files job runs with ``--out``.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
from pathlib import Path
from typing import Any

from partfeeder.errors import InvalidInput, PartfeederError

__all__ = ["DEVICE_NAMES", "devices", "part_kind", "parse", "Request", "design", "physics_checked",
           "design_text", "cli_args", "run_cli", "json_text"]

#: every device the app offers, in the order of the page
DEVICE_NAMES = ("push", "squeeze", "fences", "pull", "trap", "jaw3d", "plates")

#: options for reading the part file, by part kind: name -> (default, JSON schema);
#: the command line's ``--chord-tolerance``, ``--units``, ``--solid``, ``--face``,
#: ``--plane`` with their defaults
_SOLID = {"anyOf": [{"type": "string"}, {"type": "null"}], "title": "Solid",
          "description": "STEP files: the solid to use, by index (from 0) or product name; "
                         "needed when the file holds several."}
LOAD_OPTIONS: dict[str, dict[str, tuple[Any, dict[str, Any]]]] = {
    "planar": {
        "chord_tolerance": (0.05, {
            "type": "number", "title": "Chord Tolerance", "minimum": 0,
            "description": "Chord tolerance for arcs in DXF/SVG/STEP outlines, part units "
                           "(the largest sagitta)."}),
        "solid": (None, _SOLID),
        "face": (None, {"anyOf": [{"type": "integer"}, {"type": "null"}], "title": "Face",
                        "minimum": 0,
                        "description": "STEP files: use planar face N (from 0) of the solid, "
                                       "seen from outside, instead of its footprint."}),
        "plane": ("xy", {"type": "string", "title": "Plane", "enum": ["xy", "yz", "zx"],
                         "description": "STEP files: the plane of the solid's footprint: xy "
                                        "(seen from +z), yz (from +x) or zx (from +y)."}),
    },
    "polyhedral": {
        "units": ("mm", {"type": "string", "title": "Units",
                         "description": "Length units of the mesh file."}),
        "solid": (None, _SOLID),
        "chord_tolerance": (None, {
            "anyOf": [{"type": "number"}, {"type": "null"}], "title": "Chord Tolerance",
            "minimum": 0,
            "description": "STEP files: largest distance between the surface and its "
                           "triangles, in the file's units (default: 0.2 % of the solid's "
                           "size)."}),
    },
}

#: units read from an option's description (the models say them in words)
_UNITS = (("part units/s", "units/s"), ("part units", "units"), ("degrees", "°"),
          ("dimensionless", "–"), ("a count", "count"))


def _unit(description: str) -> str | None:
    """The unit an option's description states (``None`` if it states none)."""
    for words, unit in _UNITS:
        if words in description:
            return unit
    return None


def _minimum(description: str) -> float | None:
    """The lower bound ``>= N`` an option's description states."""
    m = re.search(r">=\s*(-?\d+(?:\.\d+)?)(?!\d|\.\d|%)", description)
    return float(m.group(1)) if m else None


_ANALYSE = {"type": "string", "title": "Analyse",
            "description": "Kind 'analyse': the trap to analyse, as JSON (a trap design written "
                           "by --json, or {\"kind\", \"parameters\"}); its orientations are "
                           "classified exactly (spec 6.2)."}


def _choices() -> dict[tuple[str, str], tuple[str, ...]]:
    from partfeeder.devices import get_device
    from partfeeder.feeders.gripper import KINDS as GRASPS
    from partfeeder.traps import KINDS as TRAPS

    kinds = _enum(str(get_device("trap").options.model_fields["kind"].description)) or []
    kinds += [k for k in TRAPS if k not in kinds]
    return {("squeeze", "grasp"): tuple(GRASPS), ("trap", "kind"): (*kinds, "analyse")}


def part_kind(name: str) -> str:
    """``"planar"`` or ``"polyhedral"``: the parts device ``name`` takes."""
    from partfeeder.devices import get_device

    return get_device(name).part_kind


def _enum(description: str) -> list[str] | None:
    """The names an option's description lists first (``"a | b | c: ..."``)."""
    m = re.match(r"\s*([a-z][\w-]*(?:\s*\|\s*[a-z][\w-]*)+)\s*[:(]", description)
    return [x.strip() for x in m.group(1).split("|")] if m else None


def _annotate(props: dict[str, Any]) -> None:
    """Add the unit (``x-unit``), the lower bound (``minimum``) and the
    choices (``enum``) an option's description states, so that the form shows
    what the model says (and nothing the page would have to repeat)."""
    for prop in props.values():
        text = str(prop.get("description") or "")
        unit = _unit(text)
        if unit is not None:
            prop.setdefault("x-unit", unit)
        low = _minimum(text)
        if low is not None:
            prop.setdefault("minimum", low)
        names = _enum(text)
        if names is not None and "enum" not in prop:
            prop["enum"] = names


def devices() -> list[dict[str, Any]]:
    """Every device: name, part kind, one-line summary, thesis section and the
    JSON schema of the form (its options plus the additions above).

    Every ``default`` is the default of the device's options model (the
    command line's default: ``null`` where the command line computes it, as
    the description says); a required option without a default (the trap's
    ``kind``) gets the page's choice in ``x-default``.
    """
    from partfeeder.devices import DEVICES

    choices = _choices()
    out = []
    for name, dev in DEVICES.items():
        schema = dev.options.model_json_schema()
        props = schema.setdefault("properties", {})
        for (dname, key), values in choices.items():
            if dname == name and key in props:
                props[key] = {**props[key], "enum": list(values)}
        if name == "trap":
            props["kind"]["x-default"] = "gap"
            props["analyse"] = {"anyOf": [_ANALYSE, {"type": "null"}], "default": None,
                                "title": "Analyse", "description": _ANALYSE["description"]}
        for key, (default, sch) in LOAD_OPTIONS[dev.part_kind].items():
            props[key] = {**sch, "default": default, "x-load": True}
        _annotate(props)
        out.append({"name": name, "part_kind": dev.part_kind, "summary": dev.summary,
                    "section": dev.section, "options": schema})
    return out


class Request:
    """A validated design request: the device's options (its model), the
    options of reading the part, and the trap JSON to analyse (or ``None``)."""

    def __init__(self, device: str, options: Any, load: dict[str, Any],
                 analyse: str | None) -> None:
        self.device = device
        self.options = options
        self.load = load
        self.analyse = analyse


def _load_value(device: str, key: str, value: Any, sch: dict[str, Any]) -> Any:
    """A file-reading option checked against its schema (one line if bad)."""
    if value is None:
        return None
    types = {t["type"] for t in sch.get("anyOf", [])} or {sch["type"]}
    if types & {"number", "integer"}:
        integer = "integer" in types
        if isinstance(value, bool) or not isinstance(value, int | float) or \
                (integer and not float(value).is_integer()):
            what = "an integer" if integer else "a number"
            raise InvalidInput(f"{device} option {key!r}: not {what} (got {value!r})")
        value = int(value) if integer else float(value)
        if value < sch.get("minimum", -math.inf):
            raise InvalidInput(f"{device} option {key!r} must be >= {sch['minimum']:g}, "
                               f"not {value:g}")
        return value
    value = str(value)
    if "enum" in sch and value not in sch["enum"]:
        raise InvalidInput(f"{device} option {key!r}: {value!r} is not one of "
                           f"{', '.join(sch['enum'])}")
    return value


def parse(device: str, options: dict[str, Any] | None) -> Request:
    """Validate the options of a design request (``None`` or ``""`` means the
    default) by the device's model; raises :class:`InvalidInput` (one line)."""
    from partfeeder.devices import get_device

    dev = get_device(device)
    given = {k: v for k, v in (options or {}).items() if v is not None and v != ""}
    load = {key: _load_value(device, key, given.pop(key, default), sch)
            for key, (default, sch) in LOAD_OPTIONS[dev.part_kind].items()}
    analyse = None
    if dev.name == "trap":
        text = given.pop("analyse", None)
        if given.get("kind") == "analyse":
            if not text:
                raise InvalidInput("kind 'analyse': give the trap JSON to analyse (option "
                                   "'analyse')")
            analyse = str(text)
            given.pop("kind")
            allowed = {"track_width"}
            extra = sorted(set(given) - allowed - {"feed", "vertices", "seed"})
            if extra:
                raise InvalidInput(f"unknown option {extra[0]!r} for device 'trap'")
            given = {k: v for k, v in given.items() if k in allowed}
            return Request(device, given, load, analyse)
    return Request(device, dev.parse_options(given), load, analyse)


def physics_checked(req: Request) -> bool:
    """Whether the design runs a physics check before it is returned (plates
    in MuJoCo unless ``physics`` is off; fences in pymunk unless
    ``physics_trials`` is 0): such designs take minutes, and get the server's
    longer time limit."""
    if req.analyse is not None:
        return False
    if req.device == "plates":
        return bool(getattr(req.options, "physics", False))
    if req.device == "fences":
        return getattr(req.options, "physics_trials", None) != 0
    return False


def json_text(obj: dict[str, Any]) -> str:
    """``obj`` exactly as ``--json`` prints it."""
    from partfeeder.io.jsonable import jsonable

    return json.dumps(jsonable(obj), indent=2) + "\n"


def design(req: Request, part: Any, source: str) -> Any:
    """The :class:`partfeeder.devices.Design` of the request for ``part``
    (``source``: the part file's name, recorded by designs that keep it)."""
    from partfeeder.devices import design as make

    if req.analyse is not None:
        from partfeeder.devices.trap import analyse_trap

        try:
            trap = json.loads(req.analyse)
        except json.JSONDecodeError as exc:
            raise InvalidInput(f"the trap to analyse is not valid JSON: {exc.msg} at line "
                               f"{exc.lineno}") from None
        return analyse_trap(part, trap, track_width=req.options.get("track_width"))
    return make(req.device, part, req.options, source=source)


def design_text(req: Request, part: Any, source: str) -> str:
    """The ``--json`` text of the request's design: byte for byte what
    ``partfeeder DEVICE SOURCE ... --json`` prints."""
    return json_text(design(req, part, source).to_json())


def _flag_value(v: Any) -> str:
    if isinstance(v, list | tuple):
        return ",".join(_flag_value(x) for x in v)
    return str(v)


def cli_args(req: Request, part_file: Path, aux_dir: Path) -> list[str]:
    """The ``partfeeder`` command line of the request (without ``--json`` or
    ``--out``); options at their defaults are left out."""
    from partfeeder.devices import get_device

    dev = get_device(req.device)
    args = [req.device, str(part_file)]
    if req.analyse is not None:
        trap_file = aux_dir / "trap.json"
        trap_file.write_text(req.analyse, encoding="utf-8")
        args += ["--analyse", str(trap_file)]
        values: dict[str, Any] = dict(req.options)
        defaults: dict[str, Any] = {}
    else:
        values = req.options.model_dump()
        defaults = {k: f.default for k, f in dev.options.model_fields.items()}
    values.update(req.load)
    defaults.update({k: d for k, (d, _) in LOAD_OPTIONS[dev.part_kind].items()})
    for key, value in values.items():
        required = key not in defaults
        if value is None or (not required and value == defaults[key]):
            continue
        flag = "--" + key.replace("_", "-")
        if isinstance(value, bool):  # typer's --flag / --no-flag
            args.append(flag if value else "--no-" + flag[2:])
        else:
            args.append(f"{flag}={_flag_value(value)}")
    return args


def run_cli(args: list[str]) -> str:
    """Run ``partfeeder ARGS`` in this process (its console entry point); its
    stdout, or :class:`PartfeederError` with the one line it printed on
    stderr (without the ``partfeeder:`` prefix)."""
    from partfeeder.cli.main import main

    out, err = io.StringIO(), io.StringIO()
    code: Any = 0
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(list(args))
        except SystemExit as exc:
            code = exc.code
    if code:
        line = (err.getvalue().strip().splitlines() or ["error"])[0]
        raise PartfeederError(line.removeprefix("partfeeder: "))
    return out.getvalue()
