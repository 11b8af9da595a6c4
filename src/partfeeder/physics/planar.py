"""Planar devices in pymunk: a jaw pushing, a parallel-jaw gripper, a pulling finger.

The spec's planar feeders are quasi-static idealisations: a straight jaw
pushing a part across a table rotates it to a stable edge (spec 2.1-2.2), a
parallel-jaw gripper squeezes or pushes and then squeezes it (Goldberg
1993, spec 2.3), and an inside-out pulling finger drags a part with a raised
rim until the centre of mass trails the stable vertex it holds (spec 4.1).
This module runs saved plans of those devices with rigid-body dynamics seen
from above, with the compliance a user would set:

- **support friction** of the table, Coulomb friction spread over the
  part's footprint (the implicit scheme of
  :mod:`partfeeder.physics.conveyor`: ``mu_table`` at about 64 area-weighted
  footprint points), instead of the spec's friction concentrated at the
  centre of mass (pulling) or its quasi-static limit (pushing);
- **jaw friction** ``mu_jaw`` between part and jaws or finger (the spec:
  frictionless);
- **jaw speed** ``speed`` (part units per second; default
  :func:`~partfeeder.physics.conveyor.scaled_speed` of the part's diameter,
  150 mm/s for a 50 mm part) and **part mass** (1; the outcome depends on
  mass only through the grip force, given per unit weight).

Jaws are bodies driven along their normal by a velocity servo whose force
is capped at ``grip`` times the part's weight: a closing gripper clamps with
that force, a pushing jaw keeps its speed.  The part rests between actions
(velocities zeroed: the jaw retracts and turns about the part), and each
action starts from the *physical* orientation the previous one left, so
errors accumulate as they would on the device.

Everything is deterministic except the random initial orientations of
:func:`run_planar_plan` (seeded).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.angles import HALF_PI, TWO_PI
from partfeeder.errors import InvalidDesign, InvalidInput
from partfeeder.geometry.part import Part
from partfeeder.physics._pymunk import part_space, support_friction
from partfeeder.physics._pymunk import support_points as _support_points
from partfeeder.physics.conveyor import GRAVITY_MM, scaled_speed

__all__ = ["TableScene", "push_action", "squeeze_action", "pull_action", "run_planar_plan",
           "PLANAR_SCHEMAS"]


#: design schemas this module runs
PLANAR_SCHEMAS = ("partfeeder/push-plan@1", "partfeeder/squeeze-plan@1",
                  "partfeeder/pull-plan@1")


class TableScene:
    """A part resting on a stationary table with footprint support friction.

    ``rim=True`` makes the part a tray with a raised rim (its boundary as
    segments, for the inside-out finger); else it is solid (its convex
    pieces).
    """

    def __init__(self, part: Part, angle: float, *, mu_table: float, mu_jaw: float,
                 speed: float, dt: float, gravity: float = GRAVITY_MM,
                 n_support: int = 64, rim: bool = False) -> None:

        if not (mu_table > 0 and mu_jaw >= 0 and speed > 0 and dt > 0):
            raise InvalidInput("physics needs mu_table > 0, mu_jaw >= 0, speed > 0, dt > 0")
        self.part = part
        self.mu = float(mu_table)
        self.mu_jaw = float(mu_jaw)
        self.g = float(gravity)
        self.dt = float(dt)
        self.speed = float(speed)
        v = np.asarray(part.vertices, dtype=np.float64) - np.asarray(part.center_of_mass)
        self.local = v
        rig = part_space(part, v, angle=float(angle), rim=rim)
        self.space = rig.space
        mass, moment, body = rig.mass, rig.moment, rig.body
        self.body = body
        pts, w = _support_points(v, n_support)
        self.px, self.py = pts[:, 0].copy(), pts[:, 1].copy()
        self.load = mass * self.g * w
        self.mass, self.moment = mass, moment
        self.v_reg = 0.005 * self.speed
        self.jaws: list[tuple[Any, NDArray[np.float64], float]] = []

    @property
    def weight(self) -> float:
        return self.mass * self.g

    def add_jaw(self, p0: NDArray[np.float64], p1: NDArray[np.float64],
                normal: NDArray[np.float64], grip: float) -> Any:
        """A straight jaw from ``p0`` to ``p1`` (world) that moves along
        ``normal``; its servo force is capped at ``grip`` part weights."""
        import pymunk

        jm = 20.0 * self.mass
        body = pymunk.Body(jm, float("inf"))
        mid = 0.5 * (np.asarray(p0) + np.asarray(p1))
        body.position = tuple(mid)
        seg = pymunk.Segment(body, tuple(np.asarray(p0) - mid), tuple(np.asarray(p1) - mid),
                             0.01 * self.part.scale)
        seg.friction = self.mu_jaw
        seg.elasticity = 0.0
        n = np.asarray(normal, dtype=np.float64) / np.linalg.norm(normal)
        groove = pymunk.GrooveJoint(self.space.static_body, body,
                                    tuple(mid - 100 * self.part.scale * n),
                                    tuple(mid + 100 * self.part.scale * n), (0, 0))
        self.space.add(body, seg, groove)
        self.jaws.append((body, n, grip * self.weight))
        return body

    def add_finger(self, p: NDArray[np.float64]) -> Any:
        """A point finger (a small kinematic disc) at ``p``."""
        import pymunk

        body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        body.position = tuple(p)
        c = pymunk.Circle(body, 0.01 * self.part.scale)
        c.friction = self.mu_jaw
        self.space.add(body, c)
        return body

    def step(self, targets: list[float]) -> None:
        """One time step; ``targets[i]`` is jaw ``i``'s commanded speed along
        its normal."""
        b = self.body
        c, s = math.cos(b.angle), math.sin(b.angle)
        rx = c * self.px - s * self.py
        ry = s * self.px + c * self.py
        vx, vy = b.velocity
        w = b.angular_velocity
        ux = vx - w * ry
        uy = vy + w * rx
        sp = np.sqrt(ux * ux + uy * uy) - self.mu * self.g * self.dt
        np.maximum(sp, self.v_reg, out=sp)
        ci = (self.mu * self.load) / sp
        support_friction(b, ci, rx, ry, vx, vy, w, mass=self.mass, moment=self.moment,
                         dt=self.dt)
        for (jb, n, fmax), v_t in zip(self.jaws, targets, strict=True):
            vn = float(np.dot(jb.velocity, n))
            f = jb.mass * (v_t - vn) / self.dt
            f = max(-fmax, min(fmax, f))
            jb.force = (float(f * n[0]), float(f * n[1]))
        self.space.step(self.dt)

    def rest(self) -> None:
        self.body.velocity = (0.0, 0.0)
        self.body.angular_velocity = 0.0


def _extent(local: NDArray[np.float64], angle: float,
            n: NDArray[np.float64]) -> tuple[float, float]:
    c, s = math.cos(angle), math.sin(angle)
    P = local @ np.array([[c, s], [-s, c]])
    d = P @ n
    return float(d.min()), float(d.max())


def _settle(scene: TableScene, targets: list[float], t: float) -> None:
    for _ in range(max(1, int(t / scene.dt))):
        scene.step(targets)


def push_action(part: Part, angle: float, *, mu_table: float = 0.5, mu_jaw: float = 0.0,
                speed: float | None = None, dt: float | None = None,
                push: float = 4.0) -> float:
    """Push a part at rest (rotation ``angle``) with a straight jaw moving
    along +y for ``push`` part radii beyond first contact (spec 2.2.1's
    basic push).  Returns the part's rotation afterwards; the orientation
    (contact direction of the jaw, docs/formats.md) is ``pi/2 - rotation``.
    """
    v0, dt0 = scaled_speed(_diameter(part))
    v = v0 if speed is None else float(speed)
    dt = dt0 if dt is None else float(dt)
    sc = TableScene(part, angle, mu_table=mu_table, mu_jaw=mu_jaw, speed=v, dt=dt)
    rho = part.scale
    n = np.array([0.0, 1.0])
    lo, _hi = _extent(sc.local, angle, n)
    y = lo - 0.05 * rho
    sc.add_jaw(np.array([-3 * rho, y]), np.array([3 * rho, y]), n, grip=1e3)
    _settle(sc, [v], (0.05 * rho + push * rho) / v)
    _settle(sc, [0.0], 0.2 * rho / v)
    return float(sc.body.angle)


def squeeze_action(part: Part, angle: float, *, kind: str = "squeeze", mu_table: float = 0.5,
                   mu_jaw: float = 0.0, speed: float | None = None, dt: float | None = None,
                   push: float = 4.0, grip: float = 5.0) -> float:
    """One grasp of a parallel-jaw gripper closing along y (jaw 1 below,
    moving +y; jaw 2 above, moving -y), each jaw's force capped at ``grip``
    part weights.  ``kind="squeeze"``: both jaws close at once;
    ``"push-grasp"``: jaw 1 first pushes the part ``push`` radii (spec
    2.2.1), then jaw 2 closes while jaw 1 holds.  Returns the rotation; the
    orientation (contact direction of jaw 1) is ``pi/2 - rotation``.
    """
    if kind not in ("squeeze", "push-grasp"):
        raise InvalidInput(f"grasp kind must be 'squeeze' or 'push-grasp', not {kind!r}")
    v0, dt0 = scaled_speed(_diameter(part))
    v = v0 if speed is None else float(speed)
    dt = dt0 if dt is None else float(dt)
    sc = TableScene(part, angle, mu_table=mu_table, mu_jaw=mu_jaw, speed=v, dt=dt)
    rho = part.scale
    n = np.array([0.0, 1.0])
    lo, hi = _extent(sc.local, angle, n)
    gap = 0.05 * rho
    sc.add_jaw(np.array([-3 * rho, lo - gap]), np.array([3 * rho, lo - gap]), n, grip=grip)
    g2 = (1.5 * push * rho + gap) if kind == "push-grasp" else gap
    sc.add_jaw(np.array([-3 * rho, hi + g2]), np.array([3 * rho, hi + g2]), -n, grip=grip)
    if kind == "push-grasp":
        _settle(sc, [v, 0.0], (gap + push * rho) / v)
        _settle(sc, [0.0, v], (g2 + 2.5 * rho) / v)
    else:
        # both jaws close at half speed each until the part is clamped
        _settle(sc, [0.5 * v, 0.5 * v], (gap + push * rho) / v * 2)
    return float(sc.body.angle)


def pull_action(part: Part, angle: float, finger: NDArray[np.float64], direction: float, *,
                mu_table: float = 0.5, mu_jaw: float = 0.0, speed: float | None = None,
                dt: float | None = None, pull: float = 3.0) -> tuple[float, NDArray[np.float64]]:
    """Inside-out pull (spec 4.1.2): a point finger at ``finger`` (part
    frame, inside the rim) moves in world direction ``direction`` for
    ``pull`` part diameters, dragging the tray-shaped part by its rim.
    Returns the part's rotation and the finger's position in the part frame
    afterwards."""
    v0, dt0 = scaled_speed(_diameter(part))
    v = v0 if speed is None else float(speed)
    dt = dt0 if dt is None else float(dt)
    sc = TableScene(part, angle, mu_table=mu_table, mu_jaw=mu_jaw, speed=v, dt=dt, rim=True)
    c, s = math.cos(angle), math.sin(angle)
    fl = np.asarray(finger, dtype=np.float64) - np.asarray(part.center_of_mass)
    f0 = np.array([c * fl[0] - s * fl[1], s * fl[0] + c * fl[1]])
    fb = sc.add_finger(f0)
    u = np.array([math.cos(direction), math.sin(direction)])
    fb.velocity = (float(v * u[0]), float(v * u[1]))
    D = _diameter(part)
    _settle(sc, [], pull * D / v)
    fb.velocity = (0.0, 0.0)
    _settle(sc, [], 0.1 * D / v)
    b = sc.body
    rel = np.asarray(fb.position) - np.asarray(b.position)
    c, s = math.cos(b.angle), math.sin(b.angle)
    local = np.array([c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]])
    return float(b.angle), local + np.asarray(part.center_of_mass)


def _diameter(part: Part) -> float:
    h = np.asarray(part.hull, dtype=np.float64)
    d = h[:, None, :] - h[None, :, :]
    return float(np.sqrt((d * d).sum(axis=2).max()))


@dataclass(frozen=True)
class PlanarRuns:
    """Physics runs of a planar plan (:func:`run_planar_plan`)."""

    finals: tuple[float | None, ...]
    initial: tuple[float, ...]
    model: str
    extra: dict[str, Any]


def _inside_point(part: Part, rng: np.random.Generator) -> NDArray[np.float64]:
    import shapely

    poly = shapely.Polygon(np.asarray(part.vertices))
    lo, hi = np.asarray(part.vertices).min(axis=0), np.asarray(part.vertices).max(axis=0)
    inner = poly.buffer(-0.03 * part.scale)
    for _ in range(1000):
        p = rng.uniform(lo, hi)
        if inner.contains(shapely.Point(p)):
            return p
    return np.asarray(part.center_of_mass, dtype=np.float64)


def run_planar_plan(
    data: dict[str, Any],
    trials: int,
    seed: int = 0,
    *,
    progress: Callable[[int], None] | None = None,
    mu_table: float = 0.5,
    mu_jaw: float = 0.0,
    speed: float | None = None,
    grip: float = 5.0,
) -> PlanarRuns:
    """Run a saved push, squeeze/push-grasp or pull plan ``trials`` times
    from random initial orientations (the first action meets an unknown
    orientation; for the finger also a random finger position inside the
    rim and a random first pull direction).

    Returns the final orientation of every run in the plan's convention:
    the contact direction of the (pushing) jaw for push and squeeze plans,
    the direction from the centre of mass to the finger for pull plans.

    Raises
    ------
    InvalidDesign
        A bad or missing field.
    """
    import pymunk

    from partfeeder.io.design_json import part_from_design

    schema = str(data.get("schema"))
    if schema not in PLANAR_SCHEMAS:
        raise InvalidDesign(f"not a planar plan: {schema!r}")
    part = part_from_design(data)
    try:
        reo = [float(a) for a in data["reorientations"]]
        kind = str(data.get("kind", "squeeze"))
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidDesign(f"plan is missing or has a bad field: {exc}") from exc
    rng = np.random.default_rng(seed)
    v = scaled_speed(_diameter(part))[0] if speed is None else float(speed)
    finals: list[float | None] = []
    initial: list[float] = []
    com = np.asarray(part.center_of_mass, dtype=np.float64)
    for _ in range(trials):
        a = float(rng.uniform(0, TWO_PI))
        initial.append(a)
        if schema == "partfeeder/push-plan@1":
            ang = push_action(part, a, mu_table=mu_table, mu_jaw=mu_jaw, speed=v)
            for r in reo:
                # reorienting the jaw by r in the part frame turns the part by -r
                ang = push_action(part, ang - r, mu_table=mu_table, mu_jaw=mu_jaw, speed=v)
            finals.append(float((HALF_PI - ang) % TWO_PI))
        elif schema == "partfeeder/squeeze-plan@1":
            ang = squeeze_action(part, a, kind=kind, mu_table=mu_table, mu_jaw=mu_jaw,
                                 speed=v, grip=grip)
            for r in reo:
                ang = squeeze_action(part, ang - r, kind=kind, mu_table=mu_table,
                                     mu_jaw=mu_jaw, speed=v, grip=grip)
            finals.append(float((HALF_PI - ang) % TWO_PI))
        else:
            finger = _inside_point(part, rng)
            ang, fp = pull_action(part, a, finger, float(rng.uniform(0, TWO_PI)),
                                  mu_table=mu_table, mu_jaw=mu_jaw, speed=v)
            for r in reo:
                d_local = fp - com
                cur = math.atan2(d_local[1], d_local[0]) + ang  # world pull direction
                # start just inside the rim at the vertex the finger holds
                start = com + d_local * (1 - 0.02 * part.scale / max(np.linalg.norm(d_local),  # type: ignore[operator]
                                                                     1e-12))
                ang, fp = pull_action(part, ang, start, cur + r, mu_table=mu_table,
                                      mu_jaw=mu_jaw, speed=v)
            d_local = fp - com
            finals.append(float(math.atan2(d_local[1], d_local[0]) % TWO_PI))
        if progress is not None:
            progress(1)
    what = {"partfeeder/push-plan@1": "a straight jaw pushing",
            "partfeeder/squeeze-plan@1": f"a parallel-jaw gripper ({kind}, grip {grip:g} part "
                                         "weights per jaw)",
            "partfeeder/pull-plan@1": "a point finger pulling the part by its raised rim "
                                      "from inside"}[schema]
    model = (f"pymunk {pymunk.version}: {what} at {v:.0f} units/s across a table with "
             f"Coulomb support friction mu_table={mu_table:g} spread over the footprint, "
             f"part-jaw friction {mu_jaw:g}; each action starts from the physical result of "
             "the previous one")
    extra = {"mu_table": mu_table, "mu_jaw": mu_jaw, "speed": v, "grip": grip,
             "initial_rotations": initial}
    return PlanarRuns(tuple(finals), tuple(initial), model, extra)
