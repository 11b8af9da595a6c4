"""Schemas of the design files (``--json`` output read back by ``simulate``
and ``validate``), checked before any field is used.

One :mod:`pydantic` model per design schema: every number is finite and in
its range (angles in radians, a period ``2*pi/q`` for an integer ``q``, a
final orientation within one period), every list has a bounded length
(:data:`partfeeder.limits.LIMITS`), and fields that re-simulation does not
read are checked too (a design file saying ``"verified": true`` with a period
of ``-1`` is refused, not re-simulated).  Unknown extra fields are allowed
(newer writers may add some).

Examples
--------
>>> validate_design({"schema": "partfeeder/push-plan@1", "period": -1.0})  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
partfeeder.errors.InvalidDesign: design (partfeeder/push-plan@1) is missing or has a bad field: ...
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    ValidationError,
    model_validator,
)

from partfeeder.angles import TWO_PI
from partfeeder.errors import InvalidDesign
from partfeeder.limits import LIMITS
from partfeeder.tolerance import DEFAULT_TOLERANCE, ROUNDING, SINGLE_PRECISION

__all__ = ["validate_design", "DESIGN_MODELS"]


Finite = Annotated[float, Field(allow_inf_nan=False)]
#: a coordinate: finite and within the coordinate limit
Coord = Annotated[float, Field(allow_inf_nan=False, ge=-LIMITS.coordinate, le=LIMITS.coordinate)]
#: an angle in radians (reorientations, fence angles): finite, at most a few turns
Angle = Annotated[float, Field(allow_inf_nan=False, ge=-4 * math.pi, le=4 * math.pi)]
Name = Annotated[str, Field(max_length=1000)]


class _Model(BaseModel):
    model_config = ConfigDict(extra="allow", strict=False)


class Part2D(_Model):
    name: Name = "part"
    units: Name = "mm"
    vertices: Annotated[list[tuple[Coord, Coord]], Field(min_length=3,
                                                         max_length=LIMITS.polygon_vertices)]
    center_of_mass: tuple[Coord, Coord] | None = None
    hull: Annotated[list[tuple[Coord, Coord]], Field(max_length=LIMITS.polygon_vertices)] | None \
        = None


class Part3D(_Model):
    name: Name = "part"
    units: Name = "mm"
    vertices: Annotated[list[tuple[Coord, Coord, Coord]],
                        Field(min_length=4, max_length=LIMITS.mesh_vertices)]
    faces: Annotated[list[Annotated[list[Annotated[int, Field(ge=0)]], Field(min_length=3)]],
                     Field(max_length=LIMITS.mesh_faces)] | None = None
    center_of_mass: tuple[Coord, Coord, Coord] | None = None


def _period_ok(p: float) -> float:
    q = TWO_PI / p
    if abs(q - round(q)) > SINGLE_PRECISION * q:
        raise ValueError(f"a period must be 2*pi/q for an integer q >= 1, not {p!r}")
    return p


Period = Annotated[float, Field(allow_inf_nan=False, gt=0.0, le=TWO_PI * (1 + ROUNDING)),
                   AfterValidator(_period_ok)]
Reorientations = Annotated[list[Angle], Field(max_length=LIMITS.plan_length)]


class _Design2D(_Model):
    part: Part2D
    period: Period
    final_orientation: Annotated[float, Field(allow_inf_nan=False, ge=0.0, le=TWO_PI)]
    stable_orientations: Annotated[list[Annotated[float, Field(allow_inf_nan=False, ge=0.0,
                                                                le=TWO_PI)]],
                                   Field(max_length=LIMITS.polygon_vertices)] | None = None
    verified: StrictBool | None = None
    model: Name | None = None
    symmetry_order: Annotated[int, Field(ge=1, le=LIMITS.polygon_vertices)] | None = None

    @model_validator(mode="after")
    def _consistent(self) -> _Design2D:
        if self.final_orientation > self.period * (1 + DEFAULT_TOLERANCE.angle):
            raise ValueError(f"final_orientation {self.final_orientation!r} is not within "
                             f"one period ({self.period!r})")
        return self


class PushPlanDesign(_Design2D):
    reorientations: Reorientations
    pushes: Annotated[int, Field(ge=1, le=LIMITS.plan_length + 1)] | None = None
    min_margin: Annotated[float, Field(allow_inf_nan=False, ge=0.0)] | None = None

    @model_validator(mode="after")
    def _lengths(self) -> PushPlanDesign:
        # ``pushes`` is informative: an edited plan (a reorientation dropped) is
        # re-simulated as it stands, and fails there (exit 1), not here
        if self.symmetry_order is not None and abs(
                TWO_PI / self.symmetry_order - self.period) > DEFAULT_TOLERANCE.angle * TWO_PI:
            raise ValueError(f"period {self.period!r} is not 2*pi/symmetry_order "
                             f"({self.symmetry_order})")
        return self


class SqueezePlanDesign(_Design2D):
    kind: Literal["squeeze", "push-grasp"] = "squeeze"
    reorientations: Reorientations


class FenceSpec(_Model):
    side: Literal["left", "right"]
    angle: Annotated[float, Field(allow_inf_nan=False, gt=-math.pi / 2, lt=math.pi / 2)]


class FenceDesignFile(_Design2D):
    fences: Annotated[list[FenceSpec], Field(min_length=1, max_length=LIMITS.plan_length)]
    friction: Annotated[float, Field(allow_inf_nan=False, ge=0.0, le=10.0)] | None = None


class PullPlanDesign(_Design2D):
    reorientations: Reorientations
    final_vertex: tuple[Coord, Coord]


class TrapDesignFile(_Model):
    part: Part2D
    kind: Name | None = None
    parameters: dict[str, Any] | None = None
    track_width: Annotated[float, Field(allow_inf_nan=False, gt=0.0,
                                        le=LIMITS.coordinate)] | None = None
    fed_orientation: Annotated[float, Field(allow_inf_nan=False, ge=-TWO_PI,
                                            le=2 * TWO_PI)] | None = None
    verified: StrictBool | None = None


Quaternion = tuple[Annotated[float, Field(allow_inf_nan=False, ge=-1.0 - SINGLE_PRECISION,
                                    le=1.0 + SINGLE_PRECISION)],
                   ...]


def _unit_quaternion(q: tuple[float, ...]) -> tuple[float, ...]:
    if len(q) != 4:
        raise ValueError(f"a rotation is a quaternion [w, x, y, z], not {len(q)} numbers")
    n = math.sqrt(sum(x * x for x in q))
    if abs(n - 1.0) > SINGLE_PRECISION:
        raise ValueError(f"a rotation quaternion must have norm 1, not {n:.6g}")
    return q


UnitQuaternion = Annotated[Quaternion, AfterValidator(_unit_quaternion)]


class _Design3D(_Model):
    part: Part3D
    final_orientation: UnitQuaternion
    period: Period | None = None
    verified: StrictBool | None = None


class Jaw3DPlanDesign(_Design3D):
    actions: Annotated[list[UnitQuaternion], Field(max_length=LIMITS.plan_length)]


class PlateSpec(_Model):
    slope: Annotated[float, Field(allow_inf_nan=False, gt=0.0, lt=math.pi / 2)]
    heading: Angle
    fences: Annotated[list[FenceSpec], Field(min_length=1, max_length=LIMITS.plan_length)]


class PlateDesignFile(_Design3D):
    plates: Annotated[list[PlateSpec], Field(min_length=1, max_length=LIMITS.plan_length)]


#: the model of every design schema ``simulate`` and ``validate`` read
DESIGN_MODELS: dict[str, type[_Model]] = {
    "partfeeder/push-plan@1": PushPlanDesign,
    "partfeeder/squeeze-plan@1": SqueezePlanDesign,
    "partfeeder/fence-design@1": FenceDesignFile,
    "partfeeder/pull-plan@1": PullPlanDesign,
    "partfeeder/trap-design@1": TrapDesignFile,
    "partfeeder/plate-design@1": PlateDesignFile,
    "partfeeder/jaw3d-plan@1": Jaw3DPlanDesign,
}


def _first_error(exc: ValidationError) -> str:
    err = exc.errors()[0]
    loc = ".".join(str(x) for x in err.get("loc", ()))
    msg = str(err.get("msg", "invalid")).replace("Value error, ", "")
    if err.get("type") == "finite_number":
        msg = "is NaN or infinite"
    if loc and "input" in err and err.get("type") not in ("missing",):
        raw = err["input"]
        # NaN and infinities by their names (repr gives 'nan', 'inf')
        val = ("NaN" if raw != raw else "infinity" if raw in (float("inf"), float("-inf"))
               else repr(raw)) if isinstance(raw, float) else repr(raw)
        msg += f" (got {val[:40]}{'...' if len(val) > 40 else ''})"
    return f"field {loc!r}: {msg}" if loc else msg


def validate_design(data: Any) -> None:
    """Check a design object against the model of its ``schema``.

    Raises
    ------
    InvalidDesign
        Not an object, an unknown schema, or the first field that fails
        (one line naming the field).
    """
    if not isinstance(data, dict) or not isinstance(data.get("schema"), str):
        raise InvalidDesign("a design file holds a JSON object with a 'schema' field")
    schema = data["schema"]
    model = DESIGN_MODELS.get(schema)
    if model is None:
        raise InvalidDesign(f"unknown design schema {schema!r}")
    try:
        model.model_validate(data)
    except ValidationError as exc:
        raise InvalidDesign(f"design ({schema}) is missing or has a bad field: "
                            f"{_first_error(exc)}") from None


# ------------------------------------------------------------------ trap files
Length = Annotated[float, Field(allow_inf_nan=False, gt=0.0, le=LIMITS.coordinate)]
Offset = Annotated[float, Field(allow_inf_nan=False, ge=0.0, le=LIMITS.coordinate)]


class _Width(_Model):
    width: Length


class _BalconyPair(_Model):
    balcony: _Width
    reverse_balcony: _Width


class _Gap(_Model):
    length: Length


class _Canyon(_Model):
    lower: Offset
    upper: Length

    @model_validator(mode="after")
    def _order(self) -> _Canyon:
        if not self.lower < self.upper:
            raise ValueError(f"lower ({self.lower!r}) must be below upper ({self.upper!r})")
        return self


class _Slot(_Canyon):
    length: Length


class _PolygonTrap(_Model):
    vertices: Annotated[list[tuple[Coord, Coord]], Field(min_length=3,
                                                         max_length=LIMITS.polygon_vertices)]


TRAP_PARAMETERS: dict[str, type[_Model]] = {
    "balcony": _Width,
    "reverse-balcony": _Width,
    "balcony-pair": _BalconyPair,
    "gap": _Gap,
    "canyon": _Canyon,
    "slot": _Slot,
    "polygon": _PolygonTrap,
}


def validate_trap_file(data: Any, track_width: float | None = None) -> None:
    """Check a trap file ``{"kind", "parameters", "track_width"}`` (or the trap
    of a trap design) before use: a known ``kind`` (a part file, which has
    none, is refused), its parameters finite and in range (widths and
    lengths positive, ``lower < upper``, offsets within the track of width
    ``track_width`` when known).

    Raises
    ------
    InvalidDesign
        The first field that fails, in one line.

    Examples
    --------
    >>> validate_trap_file({"kind": "canyon", "parameters": {"lower": 3, "upper": 2}})
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidDesign: trap file: canyon parameters are missing or malformed: lower (3.0) must be below upper (2.0)
    >>> validate_trap_file({"vertices": [[0, 0], [1, 0], [0, 1]]})
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidDesign: trap file has no 'kind' (is it a part file?); use one of balcony, reverse-balcony, balcony-pair, gap, canyon, slot, polygon
    """  # noqa: E501
    if not isinstance(data, dict):
        raise InvalidDesign("trap file must hold a JSON object")
    kinds = ", ".join(TRAP_PARAMETERS)
    kind = data.get("kind")
    if kind is None:
        raise InvalidDesign(f"trap file has no 'kind' (is it a part file?); use one of {kinds}")
    if kind not in TRAP_PARAMETERS:
        raise InvalidDesign(f"unknown trap kind {kind!r}; use one of {kinds}")
    params = data.get("parameters")
    if params is None and kind == "polygon" and "vertices" in data:
        params = {"vertices": data["vertices"]}
    if not isinstance(params, dict):
        raise InvalidDesign("trap file has no 'parameters' object")
    W = data.get("track_width", track_width)
    if W is not None:
        try:
            W = LIMITS.check_float("trap file: track_width", W, 0.0, LIMITS.coordinate,
                                   open_lo=True)
        except Exception as exc:
            raise InvalidDesign(str(exc)) from None
    try:
        p = TRAP_PARAMETERS[kind].model_validate(params)
    except ValidationError as exc:
        raise InvalidDesign(f"trap file: {kind} parameters are missing or malformed: "
                            f"{_first_error(exc)}") from None
    if W is not None:
        for f in ("width", "lower", "upper"):
            v = getattr(p, f, None)
            if v is not None and v > W:
                raise InvalidDesign(f"trap file: {kind} parameter {f} ({v!r}) is wider than "
                                    f"the track ({W!r})")
        for sub in ("balcony", "reverse_balcony"):
            v = getattr(getattr(p, sub, None), "width", None)
            if v is not None and v > W:
                raise InvalidDesign(f"trap file: {kind} parameter {sub}.width ({v!r}) is "
                                    f"wider than the track ({W!r})")
