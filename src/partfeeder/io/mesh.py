"""Reading polyhedral parts: STL, OBJ, PLY (via trimesh) and JSON vertex lists.

JSON (docs/formats.md, "Polyhedral parts"): ``{"name", "vertices": [[x, y, z],
...], "faces": [[i, j, k], ...], "center_of_mass", "units"}``; ``faces`` and
``center_of_mass`` are optional (without faces the part is the convex hull of
the vertices).  Meshes are read in the file's frame and units; every reader
validates through :meth:`partfeeder.geometry.polyhedron.Polyhedron.from_mesh`.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from partfeeder.errors import InvalidInput, InvalidPart
from partfeeder.geometry.polyhedron import Polyhedron
from partfeeder.io.parts import part_file, read_part_json
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["load_polyhedron", "polyhedron_from_json", "example_polyhedron", "MESH_FORMATS"]

MESH_FORMATS = (".stl", ".obj", ".ply", ".json")


def polyhedron_from_json(
    data: Any, *, default_name: str = "part", tol: Tolerance = DEFAULT_TOLERANCE
) -> Polyhedron:
    """A polyhedron from the JSON object of a part file.

    Examples
    --------
    >>> tet = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> p = polyhedron_from_json({"name": "t", "vertices": tet})
    >>> p.name, p.n_facets
    ('t', 4)
    >>> polyhedron_from_json({"vertices": [[0, 0], [1, 0], [0, 1]]})
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidPart: part 'part': vertices must be a list of [x, y, z] triples
    """
    if not isinstance(data, dict) or "vertices" not in data:
        raise InvalidPart("part file must hold a JSON object with a 'vertices' list")
    return Polyhedron.from_mesh(
        data["vertices"],
        data.get("faces"),
        name=str(data.get("name", default_name)),
        units=str(data.get("units", "mm")),
        center_of_mass=data.get("center_of_mass"),
        tol=tol,
    )


def load_polyhedron(
    path: str | Path,
    *,
    units: str = "mm",
    tol: Tolerance = DEFAULT_TOLERANCE,
    solid: int | str | None = None,
    chord_tolerance: float | None = None,
) -> Polyhedron:
    """Read a polyhedral part from ``.stl``, ``.obj``, ``.ply``, ``.json`` or
    ``.step``/``.stp`` (one solid, chosen by ``solid`` when the file holds
    several, tessellated within ``chord_tolerance``; see
    :func:`partfeeder.io.step.load_step_polyhedron`).

    Mesh files are merged on identical vertex coordinates (STL stores every
    triangle separately) and then validated: watertight, consistently wound,
    outward, non-degenerate.

    Raises
    ------
    InvalidInput
        Missing or unreadable file, unknown format.
    InvalidPart
        A malformed mesh (the message says what is wrong).
    """
    from partfeeder.io.kinds import json_kind, require_kind

    if Path(path).exists():
        require_kind(path, "mesh")  # a planar drawing, a folder, binary data, an empty file
    p = part_file(path)
    ext = p.suffix.lower()
    if ext == ".json":
        data = read_part_json(p)
        require_kind(path, "mesh", json_kind(data))  # a planar part, a design, a trap file
        return polyhedron_from_json(data, default_name=p.stem, tol=tol)
    if ext in (".step", ".stp"):
        from partfeeder.io.step import load_step_polyhedron

        return load_step_polyhedron(p, solid=solid, chord_tolerance=chord_tolerance,
                                    units=units, tol=tol)
    if ext not in MESH_FORMATS:
        raise InvalidInput(
            f"unknown mesh format {ext!r} for {str(p)!r}: use .stl, .obj, .ply, .json or .step"
        )
    import trimesh

    try:
        m = trimesh.load(str(p), force="mesh", process=False)
    except Exception as exc:  # noqa: BLE001 - trimesh raises many types for bad files
        raise InvalidInput(f"cannot read mesh {str(p)!r}: {type(exc).__name__}: {exc}") from exc
    v = np.asarray(getattr(m, "vertices", np.zeros((0, 3))), dtype=np.float64)
    f = np.asarray(getattr(m, "faces", np.zeros((0, 3))), dtype=np.int64)
    if len(v) == 0 or len(f) == 0:
        raise InvalidPart(f"mesh {str(p)!r} has no triangles")
    # merge identical vertices (exact coordinates), keep the winding
    uniq, inv = np.unique(v, axis=0, return_inverse=True)
    f = inv.reshape(-1)[f]
    return Polyhedron.from_mesh(uniq, f, name=p.stem, units=units, tol=tol)


def example_polyhedron(name: str = "wedge") -> Polyhedron:
    """An embedded example part: ``"wedge"`` (an asymmetric 7-vertex hull, JSON)
    or ``"bracket"`` (an extruded L-bracket, STL).

    Examples
    --------
    >>> example_polyhedron().name
    'wedge'
    """
    files = {"wedge": "data/example_wedge.json", "bracket": "data/example_bracket.stl"}
    if name not in files:
        raise InvalidInput(f"no example polyhedron {name!r}; choose from {sorted(files)}")
    ref = resources.files("partfeeder").joinpath(files[name])
    with resources.as_file(ref) as path:
        return load_polyhedron(path)
