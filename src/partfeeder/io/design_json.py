"""The ``--json`` design objects of docs/formats.md, and reading them back.

Every design object carries ``schema``, ``part``, ``stable_orientations``,
``period``, ``final_orientation`` and ``verified``; device-specific fields are
added by the device's module.  Angles are radians.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from partfeeder.errors import InvalidDesign, InvalidInput
from partfeeder.geometry.part import Part
from partfeeder.io.parts import part_from_json

__all__ = ["common_fields", "load_design", "part_from_design", "MODEL_NOTE"]

#: one sentence per idealised model, printed with every design
MODEL_NOTE = {
    "push": "quasi-static frictionless pushing by a straight jaw (spec 2.1-2.2)",
    "squeeze": "quasi-static frictionless squeezing by a parallel-jaw gripper (Goldberg 1993)",
}


def _angle(a: float) -> float:
    return float(a % (2 * math.pi))


def common_fields(
    schema: str,
    part: Part,
    stable: Any,
    period: float,
    final: float,
    verified: bool,
    model: str,
) -> dict[str, Any]:
    """The fields every ``--json`` design object has (docs/formats.md)."""
    return {
        "schema": schema,
        "part": part.to_dict(),
        "stable_orientations": sorted(_angle(s) for s in
                                      np.asarray(stable, dtype=np.float64).ravel().tolist()),
        "period": float(period),
        "final_orientation": float(final % period) if period > 0 else float(final),
        "verified": bool(verified),
        "model": model,
    }


def load_design(path: str | Path) -> dict[str, Any]:
    """Read a design JSON file (as written by ``--json``), validated against
    the schema of its kind (:func:`partfeeder.io.schemas.validate_design`)."""
    from partfeeder.io.kinds import json_kind, require_kind

    p = Path(path)
    if p.exists():
        require_kind(p, "design")  # a mesh, a drawing, a folder, binary data, an empty file
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except RecursionError:
        raise InvalidDesign(f"design file {str(p)!r} is nested too deeply") from None
    except FileNotFoundError as exc:
        raise InvalidInput(f"cannot read design file {str(p)!r}: no such file") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidInput(f"cannot read design file {str(p)!r}: {exc}") from exc
    except json.JSONDecodeError as exc:
        raise InvalidDesign(
            f"design file {str(p)!r} is not valid JSON: {exc.msg} at line {exc.lineno}"
        ) from exc
    require_kind(p, "design", json_kind(data))  # a part, a trap file, a report
    if not isinstance(data, dict) or not isinstance(data.get("schema"), str):
        raise InvalidDesign(f"design file {str(p)!r} has no 'schema' field")
    from partfeeder.io.schemas import validate_design

    validate_design(data)
    return data


def part_from_design(data: dict[str, Any]) -> Part:
    """The part stored in a design object (its full polygon, or its hull)."""
    pd = data.get("part")
    if not isinstance(pd, dict):
        raise InvalidDesign("design has no 'part' object")
    verts = pd.get("vertices") or pd.get("hull")
    com = pd.get("center_of_mass") if pd.get("center_of_mass") is not None else None
    return part_from_json({"name": pd.get("name", "part"), "units": pd.get("units", "mm"),
                           "vertices": verts, "center_of_mass": com})
