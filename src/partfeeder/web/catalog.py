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
from pathlib import Path
from typing import Any

from partfeeder.errors import InvalidInput, PartfeederError

__all__ = ["DEVICE_NAMES", "devices", "part_kind", "parse", "Request", "design",
           "design_text", "cli_args", "run_cli", "json_text"]

#: every device the app offers, in the order of the page
DEVICE_NAMES = ("push", "squeeze", "fences", "pull", "trap", "jaw3d", "plates")

#: options for reading the part file, by part kind: name -> (default, JSON schema)
LOAD_OPTIONS: dict[str, dict[str, tuple[Any, dict[str, Any]]]] = {
    "planar": {"chord_tolerance": (0.05, {
        "type": "number", "title": "Chord Tolerance",
        "description": "Chord tolerance for arcs in DXF/SVG outlines, part units (the "
                       "largest sagitta)."})},
    "polyhedral": {"units": ("mm", {
        "type": "string", "title": "Units", "description": "Length units of the mesh file."})},
}

_ANALYSE = {"type": "string", "title": "Analyse",
            "description": "Kind 'analyse': the trap to analyse, as JSON (a trap design written "
                           "by --json, or {\"kind\", \"parameters\"}); its orientations are "
                           "classified exactly (spec 6.2)."}


def _choices() -> dict[tuple[str, str], tuple[str, ...]]:
    from partfeeder.feeders.gripper import KINDS as GRASPS
    from partfeeder.traps import KINDS as TRAPS

    return {("squeeze", "grasp"): tuple(GRASPS), ("trap", "kind"): (*TRAPS, "analyse"),
            ("fences", "algorithm"): ("output-sensitive", "graph", "bfs")}


def part_kind(name: str) -> str:
    """``"planar"`` or ``"polyhedral"``: the parts device ``name`` takes."""
    from partfeeder.devices import get_device

    return get_device(name).part_kind


def devices() -> list[dict[str, Any]]:
    """Every device: name, part kind, one-line summary, thesis section and the
    JSON schema of the form (its options plus the additions above)."""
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
                    props[key].setdefault("default", "gap")
        if name == "trap":
            props["analyse"] = {"anyOf": [_ANALYSE, {"type": "null"}], "default": None,
                                "title": "Analyse", "description": _ANALYSE["description"]}
        for key, (default, sch) in LOAD_OPTIONS[dev.part_kind].items():
            props[key] = {**sch, "default": default}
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


def parse(device: str, options: dict[str, Any] | None) -> Request:
    """Validate the options of a design request (``None`` or ``""`` means the
    default) by the device's model; raises :class:`InvalidInput` (one line)."""
    from partfeeder.devices import get_device

    dev = get_device(device)
    given = {k: v for k, v in (options or {}).items() if v is not None and v != ""}
    load = {}
    for key, (default, sch) in LOAD_OPTIONS[dev.part_kind].items():
        value = given.pop(key, default)
        if sch["type"] == "number":
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InvalidInput(f"{device} option {key!r}: not a number (got {value!r})")
            value = float(value)
        load[key] = value if sch["type"] != "string" else str(value)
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
        if isinstance(value, bool):
            if value:
                args.append(flag)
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
