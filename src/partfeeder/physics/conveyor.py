"""Conveyor-belt physics (pymunk): a part on a moving belt sliding along fences.

The idealised fence model (spec 3.1, 3.6; pushing mechanics of spec 2.1) is
quasi-static.  This module checks it with rigid-body dynamics seen from above
(docs/formats.md belt coordinates, belt moving towards ``-y``):

* **Support friction** is Coulomb friction spread over the part's footprint:
  the footprint is sampled at many area-weighted points (a grid clipped to
  the polygon, each point at its clipped cell's centroid, so the friction
  centre is the centre of mass), each loaded with its share of the weight,
  and each feels a force ``mu_belt * load`` opposing that point's velocity
  relative to the belt.  The forces are summed into a force and a torque on
  the body every step.  A sliding part therefore resists rotation only as
  much as real friction does (a pivot-plus-gear joint to the belt would
  resist rotation as strongly while sliding as at rest, and parts would then
  barely turn on the fences).  The step is implicit in the velocities (a
  viscous law with coefficients ``mu load / (|u| - mu g dt)``, solved with the
  mass matrix): unconditionally stable, a sliding part loses exactly
  ``mu g dt`` of speed per step, a slow one sticks.
* **Fences** are static pymunk segments (each tip a chain of short segments)
  with Coulomb part-fence friction ``mu_fence`` (tips ``mu_tip``); the belt
  rails are static segments too.
* The part is a dynamic body made of the convex pieces of its polygon; while
  it rests on the belt away from every fence it is carried analytically.

Everything is deterministic: no randomness except in :func:`run_trials`,
which takes a ``seed``.  Lengths are in part units (mm by default), times in
seconds; ``gravity`` is in part units per second squared.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from partfeeder.angles import TWO_PI
from partfeeder.angles import wrap_angle as _wrap
from partfeeder.errors import InvalidInput
from partfeeder.geometry.part import Part
from partfeeder.mechanics.push import edge_contact_directions
from partfeeder.physics._pymunk import part_space, support_friction
from partfeeder.physics._pymunk import support_points as _support_points
from partfeeder.tolerance import DEFAULT_TOLERANCE, ORIENTATION, Tolerance

if TYPE_CHECKING:  # pragma: no cover
    from partfeeder.feeders.fences.layout import BeltLayout

__all__ = [
    "ConveyorRun",
    "TrialResult",
    "FenceSlide",
    "simulate_layout",
    "simulate_fences",
    "slide_along_fence",
    "run_trials",
    "GRAVITY_MM",
    "scaled_speed",
]

#: standard gravity in millimetres per second squared
GRAVITY_MM = 9806.65
#: the reference part diameter (mm) and belt speed (mm/s) of the physics checks
REFERENCE_DIAMETER = 50.0
REFERENCE_SPEED = 150.0
REFERENCE_DT = 0.004


def scaled_speed(diameter: float) -> tuple[float, float]:
    """Belt speed and time step for a part of ``diameter`` (mm): 150 mm/s and
    4 ms for a 50 mm part, both scaled by ``sqrt(diameter / 50 mm)``.

    Under gravity, a geometry scaled by ``s`` behaves the same (same
    trajectories up to scale, same outcome) when speeds scale by ``sqrt(s)``
    and times by ``sqrt(s)`` (Froude similarity; Coulomb friction is scale
    free), so a 2 mm part at 30 mm/s is checked as a 50 mm part at 150 mm/s.
    A fixed 150 mm/s would throw millimetre parts around (inertia dominates)
    where the quasi-static model of spec 2.1 is meant to hold.

    Examples
    --------
    >>> scaled_speed(50.0)
    (150.0, 0.004)
    >>> [round(x, 4) for x in scaled_speed(2.0)]
    [30.0, 0.0008]
    """
    if not (math.isfinite(diameter) and diameter > 0):
        raise InvalidInput("the part diameter must be positive")
    f = math.sqrt(diameter / REFERENCE_DIAMETER)
    return REFERENCE_SPEED * f, REFERENCE_DT * f


@dataclass(frozen=True)
class ConveyorRun:
    """One simulated traversal of a belt layout.

    Attributes
    ----------
    times : (n,) array
        Sample times (s).
    poses : (n, 3) array
        ``(x, y, angle)`` of the part at each sample: the belt position of its
        centre of mass and the rotation (ccw, radians) of the part frame.
    touched : tuple of int
        Indices of the fences the part touched, in order of first contact.
    exit_orientations : tuple of float
        For each touched fence, in order, the part's orientation when it last
        left that fence: the contact direction (part frame, docs/formats.md) of
        the fence's exit normal (the tip's end normal, pointing into the belt).
    final_orientation : float
        The contact direction, in the part frame, of the last touched fence's
        exit normal when the run ended, in ``[0, 2*pi)`` (docs/formats.md); ``nan``
        if no fence was touched.
    final_edge : float
        The contact direction of the hull edge closest to
        ``final_orientation`` (the stable edge the part left on).
    misalignment : float
        ``final_orientation - final_edge`` (radians, ccw positive in the part
        frame; the edge's residual angle to the tip's exit direction).
    exited : bool
        Whether the part left the layout downstream (``False``: it jammed or
        ran out of time).
    """

    times: NDArray[np.float64]
    poses: NDArray[np.float64]
    touched: tuple[int, ...]
    exit_orientations: tuple[float, ...]
    final_orientation: float
    final_edge: float
    misalignment: float
    exited: bool


@dataclass(frozen=True)
class FenceSlide:
    """A part sliding along one straight fence (:func:`slide_along_fence`).

    Attributes
    ----------
    initial_contact : float
        Contact direction (part frame) of the fence normal when the part first
        touched it.
    final_contact : float
        Contact direction of the fence normal when the part settled.
    final_edge : float
        Contact direction of the hull edge flush with the fence at the end.
    misalignment : float
        ``final_contact - final_edge`` (0 when an edge lies flush).
    settle_push : float
        Normal push distance (along the fence normal, in part units) from the
        first contact until the orientation stopped changing by more than
        ``0.01`` rad.
    run : ConveyorRun
    """

    initial_contact: float
    final_contact: float
    final_edge: float
    misalignment: float
    settle_push: float
    run: ConveyorRun


class _Scene:
    """A pymunk space with a part on a belt and static fence polylines."""

    def __init__(
        self,
        part: Part,
        polylines: Sequence[NDArray[np.float64]],
        rails: tuple[float, float, float] | None,
        *,
        mu_fence: float,
        mu_belt: float,
        belt_speed: float,
        gravity: float,
        dt: float,
        n_support: int,
        fence_thickness: float,
        mu_tip: float | None = None,
        tip_from: Sequence[int] | None = None,
    ) -> None:
        import pymunk

        if not (mu_fence >= 0 and mu_belt > 0 and belt_speed > 0 and dt > 0 and gravity > 0):
            raise InvalidInput("physics needs mu_fence >= 0, mu_belt > 0, belt_speed > 0, dt > 0")
        self.part = part
        self.mu_belt = float(mu_belt)
        self.belt_speed = float(belt_speed)
        self.gravity = float(gravity)
        self.dt = float(dt)
        com = np.asarray(part.center_of_mass)
        v = np.asarray(part.vertices) - com
        rig = part_space(part, v)
        self.space = space = rig.space
        mass, moment, body = rig.mass, rig.moment, rig.body
        self.body = body
        self.fence_shapes: dict[object, int] = {}
        r = fence_thickness / 2
        # straight faces carry mu_fence, tips mu_tip (the part's shapes 1)
        mt = float(mu_fence if mu_tip is None else mu_tip)
        if mt < 0:
            raise InvalidInput("mu_tip must be non-negative")
        for i, line in enumerate(polylines):
            t0 = len(line) if tip_from is None else int(tip_from[i])
            for j, (a, b) in enumerate(zip(line[:-1], line[1:], strict=True)):
                seg = pymunk.Segment(space.static_body, tuple(a), tuple(b), r)
                seg.friction = mt if j >= t0 else float(mu_fence)
                seg.elasticity = 0.0
                space.add(seg)
                self.fence_shapes[seg] = i
        if rails is not None:
            width, y0, y1 = rails
            for x in (0.0, width):
                seg = pymunk.Segment(space.static_body, (x, y0), (x, y1), r)
                seg.friction = float(mu_fence)
                space.add(seg)
        import shapely

        self.local = v
        self.obstacles = shapely.MultiLineString([np.asarray(q) for q in polylines]) \
            if len(polylines) else None
        self.support, weights = _support_points(v, n_support)
        self.px = np.ascontiguousarray(self.support[:, 0])
        self.py = np.ascontiguousarray(self.support[:, 1])
        self.load = mass * self.gravity * weights
        self.mass = mass
        self.moment = moment
        # below this relative speed a point's friction grows linearly (the
        # implicit step keeps this stable for any dt)
        self.v_reg = 0.005 * self.belt_speed

    def place(self, x: float, y: float, angle: float) -> None:
        self.body.position = (x, y)
        self.body.angle = angle
        self.body.velocity = (0.0, -self.belt_speed)
        self.body.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(self.body)

    def free_gap(self) -> float:
        """Distance from the part to the nearest fence if the part rests on
        the belt (moves with it, no rotation), else 0."""
        b = self.body
        vx, vy = b.velocity
        v = self.belt_speed
        if abs(vx) + abs(vy + v) > 1e-3 * v or abs(b.angular_velocity) * self.part.scale > 1e-3 * v:
            return 0.0
        if self.obstacles is None:
            return math.inf
        import shapely

        c, s = math.cos(b.angle), math.sin(b.angle)
        P = self.local @ np.array([[c, s], [-s, c]]) + np.array([b.position.x, b.position.y])
        return float(shapely.distance(shapely.Polygon(P), self.obstacles))

    def translate_down(self, d: float) -> None:
        """Carry the resting part ``d`` downstream with the belt."""
        b = self.body
        b.position = (b.position.x, b.position.y - d)
        b.velocity = (0.0, -self.belt_speed)
        b.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(b)

    def step(self, contacts: bool = True) -> set[int]:
        b = self.body
        a = b.angle
        c, s = math.cos(a), math.sin(a)
        px, py = self.px, self.py
        rx = c * px - s * py
        ry = s * px + c * py
        vx, vy = b.velocity
        qy = vy + self.belt_speed
        w = b.angular_velocity
        ux = vx - w * ry
        uy = qy + w * rx
        # Coulomb friction as a viscous law c_i u_i integrated implicitly,
        # q_new = (M + dt D)^-1 M q (unconditionally stable), with c_i taken at
        # the speed the point will have after a Coulomb step (|u| - mu g dt):
        # a sliding point then loses exactly mu g dt, a slow one sticks
        sp = np.sqrt(ux * ux + uy * uy) - self.mu_belt * self.gravity * self.dt
        np.maximum(sp, self.v_reg, out=sp)
        ci = (self.mu_belt * self.load) / sp
        support_friction(b, ci, rx, ry, vx, qy, w, mass=self.mass, moment=self.moment,
                         dt=self.dt)
        self.space.step(self.dt)
        hit: set[int] = set()
        if not contacts:
            return hit

        def seen(arb: object) -> None:
            for sh in arb.shapes:  # type: ignore[attr-defined]
                i = self.fence_shapes.get(sh)
                if i is not None:
                    hit.add(i)

        b.each_arbiter(seen)
        return hit


def _exit_normal_angles(sides: Sequence[str], exit_angles: Sequence[float]) -> list[float]:
    """World angle of each fence's exit normal (pointing into the belt)."""
    return [(0.0 if s == "left" else math.pi) + e for s, e in zip(sides, exit_angles, strict=True)]


def _edge_of(part: Part, phi: float) -> float:
    th = edge_contact_directions(part)
    d = np.abs((th - phi + math.pi) % TWO_PI - math.pi)
    return float(th[int(np.argmin(d))])


def simulate_fences(
    part: Part,
    polylines: Sequence[NDArray[np.float64]],
    exit_normals: Sequence[float],
    *,
    initial_pose: tuple[float, float, float],
    mu_fence: float,
    mu_belt: float,
    belt_speed: float = 150.0,
    end_y: float | None = None,
    rails: tuple[float, float, float] | None = None,
    gravity: float = GRAVITY_MM,
    dt: float = 0.004,
    n_support: int = 64,
    fence_thickness: float | None = None,
    max_time: float | None = None,
    record_every: int = 5,
    mu_tip: float | None = None,
    tip_from: Sequence[int] | None = None,
) -> ConveyorRun:
    """Simulate a part on the belt among arbitrary fence polylines.

    ``exit_normals[i]`` is the world angle of fence ``i``'s exit normal (used
    to report orientations as contact directions).  The run ends when the
    part's centre of mass passes below ``end_y`` (default: one part radius
    below the lowest fence point) or at ``max_time``.  ``rails`` is
    ``(belt_width, y_low, y_high)`` to add the belt side walls.
    """
    x0, y0, a0 = (float(t) for t in initial_pose)
    rho = part.scale
    lines = [np.asarray(p, dtype=np.float64) for p in polylines]
    low = min((float(p[:, 1].min()) for p in lines), default=y0)
    end = low - 2 * rho if end_y is None else float(end_y)
    if max_time is None:
        max_time = 3.0 * max(y0 - end, rho) / belt_speed + 2.0
    thick = 0.02 * rho if fence_thickness is None else float(fence_thickness)
    scene = _Scene(part, lines, rails,
                   mu_fence=mu_fence, mu_belt=mu_belt, belt_speed=belt_speed,
                   gravity=gravity, dt=dt, n_support=n_support, fence_thickness=thick,
                   mu_tip=mu_tip, tip_from=tip_from)
    scene.place(x0, y0, a0)
    times = [0.0]
    poses = [(x0, y0, a0)]
    touched: list[int] = []
    last_touch: dict[int, float] = {}
    exited = False
    t = 0.0
    k = 0
    quiet = 0  # contact checks since the last contact
    b = scene.body
    while t < max_time:
        k += 1
        check = k % 4 == 0
        hit = scene.step(contacts=check)
        t += dt
        if check:
            quiet = 0 if hit else quiet + 1
        for i in hit:
            if i not in last_touch:
                touched.append(i)
            last_touch[i] = b.angle
        if k % record_every == 0:
            times.append(t)
            poses.append((b.position.x, b.position.y, b.angle))
        if b.position.y < end:
            exited = True
            break
        if check and quiet >= 2:
            # resting on the belt away from fences: carry it analytically
            gap = scene.free_gap()
            if gap > 0.1 * rho:
                d = min(gap - 0.05 * rho, b.position.y - end + 0.01 * rho)
                n_rec = max(1, int(d / (belt_speed * dt * record_every)))
                y_start = b.position.y
                for j in range(1, n_rec + 1):
                    times.append(t + (d / belt_speed) * j / n_rec)
                    poses.append((b.position.x, y_start - d * j / n_rec, b.angle))
                scene.translate_down(d)
                t += d / belt_speed
                if b.position.y < end:
                    exited = True
                    break
    if poses[-1][:2] != (b.position.x, b.position.y):
        times.append(t)
        poses.append((b.position.x, b.position.y, b.angle))
    exits = tuple(float((exit_normals[i] - last_touch[i]) % TWO_PI) for i in touched)
    if touched:
        phi = float((exit_normals[touched[-1]] - b.angle) % TWO_PI)
        edge = _edge_of(part, phi)
        mis = _wrap(phi - edge)
    else:
        phi = edge = mis = float("nan")
    return ConveyorRun(
        times=np.asarray(times),
        poses=np.asarray(poses),
        touched=tuple(touched),
        exit_orientations=exits,
        final_orientation=phi,
        final_edge=edge,
        misalignment=mis,
        exited=exited,
    )


def simulate_layout(
    part: Part,
    layout: BeltLayout,
    *,
    mu_fence: float,
    mu_belt: float,
    initial_pose: tuple[float, float, float],
    belt_speed: float = 150.0,
    gravity: float = GRAVITY_MM,
    dt: float = 0.004,
    n_support: int = 64,
    max_time: float | None = None,
    record_every: int = 5,
    mu_tip: float | None = None,
) -> ConveyorRun:
    """Simulate one traversal of a :class:`~partfeeder.feeders.fences.layout.BeltLayout`.

    Parameters
    ----------
    part : Part
    layout : BeltLayout
    mu_fence, mu_belt : float
        Coulomb coefficients part-fence and part-belt.
    initial_pose : (x, y, angle)
        Belt position of the centre of mass and rotation of the part frame
        (ccw radians); the part starts moving with the belt.
    belt_speed : float
        Belt speed (part units per second).
    gravity : float
        Part units per second squared (default: mm/s^2).
    dt : float
        Time step (s).
    n_support : int
        About this many footprint sample points carry the support friction.
    mu_tip : float, optional
        Part-tip friction; default ``min(mu_fence, layout.tip_friction)``: the
        layout's tips are faced with a low-friction surface (docs/layout.md).

    Returns
    -------
    ConveyorRun
        Orientations are contact directions of the fences' exit normals
        (``exit_angle`` from the across-belt direction) in the part frame.

    Examples
    --------
    >>> import math
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.feeders.fences.layout import layout_fences
    >>> part = Part.from_vertices([[0, 0], [40, 0], [40, 20], [0, 20]])
    >>> lay = layout_fences(part, [("left", -0.25 * math.pi)])
    >>> run = simulate_layout(part, lay, mu_fence=0.0, mu_belt=0.5,
    ...                       initial_pose=(25.0, lay.entry_y + 30.0, 0.3))
    >>> run.touched, run.exited
    ((0,), True)
    """
    fences = layout.fences
    polys = [np.asarray(f.points) for f in fences]
    if mu_tip is None:
        mu_tip = min(mu_fence, float(getattr(layout, "tip_friction", mu_fence)))
    normals = _exit_normal_angles([f.side for f in fences], [f.exit_angle for f in fences])
    return simulate_fences(
        part, polys, normals, initial_pose=initial_pose, mu_fence=mu_fence, mu_belt=mu_belt,
        belt_speed=belt_speed, end_y=-part.scale,
        rails=(layout.belt_width, -part.scale, layout.belt_length + 2 * part.scale),
        gravity=gravity, dt=dt, n_support=n_support, max_time=max_time,
        record_every=record_every, mu_tip=mu_tip, tip_from=[1] * len(fences),
    )


def slide_along_fence(
    part: Part,
    side: str,
    angle: float,
    contact_direction: float,
    *,
    mu_fence: float,
    mu_belt: float,
    belt_speed: float = 80.0,
    push: float = 3.0,
    gravity: float = GRAVITY_MM,
    dt: float = 0.004,
    n_support: int = 64,
) -> FenceSlide:
    """A part meeting one long straight fence with a given contact direction.

    The part is placed just upstream of the fence, rotated so that the fence
    normal has contact direction ``contact_direction`` in the part frame, and
    carried into the fence by the belt; the fence is long enough to push it
    ``push`` part radii along its normal.  Used to check the friction model
    (docs/friction.md): the settled edge should be
    ``push_function(part, offset=+-arctan(mu_fence))(contact_direction)``.

    Examples
    --------
    >>> import math
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.mechanics.push import push_function
    >>> bar = Part.from_vertices([[0, 0], [30, 0], [30, 10], [0, 10]])
    >>> r = slide_along_fence(bar, "left", -0.9, 0.9, mu_fence=0.3, mu_belt=0.5)
    >>> model = push_function(bar, offset=math.atan(0.3))(0.9)
    >>> bool(abs(r.final_edge - model) < 1e-9), abs(r.misalignment) < 0.01
    (True, True)
    """
    if side not in ("left", "right"):
        raise InvalidInput(f"side must be 'left' or 'right', not {side!r}")
    rho = part.scale
    ca, sa = math.cos(angle), abs(math.sin(angle))
    if not (0 < sa < 1):
        raise InvalidInput("the fence angle must lie strictly between 0 and 90 degrees")
    P = push * rho
    # sliding along the face per unit of normal push is at most tan|angle|
    L = 4 * rho + P * sa / ca + 4 * rho
    d = np.array([ca, math.sin(angle)]) if side == "left" else -np.array([ca, math.sin(angle)])
    n = np.array([-math.sin(angle), math.cos(angle)])
    start = np.zeros(2)
    line = np.stack([start, start + L * d])
    normal_world = math.pi / 2 + angle
    psi0 = normal_world - contact_direction
    # start 3 radii along the face and 1.5 radii (plus the gap) upstream of it
    c0 = start + 3 * rho * d + np.array([0.0, 1.05 * rho / n[1] + 0.5 * rho])
    # the belt carries the part P / cos(angle) to push it P along the normal
    t_max = (P / ca + 1.6 * rho) / belt_speed + 0.2
    run = simulate_fences(part, [line], [normal_world], initial_pose=(c0[0], c0[1], psi0),
                          mu_fence=mu_fence, mu_belt=mu_belt, belt_speed=belt_speed,
                          end_y=float(line[:, 1].min()) - 2 * rho, gravity=gravity, dt=dt,
                          n_support=n_support, record_every=1, max_time=t_max)
    poses = run.poses
    # orientation relative to the fence normal over time, and normal push
    phi = (normal_world - poses[:, 2]) % TWO_PI
    pos = poses[:, :2]
    belt_disp = np.stack([np.zeros(len(poses)), -belt_speed * run.times], axis=1) + pos[0]
    push_n = (pos - belt_disp) @ n
    touched = np.flatnonzero(push_n > 1e-3 * rho)
    i0 = int(touched[0]) if len(touched) else 0
    final = float(phi[-1])
    dev = np.abs((phi[i0:] - final + math.pi) % TWO_PI - math.pi)
    moving = np.flatnonzero(dev > 0.01)
    i_set = min(i0 + (int(moving[-1]) + 1 if len(moving) else 0), len(phi) - 1)
    edge = _edge_of(part, final)
    return FenceSlide(
        initial_contact=float(phi[max(i0 - 1, 0)]),
        final_contact=final,
        final_edge=edge,
        misalignment=_wrap(final - edge),
        settle_push=float(push_n[i_set] - push_n[i0]),
        run=run,
    )


@dataclass(frozen=True)
class TrialResult:
    """Random traversals of a layout (:func:`run_trials`).

    Attributes
    ----------
    success_rate : float
        Fraction of runs that touched every fence in order, left the layout,
        and ended on an edge equivalent to ``expected`` modulo ``period``.
    finals : (n,) array
        Final orientation (contact direction) of each run.
    edges : (n,) array
        Final hull edge of each run.
    misalignments : (n,) array
    ok : (n,) bool array
    all_touched : (n,) bool array
        Whether each run touched every fence, in order.
    initial_poses : (n, 3) array
    """

    success_rate: float
    finals: NDArray[np.float64]
    edges: NDArray[np.float64]
    misalignments: NDArray[np.float64]
    ok: NDArray[np.bool_]
    all_touched: NDArray[np.bool_]
    initial_poses: NDArray[np.float64]


def run_trials(
    part: Part,
    layout: BeltLayout,
    n: int,
    seed: int | None,
    *,
    expected: float,
    period: float = TWO_PI,
    mu_fence: float = 0.0,
    mu_belt: float = 0.5,
    belt_speed: float = 150.0,
    max_misalignment: float | None = None,
    tol: Tolerance = DEFAULT_TOLERANCE,
    **kwargs: object,
) -> TrialResult:
    """Run ``n`` traversals from random initial poses in the entry zone.

    Initial poses: a uniformly random rotation, and a centre of mass placed
    uniformly at random where the whole part lies within the layout's entry
    zone (``entry_width`` from the first fence's rail, above ``entry_y``).

    Returns
    -------
    TrialResult
        ``success_rate`` is the fraction of runs that touched every fence in
        order, left the layout and ended on a hull edge whose contact
        direction equals ``expected`` modulo ``period`` (and, with
        ``max_misalignment``, within that angle of it).

    Examples
    --------
    >>> import math
    >>> from partfeeder.geometry import Part
    >>> from partfeeder.feeders.fences.layout import layout_fences
    >>> part = Part.from_vertices([[0, 0], [40, 0], [40, 20], [0, 20]])
    >>> lay = layout_fences(part, [("left", -0.25 * math.pi)])
    >>> res = run_trials(part, lay, 2, seed=1, expected=math.pi / 2, period=math.pi)
    >>> res.ok.shape, 0.0 <= res.success_rate <= 1.0
    ((2,), True)
    """
    if n < 1:
        raise InvalidInput("run_trials needs n >= 1")
    rng = np.random.default_rng(seed)
    fences = layout.fences
    W = layout.belt_width
    F = layout.entry_width
    y0 = layout.entry_y
    com = np.asarray(part.center_of_mass)
    h = np.asarray(part.hull) - com
    first_left = fences[0].side == "left"
    poses = np.empty((n, 3))
    finals = np.empty(n)
    edges = np.empty(n)
    mis = np.empty(n)
    ok = np.zeros(n, dtype=bool)
    allt = np.zeros(n, dtype=bool)
    k = len(fences)
    for t in range(n):
        a = float(rng.uniform(0, TWO_PI))
        c, s = math.cos(a), math.sin(a)
        hr = h @ np.array([[c, s], [-s, c]])
        xmin, xmax = float(hr[:, 0].min()), float(hr[:, 0].max())
        lo_x, hi_x = (0.0, F) if first_left else (W - F, W)
        room = (hi_x - xmax) - (lo_x - xmin)
        x = (lo_x - xmin) + (float(rng.uniform(0, room)) if room > 0 else 0.5 * room)
        y = y0 - float(hr[:, 1].min()) + 0.01 * part.scale
        poses[t] = (x, y, a)
        run = simulate_layout(part, layout, mu_fence=mu_fence, mu_belt=mu_belt,
                              initial_pose=(x, y, a), belt_speed=belt_speed,
                              **kwargs)  # type: ignore[arg-type]
        finals[t], edges[t], mis[t] = run.final_orientation, run.final_edge, run.misalignment
        allt[t] = run.touched == tuple(range(k))
        if allt[t] and run.exited:
            d = (run.final_edge - expected + period / 2) % period - period / 2
            good = abs(d) <= ORIENTATION + tol.angle
            if max_misalignment is not None:
                good = good and abs(run.misalignment) <= max_misalignment
            ok[t] = good
    return TrialResult(float(ok.mean()), finals, edges, mis, ok, allt, poses)
