"""partfeeder: sensorless part-feeder design from a part's geometry.

After R.-P. Berretty, *Geometric design of part feeders*, PhD thesis, Utrecht
University, 2000.  ``docs/ARCHITECTURE.md`` describes the layout; this module
is the front door: a small chosen API, imported on first use (``import
partfeeder`` itself stays cheap).

Parts: a planar :class:`Part` from its vertices, or from a file,

>>> import partfeeder as pf
>>> L = pf.Part.from_vertices([[0, 0], [60, 0], [60, 12], [24, 12], [24, 40], [8, 40], [0, 28]],
...                           name="L")
>>> from importlib.resources import files
>>> part = pf.load_part(files("partfeeder") / "data" / "example_part.json")
>>> part.name, part.units
('bracket', 'mm')
>>> pf.part_from_json({"name": "tri", "vertices": [[0, 0], [4, 0], [1, 2]]}).n
3

and a polyhedral one (:class:`Polyhedron`) from a mesh file:

>>> wedge = pf.load_polyhedron(files("partfeeder") / "data" / "example_wedge.json")
>>> wedge.name, wedge.n_facets > 4
('wedge', True)

One design function per device, each returning a :class:`Design` verified in
its exact model (``d.verification``) whose ``to_json()`` is what the CLI's
``--json`` prints:

>>> d = pf.design_push(L)
>>> d.to_json()["schema"], d.verification.verified
('partfeeder/push-plan@1', True)
>>> pf.design_squeeze(L).to_json()["schema"]
'partfeeder/squeeze-plan@1'
>>> pf.design_fences(L, friction=0.2).to_json()["friction"]
0.2
>>> pf.design_pull(L, trials=100).to_json()["schema"]
'partfeeder/pull-plan@1'
>>> pf.design_trap(L, "balcony").to_json()["kind"]
'balcony'
>>> sorted(pf.DEVICES) == sorted(["push", "squeeze", "fences", "pull", "trap", "jaw3d",
...                               "plates"])
True
>>> pf.design("push", L).to_json() == d.to_json()
True

(``design_jaw3d`` and ``design_plates`` take a :class:`Polyhedron`; their
examples are in :mod:`partfeeder.devices.jaw3d` and
:mod:`partfeeder.devices.plates`.)

The generic planner over monotonic transfer functions (spec Thm 3.5) that
every planar device plans with:

>>> from partfeeder.feeders.jaw import jaw_system
>>> pf.find_plan(jaw_system(L)).length == d.to_json()["pushes"]
True

Tolerances and errors:

>>> pf.Tolerance().angle
1e-09
>>> try:
...     pf.design_push(L, robust_extra=-1)
... except pf.InvalidInput as exc:
...     print(exc)
--robust-extra must be >= 0, not -1
>>> issubclass(pf.InternalCheckFailed, pf.PartfeederError)
True
>>> pf.__version__ == __import__("importlib.metadata").metadata.version("partfeeder")
True

(This file also makes ``partfeeder`` a regular package, so that doctest
modules such as ``partfeeder.io.dxf`` are not imported as top-level ``io.*``,
which would shadow the standard library.)
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from partfeeder.errors import (
    InternalCheckFailed,
    InvalidDesign,
    InvalidInput,
    InvalidPart,
    NoDesignExists,
    PartfeederError,
)
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance


def _version() -> str:
    """The installed distribution's version, looked up on first use of
    ``__version__`` (reading the package metadata costs start-up time)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("partfeeder")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0+unknown"

#: name -> module of the names imported on first use
_LAZY = {
    "Part": "partfeeder.geometry.part",
    "Polyhedron": "partfeeder.geometry.polyhedron",
    "load_part": "partfeeder.io.parts",
    "part_from_json": "partfeeder.io.parts",
    "load_polyhedron": "partfeeder.io.mesh",
    "DEVICES": "partfeeder.devices",
    "Design": "partfeeder.devices",
    "Verification": "partfeeder.devices",
    "design": "partfeeder.devices",
    "get_device": "partfeeder.devices",
    "design_push": "partfeeder.devices.push",
    "design_squeeze": "partfeeder.devices.squeeze",
    "design_fences": "partfeeder.devices.fences",
    "design_pull": "partfeeder.devices.pull",
    "design_trap": "partfeeder.devices.trap",
    "design_jaw3d": "partfeeder.devices.jaw3d",
    "design_plates": "partfeeder.devices.plates",
    "find_plan": "partfeeder.planning",
}

__all__ = [
    "__version__",
    "Part",
    "Polyhedron",
    "load_part",
    "part_from_json",
    "load_polyhedron",
    "DEVICES",
    "Design",
    "Verification",
    "design",
    "get_device",
    "design_push",
    "design_squeeze",
    "design_fences",
    "design_pull",
    "design_trap",
    "design_jaw3d",
    "design_plates",
    "find_plan",
    "Tolerance",
    "DEFAULT_TOLERANCE",
    "PartfeederError",
    "InvalidPart",
    "InvalidInput",
    "InvalidDesign",
    "NoDesignExists",
    "InternalCheckFailed",
]

if TYPE_CHECKING:  # pragma: no cover
    from partfeeder.devices import DEVICES, Design, Verification, design, get_device
    from partfeeder.devices.fences import design_fences
    from partfeeder.devices.jaw3d import design_jaw3d
    from partfeeder.devices.plates import design_plates
    from partfeeder.devices.pull import design_pull
    from partfeeder.devices.push import design_push
    from partfeeder.devices.squeeze import design_squeeze
    from partfeeder.devices.trap import design_trap
    from partfeeder.geometry.part import Part
    from partfeeder.geometry.polyhedron import Polyhedron
    from partfeeder.io.mesh import load_polyhedron
    from partfeeder.io.parts import load_part, part_from_json
    from partfeeder.planning import find_plan


def __getattr__(name: str) -> Any:
    if name == "__version__":
        return _version()
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'partfeeder' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
