"""Load a planar part from a file, dispatching on its format.

Formats: JSON (``{"name", "vertices", "units", "center_of_mass"}``), DXF (a
closed polyline, see :mod:`partfeeder.io.dxf`) and SVG (a path, see
:mod:`partfeeder.io.svg`).  Every reader validates through
:meth:`partfeeder.geometry.Part.from_vertices`.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from typing import Any

from partfeeder.errors import InvalidInput, InvalidPart
from partfeeder.geometry.part import Part
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["load_part", "part_from_json", "json_part_from_bytes", "example_part",
           "DEFAULT_CHORD_TOLERANCE"]

#: default chord tolerance (part units) for discretising arcs in DXF and SVG
DEFAULT_CHORD_TOLERANCE = 0.05


def part_file(path: str | Path) -> Path:
    """The path of an existing part file (planar or polyhedral).

    Raises
    ------
    InvalidInput
        No such file.

    Examples
    --------
    >>> part_file("no/such/part.json")
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidInput: cannot read part file 'no/such/part.json': no such file
    """
    p = Path(path)
    if not p.is_file():
        raise InvalidInput(f"cannot read part file {str(p)!r}: no such file")
    return p


def read_part_json(p: Path) -> Any:
    """The parsed JSON of a part file (planar or polyhedral), unvalidated.

    Raises
    ------
    InvalidInput
        The file cannot be read, is not UTF-8, or is not valid JSON (the
        message names the line).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     f = Path(d) / "bad.json"
    ...     _ = f.write_text('{"vertices": [')
    ...     read_part_json(f)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidInput: part file '...bad.json' is not valid JSON: ... at line 1
    """
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except RecursionError:
        raise InvalidInput(f"part file {str(p)!r} is nested too deeply") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidInput(f"cannot read part file {str(p)!r}: {exc}") from exc
    except json.JSONDecodeError as exc:
        raise InvalidInput(
            f"part file {str(p)!r} is not valid JSON: {exc.msg} at line {exc.lineno}"
        ) from exc


def part_from_json(
    data: Any, *, default_name: str = "part", tol: Tolerance = DEFAULT_TOLERANCE
) -> Part:
    """Make a part from the JSON object of a part file.

    Examples
    --------
    >>> part_from_json({"name": "t", "vertices": [[0, 0], [1, 0], [0, 1]]}).name
    't'
    >>> part_from_json({"vertices": [[0, 0], [1, 0]]})
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidPart: part 'part' has 2 vertices; a polygon needs at least 3
    """
    if not isinstance(data, dict):
        raise InvalidPart("part file must hold a JSON object with a 'vertices' list")
    if "vertices" not in data:
        raise InvalidPart("part file has no 'vertices' list")
    name = str(data.get("name", default_name))
    units = str(data.get("units", "mm"))
    return Part.from_vertices(
        data["vertices"], name=name, units=units, center_of_mass=data.get("center_of_mass"), tol=tol
    )


def load_part(
    path: str | Path,
    *,
    chord_tolerance: float = DEFAULT_CHORD_TOLERANCE,
    tol: Tolerance = DEFAULT_TOLERANCE,
    solid: int | str | None = None,
    face: int | None = None,
    plane: str = "xy",
) -> Part:
    """Read a planar part from a ``.json``, ``.dxf``, ``.svg`` or STEP file.

    ``solid``, ``face`` and ``plane`` choose what of a STEP file is the part
    (:func:`partfeeder.io.step.load_step_part`: a solid's footprint on a
    plane, or one planar face); other formats ignore them.

    Raises
    ------
    InvalidInput
        The file cannot be read or has an unknown format.
    InvalidPart
        The polygon is malformed.
    """
    from partfeeder.io.kinds import json_kind, require_kind

    if Path(path).exists():
        require_kind(path, "part")  # a mesh, a folder, binary data, an empty file
    p = part_file(path)
    ext = p.suffix.lower()
    if ext == ".json":
        data = read_part_json(p)
        require_kind(path, "part", json_kind(data))  # a design, a trap file, a mesh
        return part_from_json(data, default_name=p.stem, tol=tol)
    if ext == ".dxf":
        from partfeeder.io.dxf import read_dxf_part

        return read_dxf_part(p, chord_tolerance=chord_tolerance, tol=tol)
    if ext == ".svg":
        from partfeeder.io.svg import read_svg_part

        return read_svg_part(p, chord_tolerance=chord_tolerance, tol=tol)
    if ext in (".step", ".stp"):
        from partfeeder.io.step import load_step_part

        return load_step_part(p, solid=solid, face=face, plane=plane,
                              chord_tolerance=chord_tolerance, tol=tol)
    raise InvalidInput(
        f"unknown part format {ext!r} for {str(p)!r}: use .json, .dxf, .svg or .step"
    )


#: what :func:`json_part_from_bytes` returns when it leaves the file to :func:`load_part`
_UNDECIDED: Any = object()


def json_part_from_bytes(
    path: str | Path, raw: bytes, data: Any = _UNDECIDED, *, tol: Tolerance = DEFAULT_TOLERANCE
) -> Part | None:
    """:func:`load_part` of the ``.json`` file ``path`` whose bytes ``raw``
    the caller has read already (and maybe parsed, ``data``: ``json.loads``
    of ``raw``), without reading it again: the same part, or the same error
    once the JSON is read.  ``None`` when the bytes are not plain UTF-8 JSON
    text (empty, binary, not UTF-8, a byte-order mark, not valid JSON):
    :func:`load_part` reads those and names their problem.

    Examples
    --------
    >>> json_part_from_bytes("t.json", b'{"vertices": [[0, 0], [1, 0], [0, 1]]}').name
    't'
    >>> json_part_from_bytes("t.json", b'{"vertices": [') is None
    True
    """
    from partfeeder.io.kinds import json_kind, require_kind

    # what load_part refuses before parsing (an empty file, binary data; see
    # partfeeder.io.kinds.path_kind) or reads as text differently from the bytes
    if not raw or b"\x00" in raw[:8192] or raw.startswith(b"\xef\xbb\xbf"):
        return None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        return None
    if data is _UNDECIDED:
        try:
            # the text mode's newline translation (load_part) changes only
            # whitespace or characters JSON strings cannot hold raw
            data = json.loads(text)
        except (ValueError, RecursionError):
            return None
    require_kind(path, "part", json_kind(data))  # a design, a trap file, a mesh
    return part_from_json(data, default_name=Path(path).stem, tol=tol)


def example_part() -> Part:
    """The embedded example part used by ``partfeeder demo`` (an L-bracket)."""
    text = resources.files("partfeeder").joinpath("data/example_part.json").read_text()
    return part_from_json(json.loads(text))
