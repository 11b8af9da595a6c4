"""What kind of file a path is, and one-line refusals of the wrong kind.

Every command reads one kind of file: a planar part (``push``, ``squeeze``,
``fences``, ``pull``, ``trap``), a polyhedral part (``jaw3d``, ``plates``), a
design written by ``--json`` (``simulate``, ``validate``), a trap file
(``trap --analyse``) or a catalogue (``batch``).  Given a file of another
kind, the readers refuse it in one line that says what the file is, what was
expected and which command takes it, e.g.::

    fence.json is a fences design, not a planar part: give it to
    `partfeeder simulate` or `partfeeder validate`

instead of a decoding error or, worse, a design for the wrong thing.  The
kind is sniffed cheaply: the folder/empty/binary checks read at most 8 KiB;
JSON files are classified from their already parsed content
(:func:`json_kind`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from partfeeder.errors import InvalidInput

__all__ = ["FileKind", "EXPECTED", "path_kind", "json_kind", "require_kind"]

#: what each reader expects, as printed
EXPECTED = {
    "part": "a planar part (.json, .dxf, .svg or .step)",
    "mesh": "a polyhedral part (.stl, .obj, .ply, .json or .step)",
    "design": "a design (the --json output of a design command)",
    "trap": "a trap file ({\"kind\", \"parameters\"}) or a trap design",
    "catalogue": "a catalogue (a folder of parts, a .csv or .json manifest, or a part file)",
}

#: the kinds of trap files (:data:`partfeeder.io.schemas.TRAP_PARAMETERS`, which
#: imports pydantic; a test keeps the two equal)
TRAP_KINDS = ("balcony", "reverse-balcony", "balcony-pair", "gap", "canyon", "slot", "polygon")

_PLANAR_COMMANDS = ("push", "squeeze", "fences", "pull", "trap")
_MESH_COMMANDS = ("jaw3d", "plates")

#: design schema -> the device's name in messages
_DESIGN_NAMES = {
    "partfeeder/push-plan@1": "push plan",
    "partfeeder/squeeze-plan@1": "squeeze plan",
    "partfeeder/fence-design@1": "fences design",
    "partfeeder/pull-plan@1": "pull plan",
    "partfeeder/trap-design@1": "trap design",
    "partfeeder/plate-design@1": "plates design",
    "partfeeder/jaw3d-plan@1": "jaw3d plan",
}

#: report schemas -> (what it is, the command that wrote it)
_REPORTS = {
    "partfeeder/simulation@1": ("a simulation report", "partfeeder simulate --json"),
    "partfeeder/validation@1": ("a validation report", "partfeeder validate"),
    "partfeeder/batch@1": ("a batch summary", "partfeeder batch --json"),
}


@dataclass(frozen=True)
class FileKind:
    """What a file is.

    ``kind`` is one of ``part``, ``mesh``, ``step`` (a part of either kind),
    ``design``, ``trap``, ``report``, ``manifest``, ``folder``, ``empty``,
    ``binary`` or ``unknown`` (left to the reader, whose own message is then
    the one line); ``label`` says it in words ("a fences design") and
    ``commands`` are the commands that take it.
    """

    kind: str
    label: str
    commands: tuple[str, ...] = ()
    schema: str | None = None


def _cmds(names: tuple[str, ...]) -> str:
    """``give it to `partfeeder a`, `partfeeder b` or `partfeeder c```."""
    quoted = [f"`partfeeder {n}`" for n in names]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " or " + quoted[-1]


def json_kind(data: Any) -> FileKind:
    """The kind of a parsed JSON document.

    Examples
    --------
    >>> json_kind({"vertices": [[0, 0], [1, 0], [0, 1]]}).kind
    'part'
    >>> json_kind({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]}).label
    'a polyhedral part (mesh)'
    >>> json_kind({"schema": "partfeeder/fence-design@1"}).label
    'a fences design'
    >>> json_kind({"kind": "gap", "parameters": {"length": 3}}).commands
    ('trap PART --analyse FILE',)
    """
    rows = data.get("parts") if isinstance(data, dict) else data
    if isinstance(rows, list) and rows and all(isinstance(r, dict) and "path" in r for r in rows):
        return FileKind("manifest", "a catalogue manifest", ("batch",))
    if not isinstance(data, dict):
        return FileKind("unknown", "JSON that is not a partfeeder file")
    schema = data.get("schema")
    if isinstance(schema, str) and schema in _DESIGN_NAMES:
        cmds: tuple[str, ...] = ("simulate", "validate")
        if schema == "partfeeder/trap-design@1":
            cmds += ("trap PART --analyse FILE",)
        return FileKind("design", f"a {_DESIGN_NAMES[schema]}", cmds, schema)
    if isinstance(schema, str) and schema in _REPORTS:
        label, writer = _REPORTS[schema]
        return FileKind("report", f"{label} (written by `{writer}`)", (), schema)
    if isinstance(schema, str):
        return FileKind("unknown", f"a file of schema {schema!r}", (), schema)
    if data.get("kind") in TRAP_KINDS:
        return FileKind("trap", "a trap file", ("trap PART --analyse FILE",))
    verts = data.get("vertices")
    if isinstance(verts, list) and verts and isinstance(verts[0], list | tuple):
        if len(verts[0]) == 3 or "faces" in data:
            return FileKind("mesh", "a polyhedral part (mesh)", _MESH_COMMANDS)
        if len(verts[0]) == 2:
            return FileKind("part", "a planar part", _PLANAR_COMMANDS)
    return FileKind("unknown", "a JSON object that is not a partfeeder file")


def path_kind(path: str | Path) -> FileKind:
    """The kind of a file from cheap checks: a folder, an empty file, binary
    data (NUL bytes or not UTF-8 in the first 8 KiB, in a format that is
    text), or its extension.  JSON content is not read: ``unknown`` for
    ``.json`` (classify the parsed content with :func:`json_kind`).

    Examples
    --------
    >>> path_kind(".").kind
    'folder'
    >>> path_kind("bracket.stl").label   # by extension (the file need not exist)
    'a polyhedral part (mesh)'
    """
    p = Path(path)
    if p.is_dir():
        return FileKind("folder", "a folder", ("batch",))
    ext = p.suffix.lower()
    if p.is_file():
        try:
            with p.open("rb") as fh:
                head = fh.read(8192)
        except OSError:
            head = None
        if head is not None and not head:
            return FileKind("empty", "an empty file")
        binary_ok = ext in (".stl", ".ply") or (ext == ".dxf"
                                                and head is not None
                                                and head.startswith(b"AutoCAD Binary DXF"))
        if head is not None and not binary_ok and _is_binary(head):
            return FileKind("binary", "binary data (not UTF-8 text)")
    if ext in (".stl", ".obj", ".ply"):
        return FileKind("mesh", "a polyhedral part (mesh)", _MESH_COMMANDS)
    if ext in (".dxf", ".svg"):
        return FileKind("part", "a planar part", _PLANAR_COMMANDS)
    if ext in (".step", ".stp"):
        return FileKind("step", "a STEP part", _PLANAR_COMMANDS + _MESH_COMMANDS)
    if ext == ".csv":
        return FileKind("manifest", "a catalogue manifest", ("batch",))
    return FileKind("unknown", "a file of unknown kind")


def _is_binary(head: bytes) -> bool:
    if b"\x00" in head:
        return True
    import codecs

    try:
        codecs.getincrementaldecoder("utf-8")().decode(head, final=False)
    except UnicodeDecodeError:
        return True
    return False


#: what each reader accepts besides its own kind
_ACCEPTS = {
    "part": {"part", "step", "unknown"},
    "mesh": {"mesh", "step", "unknown"},
    "design": {"design", "unknown"},
    "trap": {"trap", "unknown"},
    "catalogue": {"part", "mesh", "step", "manifest", "folder", "unknown"},
}


def require_kind(path: str | Path, want: str, kind: FileKind | None = None) -> None:
    """Refuse a file that is not of kind ``want`` (a key of :data:`EXPECTED`)
    in one line naming what it is, what was expected and the command that
    takes it.  ``kind`` defaults to :func:`path_kind`; readers of JSON pass
    :func:`json_kind` of the parsed content.

    Raises
    ------
    InvalidInput
        The file is of another kind.

    Examples
    --------
    >>> require_kind("fence.json", "part", json_kind({"schema": "partfeeder/fence-design@1"}))
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidInput: fence.json is a fences design, not a planar part (.json, .dxf, .svg or .step): give it to `partfeeder simulate` or `partfeeder validate`
    """  # noqa: E501
    k = path_kind(path) if kind is None else kind
    ok = _ACCEPTS[want]
    if k.kind in ok or (want == "trap" and k.schema == "partfeeder/trap-design@1"):
        return
    msg = f"{path} is {k.label}, not {EXPECTED[want]}"
    if k.commands:
        msg += f": give it to {_cmds(k.commands)}"
    elif k.kind == "report":
        msg += ": it is an output, not an input of any command"
    raise InvalidInput(msg)


def require_catalogue(path: str | Path) -> None:
    """Refuse a catalogue (``partfeeder batch``) that is a design, a trap
    file, a report, binary data or an empty file, in one line; folders,
    manifests and part files pass (and JSON that does not parse is left to
    the catalogue reader, whose message names the line).

    Raises
    ------
    InvalidInput
        The file is of another kind.
    """
    p = Path(path)
    if not p.is_file():
        return
    require_kind(p, "catalogue")
    if p.suffix.lower() == ".json":
        import json

        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, ValueError, RecursionError):
            return
        require_kind(p, "catalogue", json_kind(data))
