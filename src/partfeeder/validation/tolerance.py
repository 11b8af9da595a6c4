"""Monte Carlo tolerance analysis of saved designs.

The spec's designs are exact for the nominal part and the nominal actions
(push reorientations, spec 2.2.2; fence angles, spec 3.1; friction, spec
3.6).  A part that is actually manufactured differs from its drawing, and so
do the fences that are actually mounted.  This module estimates how likely a
design still works:

1. perturb the design: every hull vertex of the part, its centre of mass, every
   action (reorientation or fence angle), every fence position and the
   friction coefficient, each by an independent uniform error within the
   given tolerance (:class:`ToleranceSpec`);
2. re-run the perturbed design in its exact idealised model through the one
   generic entry point :func:`partfeeder.simulation.designs.resimulate`
   (from every basin of the perturbed part plus random orientations);
3. classify where every run ends (:func:`classify_final`): the part rests on
   one hull edge, and the run *succeeds* when that edge is the one the
   nominal design predicts (up to the design's period);
4. a trial (one perturbed instance of part and feeder) succeeds when every
   initial orientation succeeds.  The success probability is reported with
   its Wilson score interval (:func:`wilson_interval`).

Per-step margins (half the width of each action's admissible interval, spec
3.2: the edge labels of the design graph) are the design's deterministic
robustness: an action error smaller than the step's margin never changes the
outcome for the nominal part.  :func:`design_margins` reads them from any
design object.

Perturbations are applied to the JSON design object, so every device with a
``resimulate`` (see :data:`partfeeder.simulation.designs.SIMULATORS`) is
covered; :data:`PERTURBERS` says which action fields each schema has.
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from partfeeder.angles import TWO_PI
from partfeeder.errors import InvalidDesign, InvalidInput, InvalidPart
from partfeeder.geometry.part import Part
from partfeeder.stats import wilson_interval
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "ToleranceSpec",
    "TrialOutcome",
    "ToleranceResult",
    "wilson_interval",
    "design_margins",
    "classify_final",
    "perturb_design",
    "monte_carlo",
    "PERTURBERS",
    "EDGE_CLASSIFIED",
]


#: names accepted in a tolerance SPEC string, and what they perturb
FIELDS = {
    "vertex": "each hull vertex coordinate, uniform in [-t, t] (part units; '%' of the diameter)",
    "com": "the centre of mass, each coordinate uniform in [-t, t] (part units; '%')",
    "angle": "every action angle (reorientation, fence angle), uniform in [-t, t] (degrees; "
             "'rad' for radians)",
    "position": "every fence position along the belt, uniform in [-t, t] (part units; '%')",
    "mu": "the friction coefficient, uniform in [-t, t], clipped at 0",
}


@dataclass(frozen=True)
class ToleranceSpec:
    """Manufacturing tolerances: half-widths of uniform errors.

    Attributes
    ----------
    vertex, com, position : float
        Lengths in part units (after :meth:`resolve`); before resolving, a
        value may be relative to the part's diameter (``relative`` names it).
    angle : float
        Radians.
    mu : float
        Absolute error of the friction coefficient.
    relative : tuple of str
        Length fields given as a fraction of the part's diameter.

    Examples
    --------
    >>> s = ToleranceSpec.parse("vertex=1%,angle=0.5,mu=0.02")
    >>> s.vertex, round(s.angle, 6), s.mu, s.relative
    (0.01, 0.008727, 0.02, ('vertex', 'com', 'position'))
    >>> ToleranceSpec.parse("none,angle=1").vertex  # only the angles vary
    0.0
    >>> s.resolve(50.0).vertex
    0.5
    >>> ToleranceSpec.parse("bogus=1")
    Traceback (most recent call last):
    ...
    partfeeder.errors.InvalidInput: unknown tolerance 'bogus'; use vertex, com, angle, position, mu
    """

    vertex: float = 0.0
    com: float = 0.0
    angle: float = 0.0
    position: float = 0.0
    mu: float = 0.0
    relative: tuple[str, ...] = ()

    @classmethod
    def parse(cls, text: str | None) -> ToleranceSpec:
        """Parse ``"vertex=0.1,com=0.5%,angle=0.5,position=1,mu=0.05"``.

        Lengths are in part units, or ``%`` of the part's diameter; angles
        are in degrees like every angle on the command line (``rad`` for
        radians; ``deg`` may be written).  Tolerances not named keep their
        default (:data:`DEFAULT_SPEC`); a leading ``none`` starts from zeros
        instead (``"none,angle=1"``: only the angles vary).  ``None`` or
        ``"default"`` gives :data:`DEFAULT_SPEC`; ``"none"`` gives all zeros.

        Raises
        ------
        InvalidInput
            Unknown name, bad number, negative or non-finite value.
        """
        if text is None or text.strip().lower() == "default":
            return DEFAULT_SPEC
        if text.strip().lower() in ("", "none", "0"):
            return cls()
        items = [x.strip() for x in text.split(",") if x.strip()]
        base = cls() if items and items[0].lower() == "none" else DEFAULT_SPEC
        if items and items[0].lower() == "none":
            items = items[1:]
        vals: dict[str, float] = {f: getattr(base, f) for f in FIELDS}
        rel: list[str] = list(base.relative)
        for item in items:
            if "=" not in item:
                raise InvalidInput(f"tolerance {item.strip()!r} is not NAME=VALUE")
            name, raw = (x.strip().lower() for x in item.split("=", 1))
            if name not in FIELDS:
                raise InvalidInput(f"unknown tolerance {name!r}; use {', '.join(FIELDS)}")
            m = re.fullmatch(r"([-+0-9.eE]+)\s*(%|deg|rad)?", raw)
            if m is None:
                raise InvalidInput(f"tolerance {name}={raw!r} is not a number")
            try:
                v = float(m.group(1))
            except ValueError as exc:
                raise InvalidInput(f"tolerance {name}={raw!r} is not a number") from exc
            unit = m.group(2)
            if not math.isfinite(v) or v < 0:
                raise InvalidInput(f"tolerance {name}={raw!r} must be a finite number >= 0")
            if name in rel:
                rel.remove(name)
            if unit == "%":
                if name not in ("vertex", "com", "position"):
                    raise InvalidInput(f"tolerance {name} cannot be given in %")
                v /= 100.0
                rel.append(name)
            elif unit in ("deg", "rad") and name != "angle":
                raise InvalidInput(f"tolerance {name} cannot be given in {unit}")
            elif name == "angle" and unit != "rad":
                v = math.radians(v)  # degrees, as every angle on the command line
            vals[name] = v
        return cls(**vals, relative=tuple(f for f in FIELDS if f in rel))

    def resolve(self, diameter: float) -> ToleranceSpec:
        """Absolute tolerances for a part of the given diameter."""
        d = {f: getattr(self, f) * (diameter if f in self.relative else 1.0)
             for f in ("vertex", "com", "angle", "position", "mu")}
        # a tolerance beyond the part's own size is not a manufacturing
        # tolerance (and overflows the sampling): one line, not a hang
        for f in ("vertex", "com", "position"):
            if d[f] > diameter:
                raise InvalidInput(f"tolerance {f}={d[f]:.3g} exceeds the part's diameter "
                                   f"({diameter:.3g}); give it in part units or in %")
        if d["angle"] > math.pi:
            raise InvalidInput(f"tolerance angle={d['angle']:.3g} rad exceeds pi")
        if d["mu"] > 10.0:
            raise InvalidInput(f"tolerance mu={d['mu']:.3g} exceeds 10")
        return ToleranceSpec(**d)

    def to_dict(self) -> dict[str, float]:
        """The tolerances as a JSON object (lengths absolute only after :meth:`resolve`)."""
        return {"vertex": self.vertex, "com": self.com, "angle": self.angle,
                "position": self.position, "mu": self.mu}

    @property
    def is_zero(self) -> bool:
        return all(getattr(self, f) == 0.0 for f in ("vertex", "com", "angle", "position", "mu"))


#: the tolerances used when none are given: ±0.5 % of the part's diameter on
#: vertices, centre of mass and fence positions, ±0.5° on every action angle,
#: ±0.05 on the friction coefficient.
DEFAULT_SPEC = ToleranceSpec(vertex=0.005, com=0.005, angle=math.radians(0.5), position=0.005,
                             mu=0.05, relative=("vertex", "com", "position"))


# ------------------------------------------------------------------ margins
def design_margins(data: dict[str, Any]) -> list[float]:
    """Per-action margins (radians) stored in a design object.

    Push-type plans store them in ``steps[k].margin``, fence designs in
    ``fences[i].margin`` (the first action meets an unknown orientation and
    has none).  Returns an empty list when the design stores no margins.
    """
    out: list[float] = []
    for key in ("steps", "fences", "plates"):
        items = data.get(key)
        if not isinstance(items, list):
            continue
        for it in items:
            if isinstance(it, dict) and isinstance(it.get("margin"), int | float):
                mv = float(it["margin"])
                if math.isfinite(mv):
                    out.append(mv)
        if out:
            return out
    return out


# ------------------------------------------------------------ classification
def _edge_directions(hull: np.ndarray) -> np.ndarray:
    d = np.roll(hull, -1, axis=0) - hull
    return np.mod(np.arctan2(d[:, 0], -d[:, 1]), TWO_PI)


def classify_final(
    finals: np.ndarray, nominal_hull: np.ndarray, expected: float, period: float
) -> np.ndarray:
    """Whether each final orientation is the predicted one.

    A planar part comes to rest on a hull edge; a final contact direction of a
    perturbed part is attributed to the nominal hull edge with the nearest
    contact direction, and it succeeds when that edge's direction equals the
    predicted ``expected`` orientation modulo ``period`` (spec 2.2.1:
    orientation up to symmetry).

    Examples
    --------
    >>> sq = np.array([[0., 0.], [1., 0.], [1., 1.], [0., 1.]])
    >>> classify_final(np.array([1.5708, 0.01, 0.9]), sq, 1.5707963, 2 * np.pi).tolist()
    [True, False, True]
    """
    dirs = _edge_directions(np.asarray(nominal_hull, dtype=np.float64))
    f = np.mod(np.asarray(finals, dtype=np.float64), TWO_PI)
    diff = np.abs(np.mod(f[:, None] - dirs[None, :] + math.pi, TWO_PI) - math.pi)
    edge = dirs[np.argmin(diff, axis=1)]
    d = np.mod(edge - expected + period / 2, period) - period / 2
    return np.asarray(np.abs(d) <= DEFAULT_TOLERANCE.margin * 10, dtype=bool)


# -------------------------------------------------------------- perturbation
def _perturb_reorientations(data: dict[str, Any], rng: np.random.Generator,
                            spec: ToleranceSpec) -> list[str]:
    if spec.angle > 0 and isinstance(data.get("reorientations"), list):
        data["reorientations"] = [float(a) + float(rng.uniform(-spec.angle, spec.angle))
                                  for a in data["reorientations"]]
        return ["angle"]
    return []


def _perturb_fences(data: dict[str, Any], rng: np.random.Generator,
                    spec: ToleranceSpec) -> list[str]:
    """Fence angles (and the derived reorientations) and the friction
    coefficient.  Fence positions do not enter the exact model (spec 3.1:
    only the sequence of angles matters), so they are left to the physics
    validation and reported as ignored here."""
    used: list[str] = []
    fences = data.get("fences")
    if not isinstance(fences, list):
        return used
    for f in fences:
        if not isinstance(f, dict):
            continue
        if spec.angle > 0 and "angle" in f:
            da = float(rng.uniform(-spec.angle, spec.angle))
            f["angle"] = float(f["angle"]) + da
            if isinstance(f.get("reorientation"), int | float):
                f["reorientation"] = float(f["reorientation"]) + da
            used.append("angle")
    if spec.angle > 0 and isinstance(data.get("reorientations"), list) and "angle" in used:
        # keep the derived list consistent with the perturbed fences
        reo = [f.get("reorientation") for f in fences[1:] if isinstance(f, dict)]
        if all(isinstance(r, int | float) for r in reo) and len(reo) == len(data["reorientations"]):
            data["reorientations"] = [float(r) for r in reo]  # type: ignore[arg-type]
    for key in ("friction", "mu"):
        if spec.mu > 0 and isinstance(data.get(key), int | float):
            data[key] = max(0.0, float(data[key]) + float(rng.uniform(-spec.mu, spec.mu)))
            used.append("mu")
    return sorted(set(used))


def _perturb_plates(data: dict[str, Any], rng: np.random.Generator,
                    spec: ToleranceSpec) -> list[str]:
    """Plate slopes and headings and fence angles (spec 5.4: the physical
    fields the plate model is re-simulated from)."""
    plates = data.get("plates")
    if spec.angle <= 0 or not isinstance(plates, list):
        return []
    t = spec.angle
    for p in plates:
        if not isinstance(p, dict):
            continue
        for key in ("slope", "heading"):
            if isinstance(p.get(key), int | float):
                p[key] = float(p[key]) + float(rng.uniform(-t, t))
        for f in p.get("fences") or []:
            if isinstance(f, dict) and isinstance(f.get("angle"), int | float):
                f["angle"] = float(f["angle"]) + float(rng.uniform(-t, t))
    return ["angle"]


def _perturb_quaternions(data: dict[str, Any], rng: np.random.Generator,
                         spec: ToleranceSpec) -> list[str]:
    """Generic-jaw actions (unit quaternions, docs/formats.md polyhedral parts):
    each composed with a rotation by a uniform angle in ``[0, t]`` about a
    uniformly random axis."""
    acts = data.get("actions")
    if spec.angle <= 0 or not isinstance(acts, list):
        return []
    from scipy.spatial.transform import Rotation

    out = []
    for q in acts:
        w, x, y, z = (float(v) for v in q)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        err = Rotation.from_rotvec(axis * float(rng.uniform(0, spec.angle)))
        r = err * Rotation.from_quat([x, y, z, w])
        qx, qy, qz, qw = r.as_quat()
        out.append([float(qw), float(qx), float(qy), float(qz)])
    data["actions"] = out
    return ["angle"]


#: designs whose final orientation is a contact direction of a hull edge
#: (docs/formats.md): their runs are classified by :func:`classify_final`, which
#: tolerates a perturbed part.  Other designs (squeeze: gripper directions;
#: pull: vertices; plates: quaternions) are judged by their re-simulation's
#: own verdict, which is exact only for the nominal part, so part-shape
#: tolerances are not applied to them.
EDGE_CLASSIFIED = frozenset({"partfeeder/push-plan@1", "partfeeder/fence-design@1"})

#: schema -> function perturbing the design's actions in place; returns the
#: tolerance names it used.  Part shape and centre of mass are perturbed for
#: every planar design by :func:`perturb_design` itself.
PERTURBERS: dict[str, Callable[[dict[str, Any], np.random.Generator, ToleranceSpec], list[str]]] = {
    "partfeeder/push-plan@1": _perturb_reorientations,
    "partfeeder/squeeze-plan@1": _perturb_reorientations,
    "partfeeder/pull-plan@1": _perturb_reorientations,
    "partfeeder/fence-design@1": _perturb_fences,
    "partfeeder/plate-design@1": _perturb_plates,
    "partfeeder/jaw3d-plan@1": _perturb_quaternions,
}


def _nominal_part(data: dict[str, Any]) -> Part:
    from partfeeder.io.design_json import part_from_design

    return part_from_design(data)


def _diameter(hull: np.ndarray) -> float:
    h = np.asarray(hull)
    return float(np.max(np.hypot(*(h[:, None, :] - h[None, :, :]).transpose(2, 0, 1))))


def perturb_design(
    data: dict[str, Any], spec: ToleranceSpec, rng: np.random.Generator, *, max_tries: int = 100
) -> tuple[dict[str, Any], list[str]]:
    """One manufactured instance of a design: a perturbed deep copy.

    The part's polygon vertices get independent uniform errors (``vertex``);
    its centre of mass follows the area centroid of the perturbed polygon and
    gets its own error (``com``); the actions get errors by
    :data:`PERTURBERS`.  ``spec`` must be resolved (absolute lengths).  A
    perturbation that makes the polygon invalid (self-intersecting, centre of
    mass outside) is redrawn.

    Returns
    -------
    (dict, list of str)
        The perturbed design and the tolerance names that applied to it.

    Raises
    ------
    InvalidInput
        If ``max_tries`` draws all gave an invalid part (tolerance too large).
    """
    out = copy.deepcopy(data)
    used: list[str] = []
    pd = data.get("part")
    planar = (isinstance(pd, dict) and bool(pd.get("hull"))
              and str(data.get("schema")) in EDGE_CLASSIFIED)
    if planar and (spec.vertex > 0 or spec.com > 0):
        nominal = _nominal_part(data)
        v0 = np.asarray(nominal.vertices)
        base = Part.from_vertices(v0, name=nominal.name, units=nominal.units)
        c_shift = np.asarray(nominal.center_of_mass) - np.asarray(base.center_of_mass)
        for _ in range(max_tries):
            v = v0 + rng.uniform(-spec.vertex, spec.vertex, v0.shape) if spec.vertex > 0 else v0
            try:
                free = Part.from_vertices(v, name=nominal.name, units=nominal.units)
                c = np.asarray(free.center_of_mass) + c_shift
                if spec.com > 0:
                    c = c + rng.uniform(-spec.com, spec.com, 2)
                p = Part.from_vertices(v, name=nominal.name, units=nominal.units,
                                       center_of_mass=c)
            except InvalidPart:
                continue
            out["part"] = p.to_dict()
            break
        else:
            raise InvalidInput(
                f"tolerances vertex={spec.vertex:.3g}, com={spec.com:.3g} make part "
                f"{nominal.name!r} invalid in {max_tries} draws: too large for this part")
        used += [n for n in ("vertex", "com") if getattr(spec, n) > 0]
    fn = PERTURBERS.get(str(data.get("schema")))
    if fn is not None:
        used += fn(out, rng, spec)
    return out, sorted(set(used))


# ---------------------------------------------------------------- Monte Carlo
@dataclass(frozen=True)
class TrialOutcome:
    """One manufactured instance, re-simulated in the exact model."""

    success: bool
    orientation_success_rate: float
    n_orientations: int
    max_action_error: float


@dataclass(frozen=True)
class ToleranceResult:
    """The result of :func:`monte_carlo`."""

    schema: str
    spec: ToleranceSpec
    trials: tuple[TrialOutcome, ...]
    applied: tuple[str, ...]
    ignored: tuple[str, ...]
    margins: tuple[float, ...]
    confidence: float = 0.95
    model: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def n(self) -> int:
        return len(self.trials)

    @property
    def successes(self) -> int:
        return sum(t.success for t in self.trials)

    @property
    def success_probability(self) -> float:
        return self.successes / self.n if self.n else float("nan")

    @property
    def interval(self) -> tuple[float, float]:
        return wilson_interval(self.successes, self.n, self.confidence)

    @property
    def orientation_success_rate(self) -> float:
        """Mean over trials of the fraction of initial orientations that succeed."""
        return float(np.mean([t.orientation_success_rate for t in self.trials])) if self.n else 0.0

    @property
    def min_margin(self) -> float | None:
        return min(self.margins) if self.margins else None

    def to_dict(self) -> dict[str, Any]:
        lo, hi = self.interval
        return {
            "kind": "tolerance",
            "model": self.model,
            "tolerances": self.spec.to_dict(),
            "applied": list(self.applied),
            "ignored": list(self.ignored),
            "trials": self.n,
            "successes": self.successes,
            "success_probability": self.success_probability,
            "confidence": self.confidence,
            "interval": [lo, hi],
            "orientation_success_rate": self.orientation_success_rate,
            "margins": list(self.margins),
            "min_margin": self.min_margin,
            "max_action_errors": [t.max_action_error for t in self.trials],
            "trial_success": [t.success for t in self.trials],
            "notes": list(self.notes),
        }


def _action_angles(data: dict[str, Any]) -> np.ndarray:
    if isinstance(data.get("plates"), list):
        out = []
        for p in data["plates"]:
            if isinstance(p, dict):
                out += [float(p.get("slope", 0.0)), float(p.get("heading", 0.0))]
                out += [float(f.get("angle", 0.0)) for f in p.get("fences") or []]
        return np.array(out)
    if isinstance(data.get("fences"), list):
        return np.array([float(f.get("angle", 0.0)) for f in data["fences"] if isinstance(f, dict)])
    if isinstance(data.get("reorientations"), list):
        return np.array([float(a) for a in data["reorientations"]])
    return np.zeros(0)


def monte_carlo(
    data: dict[str, Any],
    spec: ToleranceSpec,
    trials: int,
    seed: int | None = 0,
    *,
    n_random: int = 20,
    confidence: float = 0.95,
    progress: Callable[[int], None] | None = None,
    tol: Tolerance = DEFAULT_TOLERANCE,
) -> ToleranceResult:
    """Success probability of a design under manufacturing tolerances.

    Parameters
    ----------
    data : dict
        A design object as written by ``--json`` (any schema with a
        ``resimulate``; planar designs are classified by
        :func:`classify_final`).
    spec : ToleranceSpec
        Tolerances (relative lengths are resolved against the part's diameter).
    trials : int
        Number of perturbed instances.
    seed : int or None
        Seed of the perturbations and of the random initial orientations.
    n_random : int
        Random initial orientations per trial, besides every basin.
    confidence : float
        Of the Wilson interval.
    progress : callable, optional
        Called with 1 after every trial (for a progress bar).

    Returns
    -------
    ToleranceResult

    Examples
    --------
    >>> from partfeeder.feeders.jaw import MODEL, plan_push, push_plan_json
    >>> from partfeeder.geometry import Part
    >>> rect = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> d = push_plan_json(plan_push(rect), True, MODEL)
    >>> r = monte_carlo(d, ToleranceSpec.parse("angle=1deg"), 20, seed=1)
    >>> r.successes, r.n
    (20, 20)
    """
    from partfeeder.simulation.designs import resimulate

    if trials < 1:
        raise InvalidInput(f"--trials must be at least 1, not {trials}")
    schema = str(data.get("schema"))
    pd = data.get("part")
    if not isinstance(pd, dict):
        raise InvalidDesign("design has no 'part' object: tolerance analysis needs one")
    planar = bool(pd.get("hull")) and schema in EDGE_CLASSIFIED
    try:
        pts = np.asarray(pd.get("hull") or pd.get("hull_vertices") or pd["vertices"],
                         dtype=np.float64)
        expected = float(data["final_orientation"]) if planar else 0.0
        period = float(data["period"]) if planar else TWO_PI
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidDesign(f"design is missing or has a bad field: {exc}") from exc
    if pts.ndim != 2 or pts.shape[1] not in (2, 3) or len(pts) < 3:
        raise InvalidDesign("design's part has no usable hull")
    hull = pts
    rs = spec.resolve(_diameter(pts))
    resimulate(copy.deepcopy(data), n_random=1, seed=0)  # the nominal design must be valid
    rng = np.random.default_rng(seed)
    nominal_angles = _action_angles(data)
    outcomes: list[TrialOutcome] = []
    applied: set[str] = set()
    model = ""
    invalid = 0
    first_invalid = ""
    for _ in range(trials):
        pert, used = perturb_design(data, rs, rng)
        applied.update(used)
        sub_seed = int(rng.integers(2**31))
        pa = _action_angles(pert)
        err = float(np.max(np.abs(pa - nominal_angles))) if len(pa) and len(pa) == len(
            nominal_angles) else 0.0
        try:
            rep = resimulate(pert, n_random=n_random, seed=sub_seed)
        except InvalidDesign as exc:
            # e.g. a fence angle pushed out of its side's range: cannot be built
            invalid += 1
            first_invalid = first_invalid or str(exc)
            outcomes.append(TrialOutcome(False, 0.0, 0, err))
            if progress is not None:
                progress(1)
            continue
        model = str(rep.get("model", model))
        fin = rep.get("final_orientations")
        if planar and isinstance(fin, list) and fin and isinstance(fin[0], int | float):
            ok = classify_final(np.asarray(fin, dtype=np.float64), hull, expected, period)
            rate = float(np.mean(ok))
            n_or = len(ok)
        else:  # a design whose report has no planar orientations: trust its verdict
            rate = float(rep.get("success_rate", 0.0))
            n_or = int(rep.get("initial_orientations", 0) or 0) if isinstance(
                rep.get("initial_orientations"), int) else 0
        outcomes.append(TrialOutcome(rate >= 1.0, rate, n_or, err))
        if progress is not None:
            progress(1)
    asked = {f for f in ("vertex", "com", "angle", "position", "mu") if getattr(rs, f) > 0}
    ignored = tuple(sorted(asked - applied))
    notes = []
    if ignored:
        shape = [f for f in ignored if f in ("vertex", "com") and not planar]
        other = [f for f in ignored if f not in shape]
        if other:
            notes.append(f"not in this design's model ({schema}): {', '.join(other)}")
        if shape:
            notes.append(f"part-shape tolerances ({', '.join(shape)}) are applied only to "
                         "designs whose orientations are hull-edge contact directions "
                         "(push plans, fence designs)")
    if invalid:
        notes.append(f"{invalid} instance(s) are not a valid design and count as failures "
                     f"(first: {first_invalid})")
    return ToleranceResult(schema, rs, tuple(outcomes), tuple(sorted(applied)), ignored,
                           tuple(design_margins(data)), confidence, model, tuple(notes))
