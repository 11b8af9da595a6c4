"""Part catalogues: a folder of part files or a manifest (CSV or JSON).

A catalogue is read once, in the process that runs the batch, into a list
of :class:`Entry` records (one per part).  Nothing here loads geometry: the
part files are parsed by the workers (:mod:`partfeeder.batch.tasks`), so a
broken file becomes a row of results with its one-line error instead of
stopping the batch.

Folder
    Every file with a part suffix (``.json``, ``.dxf``, ``.svg`` planar or
    polyhedral JSON; ``.stl``, ``.obj``, ``.ply`` meshes) under the folder,
    recursively, in sorted order; hidden files and folders are skipped, and so
    is the results folder when it lies inside the catalogue.  A part's id is
    its path relative to the folder (``sub/bracket.dxf``).
Manifest
    A ``.csv`` file with a header, or a ``.json`` file holding a list of
    objects (or ``{"parts": [...]}``).  Columns / keys: ``path`` (required,
    relative to the manifest's folder), ``id``, ``name``, ``units``,
    ``center_of_mass`` (``[x, y]`` or ``[x, y, z]``; in CSV a JSON list or
    ``x;y[;z]``), ``chord_tolerance`` (arcs of DXF/SVG outlines) and
    ``options`` (per-device options, ``{"fences": {"friction": 0.3}}``; in
    CSV a JSON object); for STEP files ``solid``, ``face`` and ``plane``.  A
    part's id is its ``id``, else its ``name``, else its path; repeated ids get
    ``~2``, ``~3``, ...
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from partfeeder.errors import InvalidInput

__all__ = ["Entry", "PART_SUFFIXES", "read_catalogue"]

#: file suffixes a folder catalogue picks up (planar: json, dxf, svg; meshes: stl, obj,
#: ply; STEP solids: polyhedral devices take the solid, planar ones its footprint)
PART_SUFFIXES = (".json", ".dxf", ".svg", ".stl", ".obj", ".ply", ".step", ".stp")

_MANIFEST_KEYS = {"path", "id", "name", "units", "center_of_mass", "chord_tolerance", "options",
                  "solid", "face", "plane"}


@dataclass(frozen=True)
class Entry:
    """One part of a catalogue.

    Attributes
    ----------
    id : str
        Unique within the catalogue; names the part's rows and design files.
    path : Path
        The part file.
    name, units : str or None
        Overrides of the name and length units the file gives.
    center_of_mass : tuple of float or None
        Override of the centre of mass (part frame, part units).
    chord_tolerance : float or None
        Chord tolerance for arcs in DXF/SVG outlines (part units).
    options : dict
        Per-device options of this part (``{"fences": {"friction": 0.3}}``).
    solid, face, plane
        What of a STEP file is the part (:func:`partfeeder.io.step.load_step_part`:
        which solid, a planar face, the footprint's plane).
    problem : str or None
        Why the manifest row cannot be used (becomes the part's error rows).
    """

    id: str
    path: Path
    name: str | None = None
    units: str | None = None
    center_of_mass: tuple[float, ...] | None = None
    chord_tolerance: float | None = None
    options: dict[str, dict[str, Any]] = field(default_factory=dict)
    solid: int | str | None = None
    face: int | None = None
    plane: str | None = None
    problem: str | None = None

    def overrides(self) -> dict[str, Any]:
        """The manifest fields that change the part (for task keys)."""
        return {"name": self.name, "units": self.units,
                "center_of_mass": None if self.center_of_mass is None
                else list(self.center_of_mass),
                "chord_tolerance": self.chord_tolerance, "solid": self.solid,
                "face": self.face, "plane": self.plane}


def read_catalogue(source: str | Path, *, exclude: Iterable[Path] = ()) -> list[Entry]:
    """The entries of a catalogue: a folder, a manifest, or one part file.

    Parameters
    ----------
    source : path
        A folder (searched recursively), a ``.csv`` manifest, a ``.json``
        manifest (a list, or an object with ``parts``), or a single part file.
    exclude : paths
        Folders whose files are not parts (the results folder).

    Raises
    ------
    InvalidInput
        The catalogue does not exist, a manifest cannot be read or has no
        ``path`` column, or the catalogue holds no part files.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     _ = (Path(d) / "sub").mkdir()
    ...     _ = (Path(d) / "sub" / "a.json").write_text("{}")
    ...     _ = (Path(d) / "notes.txt").write_text("")
    ...     [e.id for e in read_catalogue(d)]
    ['sub/a.json']
    """
    src = Path(source)
    if src.is_dir():
        return _read_folder(src, [Path(p).resolve() for p in exclude])
    if not src.is_file():
        raise InvalidInput(f"catalogue {str(src)!r} is neither a folder nor a file")
    ext = src.suffix.lower()
    if ext == ".csv":
        return _entries(_read_csv(src), src.parent, str(src))
    if ext == ".json":
        data = _read_json(src)
        if isinstance(data, dict) and "parts" in data:
            data = data["parts"]
        if isinstance(data, list):
            return _entries(data, src.parent, str(src))
        return [Entry(id=src.name, path=src)]  # one part file
    if ext in PART_SUFFIXES:
        return [Entry(id=src.name, path=src)]
    raise InvalidInput(f"catalogue {str(src)!r}: use a folder, a .csv or .json manifest, or a "
                       "part file")


def _read_folder(root: Path, exclude: Sequence[Path]) -> list[Entry]:
    out = []
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root)
        if any(s.startswith(".") for s in rel.parts) or not p.is_file():
            continue
        if p.suffix.lower() not in PART_SUFFIXES:
            continue
        rp = p.resolve()
        if any(rp.is_relative_to(x) for x in exclude):
            continue
        out.append(Entry(id=rel.as_posix(), path=p))
    if not out:
        raise InvalidInput(f"catalogue folder {str(root)!r} holds no part files "
                           f"({', '.join(PART_SUFFIXES)})")
    return out


def _read_json(p: Path) -> Any:
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidInput(f"cannot read manifest {str(p)!r}: {exc}") from exc
    except json.JSONDecodeError as exc:
        raise InvalidInput(f"manifest {str(p)!r} is not valid JSON: {exc.msg} at line "
                           f"{exc.lineno}") from exc


def _read_csv(p: Path) -> list[dict[str, Any]]:
    try:
        with p.open(newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.DictReader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InvalidInput(f"cannot read manifest {str(p)!r}: {exc}") from exc
    out = []
    for r in rows:
        r = {(k or "").strip().lower(): (v or "").strip() for k, v in r.items() if k is not None}
        out.append({k: v for k, v in r.items() if v != ""})
    if rows and "path" not in {(k or "").strip().lower() for k in rows[0]}:
        raise InvalidInput(f"manifest {str(p)!r} has no 'path' column")
    return out


def _entries(rows: list[Any], base: Path, where: str) -> list[Entry]:
    if not rows:
        raise InvalidInput(f"manifest {where!r} lists no parts")
    out: list[Entry] = []
    seen: dict[str, int] = {}
    for i, r in enumerate(rows):
        line = f"{where} entry {i + 1}"
        if not isinstance(r, dict) or not isinstance(r.get("path"), str) or not r["path"]:
            raise InvalidInput(f"{line}: needs a 'path' (a part file)")
        path = Path(r["path"])
        path = path if path.is_absolute() else base / path
        problem = None
        unknown = sorted(set(r) - _MANIFEST_KEYS)
        try:
            if unknown:
                raise ValueError(f"unknown field(s) {', '.join(unknown)}; use "
                                 f"{', '.join(sorted(_MANIFEST_KEYS))}")
            com = _com(r.get("center_of_mass"))
            chord = _positive(r.get("chord_tolerance"), "chord_tolerance")
            options = _options(r.get("options"))
            solid, face = _solid(r.get("solid")), _index(r.get("face"), "face")
        except ValueError as exc:
            com, chord, options, problem = None, None, {}, f"{line}: {exc}"
            solid = face = None
        ident = str(r.get("id") or r.get("name") or r["path"])
        seen[ident] = seen.get(ident, 0) + 1
        if seen[ident] > 1:
            ident = f"{ident}~{seen[ident]}"
        out.append(Entry(
            id=ident, path=path,
            name=None if r.get("name") is None else str(r["name"]),
            units=None if r.get("units") is None else str(r["units"]),
            center_of_mass=com, chord_tolerance=chord, options=options, solid=solid, face=face,
            plane=None if r.get("plane") is None else str(r["plane"]), problem=problem))
    return out


def _com(v: Any) -> tuple[float, ...] | None:
    if v is None:
        return None
    if isinstance(v, str):
        s = v.strip()
        v = json.loads(s) if s.startswith("[") else [t for t in s.replace(",", ";").split(";")]
    try:
        c = tuple(float(x) for x in v)
    except (TypeError, ValueError):
        raise ValueError(f"center_of_mass {v!r} is not a list of numbers") from None
    if len(c) not in (2, 3) or not all(math.isfinite(x) for x in c):
        raise ValueError(f"center_of_mass {v!r} must be 2 or 3 finite numbers")
    return c


def _solid(v: Any) -> int | str | None:
    if v is None or isinstance(v, int):
        return v
    text = str(v).strip()
    return int(text) if text.lstrip("-").isdigit() else text


def _index(v: Any, what: str) -> int | None:
    if v is None:
        return None
    try:
        return int(v)
    except (TypeError, ValueError):
        raise ValueError(f"{what} {v!r} is not an integer") from None


def _positive(v: Any, what: str) -> float | None:
    if v is None:
        return None
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{what} {v!r} is not a number") from None
    if not (math.isfinite(x) and x > 0):
        raise ValueError(f"{what} must be a positive number, not {v!r}")
    return x


def _options(v: Any) -> dict[str, dict[str, Any]]:
    if v is None:
        return {}
    if isinstance(v, str):
        try:
            v = json.loads(v)
        except json.JSONDecodeError as exc:
            raise ValueError(f"options are not a JSON object: {exc.msg}") from None
    if not isinstance(v, dict) or not all(isinstance(o, dict) for o in v.values()):
        raise ValueError('options must be an object of per-device objects, e.g. '
                         '{"fences": {"friction": 0.3}}')
    return {str(k): dict(o) for k, o in v.items()}
