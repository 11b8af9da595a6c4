"""Plates with fences in MuJoCo (pinned 4.0.1): random drops (spec 5.4).

A ``partfeeder/plate-design@1`` design (docs/plates.md world frame: ``z`` up,
gravity ``-z``; plate ``i`` spans ``x in [0, width]``, ``y in [0, length]`` of
its frame ``F_i = [x_P y_P z_P]`` from its ``origin``, uphill ``+y``) becomes an
MJCF scene (:func:`plate_scene_xml`):

- each plate is a thin box on its plane, with low side walls on both rails,
  and a curved tip (a chain of boxes on the arc of radius ``tip_radius`` below
  its lower edge, turning the surface by ``pi/2 - slope``);
- each fence is a chain of boxes standing on the plate along its face: the
  layout's polyline ``points`` (straight face and tractrix tip) when the
  design has it, else a straight face from its mount ``(0, position)``
  (left) or ``(width, position)`` (right) for ``length`` and an arc of
  radius ``tip_radius`` that turns the face into the fall line (``-y_P``);
- the part is a free body with the design's mesh (MuJoCo collides with its
  convex hull) and the mesh's uniform-density mass and inertia; its body
  frame is the part frame moved to the centre of mass, so that the free
  joint's damping acts at the centre of mass (at a mesh vertex, as in the
  first version, the damping force, as large as the downhill pull, tipped
  the part over while it slid).

Lengths are converted to metres (``units``), so gravity is 9.81 m/s^2.  Fences
are frictionless (the model of spec 5.4); the plates have Coulomb friction
``mu_plate``, their curved tips ``mu_tip`` (default ``min(mu_plate,
TIP_FRICTION)``: a low-friction facing, as for fence tips), and the free
joint a viscous damping that caps the sliding speed at ``terminal_speed``
(the spec's quasi-static assumption: without it a part accelerates down a
metre-long plate to several m/s and flies off its tip).

A drop *succeeds* when the part, as it reaches the last plate's lower edge,
is within ``max_error`` of the orientation the design predicts there
(``final_orientation_world``, up to the final facet's symmetry about the
plate normal).  Headless: no rendering is needed; :func:`render_frame` draws
a picture with ``MUJOCO_GL=egl`` when available and otherwise returns
``None``.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.angles import TWO_PI
from partfeeder.errors import InvalidDesign, InvalidInput
from partfeeder.geometry.transforms import plate_frame
from partfeeder.geometry.transforms import random_rotation as _random_rotation

__all__ = ["UNIT_TO_M", "PlateScene", "plate_scene_xml", "drop_once", "run_drops",
           "critical_friction", "render_frame"]

#: friction of the plates' curved tips (faced with a low-friction
#: material, as the fence tips: ``feeders.fences.layout.TIP_FRICTION``)
TIP_FRICTION = 0.05

#: metres per unit of the part file
#: a drop succeeds when its pose at the last plate's lower edge is within
#: this angle (radians, :func:`pose_error`) of the predicted one
MAX_POSE_ERROR = 0.25


UNIT_TO_M = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "in": 0.0254, "um": 1e-6}



def _quat(R: NDArray[np.float64]) -> list[float]:
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(R).as_quat()
    return [float(w), float(x), float(y), float(z)]


def _box(name: str, centre: NDArray[np.float64], axes: NDArray[np.float64],
         half: tuple[float, float, float], cls: str) -> str:
    c = " ".join(f"{v:.9g}" for v in centre)
    q = " ".join(f"{v:.9g}" for v in _quat(axes))
    s = " ".join(f"{v:.9g}" for v in half)
    return f'<geom name="{name}" class="{cls}" type="box" pos="{c}" quat="{q}" size="{s}"/>'


def _frame_from(x: NDArray[np.float64], z: NDArray[np.float64]) -> NDArray[np.float64]:
    x = x / np.linalg.norm(x)
    z = z - np.dot(z, x) * x
    z = z / np.linalg.norm(z)
    return np.stack([x, np.cross(z, x), z], axis=1)


@dataclass(frozen=True)
class PlateScene:
    """An MJCF scene of a plate design and what is needed to judge a drop.

    Attributes
    ----------
    xml : str
        The MJCF document.
    scale : float
        Metres per part unit.
    plates : list of dict
        The design's plates (frames as matrices, origins and sizes in metres).
    expected : (k, 3, 3) array
        Predicted part orientations (part frame to world) on the last plate,
        one per symmetric equivalent.
    diameter : float
        The part's hull diameter, metres.
    """

    xml: str
    scale: float
    plates: list[dict[str, Any]]
    expected: NDArray[np.float64]
    diameter: float
    com: NDArray[np.float64]
    hull: NDArray[np.float64]


def plate_scene_xml(
    data: dict[str, Any],
    *,
    mu_plate: float = 0.3,
    density: float = 2700.0,
    timestep: float = 1e-3,
    n_arc: int = 24,
    apron: float = 0.0,
    mu_tip: float | None = None,
) -> PlateScene:
    """Build the MJCF scene of a ``partfeeder/plate-design@1`` object.

    Parameters
    ----------
    data : dict
        The design (``part`` with ``vertices`` and ``faces``, ``plates`` with
        their layout, ``final_orientation_world``).
    mu_plate : float
        Coulomb friction between part and plates (fences are frictionless).
    density : float
        kg/m^3, for the part's mass and inertia (uniform density).
    timestep : float
        Seconds.
    n_arc : int
        Boxes per curved tip (plate tips and circular fence tips).  A part
        lies flat on a box, so a chain of ``n`` boxes releases it up to
        ``(pi/2 - slope) / n`` short of vertical: with 5 boxes the facet left
        the tip 7-16° (once 75°) off the model's vertical release, with 24
        boxes 6-12° (once 22°) (docs/plates.md, "Hand-over").
    mu_tip : float, optional
        Coulomb friction of the plates' curved tips (default
        ``min(mu_plate, TIP_FRICTION)``).
    apron : float
        Extend every plate after the first this far upstream (part units):
        a catch apron for parts that leave the previous tip off-centre (0:
        the design's layout as it is).

    Raises
    ------
    InvalidDesign
        A field is missing or malformed.
    """
    if mu_tip is None:
        mu_tip = min(mu_plate, TIP_FRICTION)
    try:
        pd = data["part"]
        units = str(pd.get("units", "mm"))
        scale = UNIT_TO_M.get(units)
        if scale is None:
            raise InvalidDesign(f"unknown length units {units!r} (use {', '.join(UNIT_TO_M)})")
        V = np.asarray(pd["vertices"], dtype=np.float64) * scale
        Fc = np.asarray(pd["faces"], dtype=np.int64)
        com = np.asarray(pd["center_of_mass"], dtype=np.float64) * scale
        plates_in = data["plates"]
        Rw = _matrix(data["final_orientation_world"])
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidDesign(f"plate design is missing or has a bad field: {exc}") from exc
    if V.ndim != 2 or V.shape[1] != 3 or Fc.ndim != 2 or Fc.shape[1] != 3 or not plates_in:
        raise InvalidDesign("plate design needs a 3D part mesh and at least one plate")
    hv = V
    D = float(np.max(np.linalg.norm(hv[:, None, :] - hv[None, :, :], axis=2)))
    t = 0.5 * D  # plate and fence thickness: thick, so a falling part cannot tunnel through
    geoms: list[str] = []
    plates: list[dict[str, Any]] = []
    for i, p in enumerate(plates_in):
        try:
            F = np.asarray(p["frame_matrix"], dtype=np.float64)
            O = np.asarray(p["origin"], dtype=np.float64) * scale
            W = float(p["width"]) * scale
            L = float(p["length"]) * scale
            R = float(p["tip_radius"]) * scale
            slope = float(p["slope"])
            fences = p["fences"]
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidDesign(f"plate {i} is missing or has a bad field: {exc}") from exc
        x, y, z = F[:, 0], F[:, 1], F[:, 2]
        ext = apron * scale if i > 0 else 0.0
        lp = p.get("landing_point")
        land = (np.asarray(lp, dtype=np.float64) * scale if lp is not None
                else np.array([W / 2, L - 0.75 * D]))
        plates.append({"F": F, "origin": O, "width": W, "length": L + ext, "slope": slope,
                       "landing": land})
        Le = L + ext
        geoms.append(_box(f"plate{i}", O + F @ np.array([W / 2, Le / 2, -t / 2]), F,
                          (W / 2, Le / 2, t / 2), "plate"))
        for side, xs in (("l", -t / 2), ("r", W + t / 2)):
            geoms.append(_box(f"rail{i}{side}", O + F @ np.array([xs, Le / 2, D / 2]), F,
                              (t / 2, Le / 2, D / 2), "fence"))
        # curved plate tip: arc of radius R about the line through O - R z along x
        gam = 0.5 * math.pi - slope
        ctr = O - R * z
        phis = np.linspace(0.0, gam, n_arc + 1)
        pts = [ctr + R * (math.sin(f) * (-y) + math.cos(f) * z) for f in phis]
        for k in range(n_arc):
            a, b = pts[k], pts[k + 1]
            u = b - a
            n = 0.5 * (a + b) - ctr
            n /= np.linalg.norm(n)
            ax = _frame_from(x, n)
            c = 0.5 * (a + b) - n * t / 2 + x * W / 2
            # a convex chain: exact half-lengths leave no bump on the surface
            geoms.append(_box(f"tip{i}_{k}", c, ax, (W / 2, float(np.linalg.norm(u)) / 2, t / 2),
                              "tip"))
        for j, f in enumerate(fences):
            try:
                side = str(f["side"])
                th = float(f["angle"])
                pos = float(f["position"]) * scale
                ln = float(f["length"]) * scale
                rf = float(f.get("tip_radius") or 0.5 * D / scale) * scale
            except (KeyError, TypeError, ValueError) as exc:
                raise InvalidDesign(f"fence {j} of plate {i} has a bad field: {exc}") from exc
            if side == "left":
                start = np.array([0.0, pos])
                d = np.array([math.cos(th), math.sin(th)])
                ctr2 = lambda e, th=th, rf=rf: e + rf * np.array([math.sin(th), -math.cos(th)])  # noqa: E731
                psis = np.linspace(th, -0.5 * math.pi, n_arc + 1)
                arc = lambda c2, s, rf=rf: c2 + rf * np.array([-math.sin(s), math.cos(s)])  # noqa: E731
            elif side == "right":
                start = np.array([W, pos])
                d = -np.array([math.cos(th), math.sin(th)])
                ctr2 = lambda e, th=th, rf=rf: e + rf * np.array([math.sin(th), -math.cos(th)])  # noqa: E731
                psis = np.linspace(th + math.pi, 1.5 * math.pi, n_arc + 1)
                arc = lambda c2, s, rf=rf: c2 + rf * np.array([math.sin(s), -math.cos(s)])  # noqa: E731
            else:
                raise InvalidDesign(f"fence side must be 'left' or 'right', not {side!r}")
            if f.get("points"):
                # the layout's face polyline (straight face and tractrix tip)
                pp = np.asarray(f["points"], dtype=np.float64) * scale
                segs = list(zip(pp[:-1], pp[1:], strict=True))
            else:
                end = start + ln * d
                segs = [(start, end)]
                c2 = ctr2(end)
                ap = [arc(c2, s) for s in psis]
                segs += list(zip(ap[:-1], ap[1:], strict=True))
            for k, (a2, b2) in enumerate(segs):
                u2 = b2 - a2
                lu = float(np.linalg.norm(u2))
                if lu <= 0:
                    continue
                u2 = u2 / lu
                nrm = np.array([-u2[1], u2[0]])  # left of travel: the upstream face side
                if side == "right":
                    nrm = -nrm
                mid = 0.5 * (a2 + b2) - nrm * t / 2
                cw = O + F @ np.array([mid[0], mid[1], D / 2])
                ax = np.stack([F @ np.array([u2[0], u2[1], 0.0]),
                               F @ np.array([-u2[1], u2[0], 0.0]), z], axis=1)
                # the face is on the outside of the tip's turn: exact half-lengths
                geoms.append(_box(f"fence{i}_{j}_{k}", cw, ax, (lu / 2, t / 2, D / 2), "fence"))
    # the body frame sits at the centre of mass (the mesh is offset by -com):
    # the free joint's translational damping then acts at the centre of mass.
    # With the body frame at a mesh vertex (as before) the damping force, as
    # large as the downhill pull at the terminal speed, tipped the part over.
    com_s = " ".join(f"{-v:.9g}" for v in com)
    verts = " ".join(f"{v:.9g}" for v in V.ravel())
    faces = " ".join(str(int(v)) for v in Fc.ravel())
    xml = f"""<mujoco model="partfeeder-plates">
  <compiler angle="radian"/>
  <option timestep="{timestep:.9g}" gravity="0 0 -9.81" integrator="implicitfast"/>
  <default>
    <default class="plate"><geom friction="{mu_plate:.6g} 0.005 0.0001" condim="3"
      rgba="0.75 0.78 0.82 1"/></default>
    <default class="fence"><geom friction="0 0 0" condim="1" rgba="0.85 0.45 0.2 1"/></default>
    <default class="tip"><geom friction="{mu_tip:.6g} 0.005 0.0001" condim="3"
      rgba="0.6 0.66 0.75 1"/></default>
  </default>
  <asset><mesh name="part" vertex="{verts}" face="{faces}"/></asset>
  <worldbody>
    <light pos="0 0 5" dir="0 0 -1" directional="true"/>
    {chr(10).join('    ' + g for g in geoms)}
    <body name="part" pos="0 0 1">
      <freejoint name="free"/>
      <geom name="part" type="mesh" mesh="part" pos="{com_s}" density="{density:.6g}" condim="3"
        friction="{mu_plate:.6g} 0.005 0.0001" rgba="0.2 0.45 0.8 1"/>
    </body>
  </worldbody>
</mujoco>"""
    # expected orientations on the last plate, up to the final facet's symmetry
    Fl = plates[-1]["F"]
    spins = _spins(data)
    exp = np.stack([_rot(Fl[:, 2], s) @ Rw for s in spins])
    return PlateScene(xml, scale, plates, exp, D, com, V)


def _matrix(q: Any) -> NDArray[np.float64]:
    w, x, y, z = (float(v) for v in np.asarray(q, dtype=np.float64).reshape(4))
    from scipy.spatial.transform import Rotation

    return np.asarray(Rotation.from_quat([x, y, z, w]).as_matrix())


def _rot(axis: NDArray[np.float64], angle: float) -> NDArray[np.float64]:
    from scipy.spatial.transform import Rotation

    a = np.asarray(axis, dtype=np.float64)
    return np.asarray(Rotation.from_rotvec(a / np.linalg.norm(a) * angle).as_matrix())


def _spins(data: dict[str, Any]) -> list[float]:
    up = str(data.get("oriented_up_to", "part symmetry"))
    if up == "part symmetry":
        return [0.0]
    q = max(1, int(round(TWO_PI / float(data.get("period", TWO_PI)))))
    return [TWO_PI * k / q for k in range(q)]


def pose_error(A: NDArray[np.float64], B: NDArray[np.float64],
               hull: NDArray[np.float64]) -> float:
    """Angle (radians) between two poses of a part up to its own symmetry:
    ``2 asin(d / 2 rho)`` with ``d`` the Hausdorff distance between the hull
    vertices in the two poses and ``rho`` the
    largest vertex distance (``hull`` relative to the centre of mass).  For a
    rotation by ``t`` it is at most ``t``, with equality when the axis is
    perpendicular to the farthest vertex; a box turned by 180° about an axis
    of symmetry is in the same pose (error 0), which the rotation angle
    (``_angle_between``) would call 180°."""
    from scipy.spatial import cKDTree

    P, Q = hull @ A.T, hull @ B.T
    d = max(float(np.max(cKDTree(Q).query(P)[0])), float(np.max(cKDTree(P).query(Q)[0])))
    rho = float(np.max(np.linalg.norm(hull, axis=1)))
    return 2.0 * math.asin(min(1.0, d / (2.0 * rho)))


def _angle_between(A: NDArray[np.float64], B: NDArray[np.float64]) -> float:
    c = 0.5 * (float(np.trace(A @ B.T)) - 1.0)
    return float(math.acos(max(-1.0, min(1.0, c))))


@dataclass(frozen=True)
class Drop:
    """One drop: the outcome and the trajectory of the part."""

    success: bool
    error: float
    reached_end: bool
    time: float
    final_rotation: NDArray[np.float64] | None
    positions: NDArray[np.float64]
    plate_reached: int
    cause: str
    exit_x: tuple[float, ...]


def drop_once(scene: PlateScene, rotation: NDArray[np.float64], *, terminal_speed: float = 0.3,
              max_time: float = 30.0, max_error: float = MAX_POSE_ERROR, record_every: int = 100,
              model: Any = None) -> Drop:
    """Drop the part with the given initial rotation (part to world) onto the
    first plate, upstream of its first fence, and follow it down.

    The run ends when the part's centre of mass reaches the last plate's lower
    edge (success is judged there), falls below every plate, or at
    ``max_time`` seconds.
    """
    import mujoco

    m = model if model is not None else mujoco.MjModel.from_xml_string(scene.xml)
    c = _damping(m, scene, terminal_speed)
    m.dof_damping[:] = c * np.r_[np.ones(3), np.full(3, 0.25 * scene.diameter ** 2)]
    d = mujoco.MjData(m)
    p0 = scene.plates[0]
    F0, O0 = p0["F"], p0["origin"]
    D = scene.diameter
    land = O0 + F0 @ np.array([p0["landing"][0], p0["landing"][1], 0.0])
    Rr = np.asarray(rotation, dtype=np.float64)
    hull_w = (scene.hull - scene.com) @ Rr.T
    lift = float(-np.min(hull_w @ F0[:, 2])) + 0.05 * D
    pos = land + lift * F0[:, 2]
    # the body frame is the part frame moved to the centre of mass
    d.qpos[:3] = pos
    d.qpos[3:7] = _quat(Rr)
    mujoco.mj_forward(m, d)
    bid = m.body("part").id
    last = scene.plates[-1]
    Fl, Ol = last["F"], last["origin"]
    zmin = min(float(p["origin"][2]) for p in scene.plates) - 3 * D - 1.0
    n = int(max_time / m.opt.timestep)
    traj = []
    plate_reached = 0
    exit_x = [float("nan")] * len(scene.plates)
    fell = False
    for k in range(n):
        mujoco.mj_step(m, d)
        c = d.xipos[bid]
        if k % record_every == 0:
            traj.append(c.copy())
        P0 = scene.plates[plate_reached]
        loc0 = P0["F"].T @ (c - P0["origin"])
        if loc0[1] < 0.5 * D and -0.5 * D < loc0[2] < 2 * D and 0 <= loc0[0] <= P0["width"]:
            exit_x[plate_reached] = float(loc0[0] / P0["width"])
        for i in range(plate_reached + 1, len(scene.plates)):
            P = scene.plates[i]
            loc = P["F"].T @ (c - P["origin"])
            if -0.5 * D < loc[2] < 2 * D and 0 <= loc[0] <= P["width"] and loc[1] <= P["length"]:
                plate_reached = i
        loc = Fl.T @ (c - Ol)
        at_end = loc[1] < 0.5 * D and -0.5 * D < loc[2] < 2 * D
        if plate_reached == len(scene.plates) - 1 and at_end:
            R = d.xmat[bid].reshape(3, 3).copy()
            # up to the part's own symmetry (the design's pose classes)
            err = min(pose_error(R, E, scene.hull - scene.com) for E in scene.expected)
            return Drop(err <= max_error, err, True, float(d.time), R, np.asarray(traj),
                        plate_reached, "ok" if err <= max_error else "wrong orientation",
                        tuple(exit_x))
        if c[2] < zmin or not np.all(np.isfinite(c)):
            fell = True
            break
    cause = (f"missed plate {plate_reached + 2}" if fell and plate_reached + 1 < len(scene.plates)
             else "fell off" if fell else f"stuck on plate {plate_reached + 1}")
    return Drop(False, float("nan"), False, float(d.time), None, np.asarray(traj), plate_reached,
                cause, tuple(exit_x))


def critical_friction(data: dict[str, Any]) -> tuple[float, int, int]:
    """The largest part-plate friction coefficient with which the part still
    slides down every plate and along every fence (Coulomb, quasi-static):
    down plate ``i`` needs ``mu < tan(s_i)``; along a fence of angle
    ``theta`` the downhill pull along the face, ``g sin(s) sin|theta|``, must
    beat the plate's friction ``mu g cos(s)``: ``mu < tan(s) sin|theta|``.
    Returns ``(mu_max, plate, fence)`` (indices of the limiting fence, ``-1``
    when a plate's slope limits).

    Examples
    --------
    >>> d = {"plates": [{"slope": math.radians(45), "fences": [{"angle": math.radians(30)}]}]}
    >>> round(critical_friction(d)[0], 3)
    0.5
    """
    best = (math.inf, -1, -1)
    for i, p in enumerate(data["plates"]):
        s = float(p["slope"])
        best = min(best, (math.tan(s), i, -1))
        for j, f in enumerate(p["fences"]):
            best = min(best, (math.tan(s) * abs(math.sin(float(f["angle"]))), i, j))
    return best


def slow_factor(data: dict[str, Any], mu_plate: float) -> float:
    """The slowest sliding speed on the plates of ``data`` (down a plate of
    slope ``s``, or along a fence of angle ``theta`` on it) as a share of the
    terminal speed on a frictionless :data:`DAMPING_SLOPE` plate: with viscous
    damping the speed is proportional to the pull, ``sin(s) sin|theta| - mu
    cos(s)`` along a fence.  At least 0.05 (a design that cannot slide is
    reported by :func:`critical_friction`); time limits are divided by it.

    Examples
    --------
    >>> d = {"plates": [{"slope": math.radians(60), "fences": []}]}
    >>> round(slow_factor(d, 0.0), 6)
    1.0
    """
    best = 1.0
    for p in data["plates"]:
        sl = float(p["slope"])
        pulls = [math.sin(sl)] + [math.sin(sl) * abs(math.sin(float(f["angle"])))
                                  for f in p["fences"]]
        for pull in pulls:
            best = min(best, (pull - mu_plate * math.cos(sl)) / math.sin(DAMPING_SLOPE))
    return max(0.05, best)


def _damping(m: Any, scene: PlateScene, terminal_speed: float) -> float:
    """Viscous damping (N s/m) of the part (:func:`damping_constant`)."""
    del scene
    return damping_constant(float(m.body_mass[m.body("part").id]), terminal_speed)


def run_drops(
    data: dict[str, Any],
    trials: int,
    seed: int = 0,
    *,
    progress: Callable[[int], None] | None = None,
    mu_plate: float = 0.1,
    terminal_speed: float = 0.3,
    max_time: float | None = None,
    max_error: float = MAX_POSE_ERROR,
    apron: float = 0.0,
    rotations: list[NDArray[np.float64] | None] | None = None,
) -> Any:
    """Drop the part ``trials`` times from uniformly random rotations.

    ``rotations``: when given, each drop's world rotation at the last
    plate's lower edge (``None`` when it did not get there) is appended.

    Returns
    -------
    partfeeder.validation.physics.PhysicsResult
        ``finals`` holds each drop's orientation error (radians) at the last
        plate's edge (``None`` when the part did not get there); ``extra`` the
        error statistics and where stuck parts stopped.
    """
    import mujoco

    from partfeeder.stats import PhysicsResult

    if trials < 1:
        raise InvalidInput(f"--trials must be at least 1, not {trials}")
    scene = plate_scene_xml(data, mu_plate=mu_plate, apron=apron)
    model = mujoco.MjModel.from_xml_string(scene.xml)
    if max_time is None:  # four times the path length at the slowest sliding speed
        path = sum(p["length"] + 2 * scene.diameter for p in scene.plates)
        max_time = 4.0 * path / (terminal_speed * slow_factor(data, mu_plate))
    rng = np.random.default_rng(seed)
    ok: list[bool] = []
    errs: list[float | None] = []
    finals_R: list[NDArray[np.float64]] = []
    stuck: dict[str, int] = {}
    exits: list[float] = []
    times = []
    for _ in range(trials):
        dr = drop_once(scene, _random_rotation(rng), terminal_speed=terminal_speed,
                       max_time=max_time,
                       max_error=max_error, model=model)
        ok.append(dr.success)
        errs.append(dr.error if dr.reached_end else None)
        if rotations is not None:
            rotations.append(dr.final_rotation if dr.reached_end else None)
        if dr.cause != "ok":
            stuck[dr.cause] = stuck.get(dr.cause, 0) + 1
            if dr.cause.startswith("missed"):
                exits.append(dr.exit_x[dr.plate_reached])
        if dr.reached_end:
            times.append(dr.time)
            assert dr.final_rotation is not None
            finals_R.append(dr.final_rotation)
        if progress is not None:
            progress(1)
    fin = [e for e in errs if e is not None]
    notes = []
    mu_c, pi, fj = critical_friction(data)
    if mu_plate >= mu_c:
        what = (f"down plate {pi + 1}" if fj < 0 else
                f"along fence {fj + 1} of plate {pi + 1} "
                f"({math.degrees(abs(float(data['plates'][pi]['fences'][fj]['angle']))):.1f}° "
                f"on a {math.degrees(float(data['plates'][pi]['slope'])):.1f}° plate)")
        notes.append(f"with plate friction {mu_plate:g} the part cannot slide {what}: the design "
                     f"needs mu < {mu_c:.3f} (mu < tan(slope) sin|fence angle|)")
    if stuck:
        notes.append("failures: " + ", ".join(f"{k}: {v}" for k, v in sorted(stuck.items())))
    ex = [e for e in exits if math.isfinite(e)]
    if ex:
        notes.append(
            "parts that missed the next plate left the previous tip at "
            + ", ".join(f"{e:.2f}" for e in sorted(ex)[:8])
            + " of its width; the next plate's landing zone is centred on the design's "
              "'exit_point' (docs/plates.md, Layout)")
    groups: list[list[int]] = []
    for i, R in enumerate(finals_R):
        for g in groups:
            if pose_error(R, finals_R[g[0]], scene.hull - scene.com) <= max_error:
                g.append(i)
                break
        else:
            groups.append([i])
    if finals_R:
        sizes = sorted((len(g) for g in groups), reverse=True)
        notes.append(f"{len(finals_R)} run(s) reached the last plate's edge in {len(groups)} "
                     f"distinct orientation(s) (runs per orientation: "
                     f"{', '.join(map(str, sizes))})")
    if fin:
        notes.append(f"orientation error at the last plate's edge: median "
                     f"{math.degrees(float(np.median(fin))):.1f}°, success when <= "
                     f"{math.degrees(max_error):.1f}°")
    model_s = (f"MuJoCo {mujoco.__version__}: rigid part (mesh hull, uniform density), plates "
               f"with Coulomb friction {mu_plate:g}, frictionless fences and curved tips as box "
               f"chains, viscous damping for a terminal speed of {terminal_speed:g} m/s "
               "(quasi-static sliding)")
    extra = {"errors": errs, "failures": stuck, "distinct_final_orientations": len(groups),
             "mu_plate": mu_plate, "apron": apron,
             "critical_friction": mu_c,
             "terminal_speed": terminal_speed,
             "max_error": max_error, "median_time": float(np.median(times)) if times else None}
    return PhysicsResult(f"mujoco {mujoco.__version__}", model_s, tuple(ok), tuple(errs),
                         tuple(notes), extra)


def render_frame(scene: PlateScene, path: str, *, width: int = 640,
                 height: int = 480) -> str | None:
    """A PNG of the scene (offscreen, ``MUJOCO_GL=egl``); ``None`` with a
    one-line note on stderr when no offscreen GL context is available."""
    import sys

    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        import mujoco

        m = mujoco.MjModel.from_xml_string(scene.xml)
        m.vis.global_.offwidth = max(int(m.vis.global_.offwidth), width)
        m.vis.global_.offheight = max(int(m.vis.global_.offheight), height)
        d = mujoco.MjData(m)
        # the part at its drop point on the first plate, resting on its first face
        p0 = scene.plates[0]
        land = p0["origin"] + p0["F"] @ np.array([0.5 * p0["width"], p0["length"] - 0.75 *
                                                   scene.diameter, 0.6 * scene.diameter])
        d.qpos[:3] = land
        mujoco.mj_forward(m, d)
        pts = np.array([p["origin"] + p["F"] @ np.array([x, y, 0.0]) for p in scene.plates
                        for x in (0.0, p["width"]) for y in (0.0, p["length"])])
        with mujoco.Renderer(m, height, width) as r:
            cam = mujoco.MjvCamera()
            mujoco.mjv_defaultFreeCamera(m, cam)
            cam.lookat[:] = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
            cam.distance = 1.3 * float(np.linalg.norm(np.ptp(pts, axis=0)))
            cam.azimuth, cam.elevation = 135.0, -25.0
            r.update_scene(d, cam)
            img = r.render()
    except Exception as exc:  # noqa: BLE001 - any GL failure means: no picture
        sys.stderr.write(f"partfeeder: no MuJoCo picture ({type(exc).__name__}: {exc})\n")
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.imsave(path, img)
    return path


# ------------------------------------------------------- measured hand-over
#: slope at which the free joint's viscous damping lets a frictionless part
#: slide at ``terminal_speed``: one constant per part, so that the hand-over
#: scenes measured while designing and the whole cascade damp alike
DAMPING_SLOPE = math.radians(60.0)
#: perturbations of every measured hand-over: (roll about the plate normal,
#: radians; lateral offset, part diameters; speed factor).  A landing counts
#: as a transition of the state only if all of them agree
HANDOVER_PERTURBATIONS = ((0.0, 0.0, 1.0), (math.radians(2.0), 0.15, 0.8),
                          (-math.radians(2.0), -0.15, 1.2))


def damping_constant(mass: float, terminal_speed: float) -> float:
    """Viscous damping (N s/m) of the free joint: a frictionless part slides
    at ``terminal_speed`` down a plate of slope :data:`DAMPING_SLOPE`."""
    if not terminal_speed > 0:
        raise InvalidInput(f"terminal speed must be > 0, not {terminal_speed}")
    return mass * 9.81 * math.sin(DAMPING_SLOPE) / terminal_speed


@dataclass(frozen=True)
class HandoverGeometry:
    """Where the next plate lies under the previous plate's tip (part units).

    The part leaves plate ``i`` over its curved tip (radius ``tip_radius``)
    and falls vertically onto plate ``i + 1`` at its landing point, ``drop``
    below the centre of mass's exit point (``feeders.plates`` lays the
    cascade out with the same numbers)."""

    diameter: float
    rho: float
    tip_radius: float
    apron: float

    def drop(self, next_slope: float) -> float:
        """Vertical distance from the exit point of the centre of mass to the
        landing point: the part's radius over the tilted plate, the plate's
        rise over its apron, and a clearance of 1.25 diameters (no part of the
        next plate above the falling part)."""
        return (self.rho / math.cos(next_slope) + self.apron * math.sin(next_slope)
                + 1.25 * self.diameter)


def exit_point(F: NDArray[np.float64], origin: NDArray[np.float64], slope: float,
               heading: float, x: float, tip_radius: float, height: float) -> NDArray[np.float64]:
    """The centre of mass as it leaves a plate's curved tip with its facet
    vertical: the tip's end at ``x`` across, moved ``height`` (the centre of
    mass above the facet) horizontally downhill."""
    gam = 0.5 * math.pi - slope
    arc = math.sin(gam) * (-F[:, 1]) - (1 - math.cos(gam)) * F[:, 2]
    end = origin + x * F[:, 0] + tip_radius * arc
    g = np.array([math.cos(heading), math.sin(heading), 0.0])
    return np.asarray(end + height * g)


def _part_xml(V: NDArray[np.float64], Fc: NDArray[np.int64], com: NDArray[np.float64],
              density: float, mu: float) -> tuple[str, str]:
    com_s = " ".join(f"{-v:.9g}" for v in com)
    verts = " ".join(f"{v:.9g}" for v in V.ravel())
    faces = " ".join(str(int(v)) for v in Fc.ravel())
    asset = f'<asset><mesh name="part" vertex="{verts}" face="{faces}"/></asset>'
    body = f"""<body name="part" pos="0 0 1">
      <freejoint name="free"/>
      <geom name="part" type="mesh" mesh="part" pos="{com_s}" density="{density:.6g}" condim="3"
        friction="{mu:.6g} 0.005 0.0001"/>
    </body>"""
    return asset, body


def handover_scene_xml(V: NDArray[np.float64], Fc: NDArray[np.int64], com: NDArray[np.float64],
                       geo: HandoverGeometry, prev: tuple[float, float],
                       nxt: tuple[float, float], *, mu_plate: float, n_arc: int = 24,
                       density: float = 2700.0,
                       timestep: float = 1e-3) -> tuple[str, dict[str, Any]]:
    """MJCF of one hand-over, in metres: the lower end of plate ``prev``
    (slope, heading) with its curved tip, and plate ``nxt`` under it as the
    cascade's layout places it (:class:`HandoverGeometry`).  ``V``, ``com``
    and ``geo`` are in metres."""
    D = geo.diameter
    t = 0.5 * D
    Fp = plate_frame(*prev)
    W, Lp = 4.0 * D, 3.0 * D
    x, y, z = Fp[:, 0], Fp[:, 1], Fp[:, 2]
    O = np.zeros(3)
    geoms = [_box("plate0", O + Fp @ np.array([W / 2, Lp / 2, -t / 2]), Fp,
                  (W / 2, Lp / 2, t / 2), "plate")]
    R = geo.tip_radius
    gam = 0.5 * math.pi - prev[0]
    ctr = O - R * z
    phis = np.linspace(0.0, gam, n_arc + 1)
    pts = [ctr + R * (math.sin(f) * (-y) + math.cos(f) * z) for f in phis]
    for k in range(n_arc):
        a, b = pts[k], pts[k + 1]
        n = 0.5 * (a + b) - ctr
        n /= np.linalg.norm(n)
        c = 0.5 * (a + b) - n * t / 2 + x * W / 2
        geoms.append(_box(f"tip0_{k}", c, _frame_from(x, n),
                          (W / 2, float(np.linalg.norm(b - a)) / 2, t / 2), "tip"))
    Fn = plate_frame(*nxt)
    ex = exit_point(Fp, O, prev[0], prev[1], W / 2, R, 0.0)
    land = ex - np.array([0.0, 0.0, geo.drop(nxt[0])])
    # the next plate: 6 diameters across, from the apron above the landing
    # point to 8 diameters below it
    lo, hi = -8.0 * D, geo.apron
    geoms.append(_box("plate1", land + Fn @ np.array([0.0, 0.5 * (lo + hi), -t / 2]), Fn,
                      (3.0 * D, 0.5 * (hi - lo), t / 2), "plate"))
    asset, body = _part_xml(V, Fc, com, density, mu_plate)
    xml = f"""<mujoco model="partfeeder-handover">
  <compiler angle="radian"/>
  <option timestep="{timestep:.9g}" gravity="0 0 -9.81" integrator="implicitfast"/>
  <default>
    <default class="plate"><geom friction="{mu_plate:.6g} 0.005 0.0001" condim="3"/></default>
    <default class="fence"><geom friction="0 0 0" condim="1"/></default>
    <default class="tip"><geom friction="{min(mu_plate, TIP_FRICTION):.6g} 0.005 0.0001"
      condim="3"/></default>
  </default>
  {asset}
  <worldbody>
    {chr(10).join('    ' + g for g in geoms)}
    {body}
  </worldbody>
</mujoco>"""
    return xml, {"Fp": Fp, "Fn": Fn, "land": land, "W": W}


def handover_time(geo: HandoverGeometry, prev_slope: float, v_slide: float) -> float:
    """Time limit (s) of a measured hand-over: twice the time to slide the
    1.5 diameters to the previous plate's edge and over its curved tip at the
    sliding speed ``v_slide`` (m/s; ``geo`` in metres), plus 2 s to fall,
    land and settle.

    Examples
    --------
    >>> g = HandoverGeometry(0.05, 0.03, 0.125, 0.075)
    >>> round(handover_time(g, math.radians(90.0), 0.1), 3)
    3.5
    """
    path = 1.5 * geo.diameter + geo.tip_radius * (0.5 * math.pi - prev_slope)
    return 2.0 + 2.0 * path / v_slide


@dataclass(frozen=True)
class Landing:
    """Where one measured hand-over ended: the part's world rotation once it
    rests on the next plate (``None`` if it did not settle there), and how
    far down the next plate it travelled from the landing point meanwhile
    (part units)."""

    rotation: NDArray[np.float64] | None
    travel: float


def measure_handovers(part: Any, poses: list[NDArray[np.float64]], prev: tuple[float, float],
                      nxt: tuple[float, float], geo: HandoverGeometry, *, mu_plate: float,
                      terminal_speed: float = 0.3,
                      perturbations: tuple[tuple[float, float, float], ...] = (
                          HANDOVER_PERTURBATIONS),
                      max_time: float | None = None) -> list[list[Landing]]:
    """Measure in MuJoCo where the part lands after the hand-over from plate
    ``prev`` to plate ``nxt`` (slope, heading), for every pose in ``poses``
    (part-to-plate-frame rotations on ``prev``: the part resting on it as it
    slides to the tip), each under every perturbation.

    The part starts 1.5 diameters above ``prev``'s lower edge, sliding at its
    terminal speed; the run ends when it has rested on ``nxt`` (angular speed
    below 1 rad/s for 0.15 s with a hull facet within 3° of flat on the plate) or after
    ``max_time`` seconds (default :func:`handover_time`: on a 20° plate the
    part takes about 2 s to slide over the tip, and a fixed 3 s called many
    landings "not at rest").  ``part`` is a
    :class:`~partfeeder.geometry.polyhedron.Polyhedron`; ``geo`` in its units.
    """
    import mujoco

    scale = UNIT_TO_M.get(part.units, 1e-3)
    V = np.asarray(part.vertices, dtype=np.float64) * scale
    Fc = np.asarray(part.faces, dtype=np.int64)
    com = np.asarray(part.center_of_mass, dtype=np.float64) * scale
    hull = (np.asarray(part.hull_vertices, dtype=np.float64) * scale) - com
    g = HandoverGeometry(geo.diameter * scale, geo.rho * scale, geo.tip_radius * scale,
                         geo.apron * scale)
    xml, info = handover_scene_xml(V, Fc, com, g, prev, nxt, mu_plate=mu_plate)
    m = mujoco.MjModel.from_xml_string(xml)
    bid = m.body("part").id
    mass = float(m.body_mass[bid])
    c = damping_constant(mass, terminal_speed)
    m.dof_damping[:] = c * np.r_[np.ones(3), np.full(3, 0.25 * g.diameter ** 2)]
    d = mujoco.MjData(m)
    Fp, Fn, land = info["Fp"], info["Fn"], info["land"]
    normals = np.array([fa.normal for fa in part.facets])
    v_slide = max(0.02, 9.81 * (math.sin(prev[0]) - mu_plate * math.cos(prev[0])) * mass / c)
    D = g.diameter
    if max_time is None:
        max_time = handover_time(g, prev[0], v_slide)
    n = int(max_time / m.opt.timestep)
    cos_flat = math.cos(math.radians(3.0))
    settle_steps = int(0.15 / m.opt.timestep)
    out: list[list[Landing]] = []
    for P in poses:
        row = []
        for droll, dx, fv in perturbations:
            Rp = _rot(np.array([0.0, 0.0, 1.0]), droll) @ np.asarray(P)
            Rw = Fp @ Rp
            h = float(-np.min((hull @ Rw.T) @ Fp[:, 2]))
            mujoco.mj_resetData(m, d)
            d.qpos[:3] = Fp @ np.array([0.5 * info["W"] + dx * D, 1.5 * D, h + 1e-4])
            d.qpos[3:7] = _quat(Rw)
            d.qvel[:3] = -Fp[:, 1] * v_slide * fv
            mujoco.mj_forward(m, d)
            calm = 0
            res = Landing(None, math.nan)
            for _ in range(n):
                mujoco.mj_step(m, d)
                cpos = d.xipos[bid]
                loc = Fn.T @ (cpos - land)
                if loc[2] < -D or not np.all(np.isfinite(cpos)):
                    break
                if loc[2] < 1.5 * D:
                    R = d.xmat[bid].reshape(3, 3)
                    flat = float(np.max(normals @ (R.T @ (-Fn[:, 2])))) > cos_flat
                    calm = calm + 1 if flat and float(np.linalg.norm(d.qvel[3:6])) < 1.0 else 0
                if calm >= settle_steps:
                    res = Landing(d.xmat[bid].reshape(3, 3).copy(), float(-loc[1]) / scale)
                    break
            row.append(res)
        out.append(row)
    return out


#: a design is recommended only if at least this share of the seeded MuJoCo
#: drops ends in the predicted orientation
REQUIRED_RATE = 0.9


def physics_check(data: dict[str, Any], drops: int = 30, seed: int = 0, *,
                  mu_plate: float = 0.1, terminal_speed: float = 0.3,
                  required: float = REQUIRED_RATE,
                  rotations: list[NDArray[np.float64] | None] | None = None) -> dict[str, Any]:
    """Drop the part ``drops`` times (uniformly random initial orientations,
    seeded) through a ``partfeeder/plate-design@1`` design in MuJoCo and
    summarise: ``successes``, ``drops``, ``rate``, its 95% Wilson
    ``interval``, ``recommended`` (``rate >= required``), ``notes``.  The
    dict is what the design JSON holds as ``physics``; ``rotations`` as in
    :func:`run_drops`."""
    import mujoco

    from partfeeder.stats import wilson_interval

    res = run_drops(data, drops, seed, mu_plate=mu_plate, terminal_speed=terminal_speed,
                    rotations=rotations)
    k = int(sum(res.success))
    lo, hi = wilson_interval(k, drops)
    return {
        "engine": f"mujoco {mujoco.__version__}",
        "model": res.model,
        "drops": drops,
        "seed": seed,
        "successes": k,
        "rate": k / drops,
        "interval": [lo, hi],
        "confidence": 0.95,
        "required_rate": required,
        "recommended": k / drops >= required,
        "mu_plate": mu_plate,
        "terminal_speed": terminal_speed,
        "notes": list(res.notes),
    }


def plate_exits(data: dict[str, Any], starts: list[NDArray[np.float64]], *, mu_plate: float,
                terminal_speed: float = 0.3, resting: bool = True,
                max_time: float | None = None,
                checkpoints: list[Checkpoint | None] | None = None
                ) -> list[NDArray[np.float64] | None]:
    """Run the part down the single plate of ``data`` (a plate-design object
    with one plate: its fences as laid out) from each start rotation (part to
    world) at the plate's landing point, and return its rotation as its
    centre of mass reaches the plate's lower edge (``None``: stuck or fell).

    ``resting``: the part starts resting on the plate (a measured landing);
    else it is dropped from just above (random initial orientations).
    ``checkpoints``: when given, each run's :class:`Checkpoint` on the plate
    (``None`` when it did not get there) is appended."""
    import mujoco

    scene = plate_scene_xml(data, mu_plate=mu_plate)
    m = mujoco.MjModel.from_xml_string(scene.xml)
    bid = m.body("part").id
    c = damping_constant(float(m.body_mass[bid]), terminal_speed)
    m.dof_damping[:] = c * np.r_[np.ones(3), np.full(3, 0.25 * scene.diameter ** 2)]
    d = mujoco.MjData(m)
    P = scene.plates[0]
    F, O, D = P["F"], P["origin"], scene.diameter
    land = O + F @ np.array([P["landing"][0], P["landing"][1], 0.0])
    if max_time is None:
        max_time = 4.0 * (P["length"] + 2 * D) / (terminal_speed * slow_factor(data, mu_plate))
    n = int(max_time / m.opt.timestep)
    out: list[NDArray[np.float64] | None] = []
    for R0 in starts:
        mujoco.mj_resetData(m, d)
        R0 = np.asarray(R0, dtype=np.float64)
        lift = float(-np.min(((scene.hull - scene.com) @ R0.T) @ F[:, 2]))
        d.qpos[:3] = land + (lift + (1e-4 if resting else 0.05 * D)) * F[:, 2]
        d.qpos[3:7] = _quat(R0)
        mujoco.mj_forward(m, d)
        res = None
        ck = None
        for _ in range(n):
            mujoco.mj_step(m, d)
            cp = d.xipos[bid]
            loc = F.T @ (cp - O)
            if loc[2] < -D or not np.all(np.isfinite(cp)):
                break
            if ck is None and loc[1] < CHECKPOINT_Y * D and loc[2] < 2 * D:
                ck = _checkpoint(d, bid, F, O, scene.scale)
            if loc[1] < 0.5 * D and loc[2] < 2 * D:
                res = d.xmat[bid].reshape(3, 3).copy()
                break
        out.append(res)
        if checkpoints is not None:
            checkpoints.append(ck if res is not None else None)
    return out


#: a checkpoint is taken as the centre of mass passes this many part
#: diameters above a plate's lower edge (past the last fence's tip, before
#: the curved plate tip): where a run down the next plate starts from
CHECKPOINT_Y = 1.5


@dataclass(frozen=True)
class Checkpoint:
    """The state of the part on a plate near its lower end, in that plate's
    frame (docs/plates.md, "Physics before printing": the design's runs of
    the next plate start from the states of the drops, not from poses).

    ``rotation`` part to plate frame, ``position`` of the centre of mass
    from the plate's origin (part units), ``velocity`` (m/s) and ``spin``
    (angular velocity, rad/s), both in the plate frame."""

    rotation: NDArray[np.float64]
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    spin: NDArray[np.float64]

    def to_list(self) -> list[float]:
        return [*self.rotation.ravel().tolist(), *self.position.tolist(),
                *self.velocity.tolist(), *self.spin.tolist()]

    @classmethod
    def from_list(cls, v: Any) -> Checkpoint:
        a = np.asarray(v, dtype=np.float64)
        return cls(a[:9].reshape(3, 3), a[9:12], a[12:15], a[15:18])

    def start(self, F: NDArray[np.float64], origin: NDArray[np.float64]
              ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                         NDArray[np.float64]]:
        """The world start ``(rotation, position, velocity, spin)`` of
        :func:`segment_exits` for the plate with frame ``F`` and ``origin``
        (part units)."""
        return (F @ self.rotation, np.asarray(origin, dtype=np.float64) + F @ self.position,
                F @ self.velocity, F @ self.spin)


def _checkpoint(d: Any, bid: int, F: NDArray[np.float64], O: NDArray[np.float64],
                scale: float) -> Checkpoint:
    R = d.xmat[bid].reshape(3, 3).copy()
    # free joint: linear velocity in the world frame, angular in the body's
    v = np.asarray(d.qvel[:3], dtype=np.float64).copy()
    w = R @ np.asarray(d.qvel[3:6], dtype=np.float64)
    return Checkpoint(F.T @ R, F.T @ (d.xipos[bid] - O) / scale, F.T @ v, F.T @ w)


def segment_exits(data: dict[str, Any],
                  starts: Sequence[tuple[Any, ...]],
                  *, mu_plate: float, terminal_speed: float = 0.3,
                  max_time: float | None = None,
                  checkpoints: list[Checkpoint | None] | None = None,
                  max_failures: int | None = None,
                  ) -> list[NDArray[np.float64] | None]:
    """Run the part from each start ``(rotation, position, velocity[,
    spin])`` (world, part units; position of the centre of mass) through the
    plates of ``data`` (laid out as in the cascade) and return its rotation
    as its centre of mass reaches the last plate's lower edge (``None``:
    stuck, fell or timed out).  Used with the lower end of one plate and the
    whole next plate: one hand-over and the fences after it, as the cascade
    has them.  ``checkpoints`` as in :func:`plate_exits` (on the last
    plate).  ``max_failures``: stop once more runs than this did not get
    there (the list ends with that run's ``None``).  A run whose centre of
    mass moves less than :data:`STILL_DISTANCE` diameters in
    :data:`STILL_TIME` seconds is stuck."""
    import mujoco

    scene = plate_scene_xml(data, mu_plate=mu_plate)
    m = mujoco.MjModel.from_xml_string(scene.xml)
    bid = m.body("part").id
    c = damping_constant(float(m.body_mass[bid]), terminal_speed)
    m.dof_damping[:] = c * np.r_[np.ones(3), np.full(3, 0.25 * scene.diameter ** 2)]
    d = mujoco.MjData(m)
    last = scene.plates[-1]
    F, O, D = last["F"], last["origin"], scene.diameter
    if max_time is None:
        max_time = 4.0 * sum(p["length"] + 8 * D for p in scene.plates) / (
            terminal_speed * slow_factor(data, mu_plate))
    n = int(max_time / m.opt.timestep)
    zmin = float(O[2]) - 3 * D - last["length"]
    out: list[NDArray[np.float64] | None] = []
    for st in starts:
        R0, p0, v0 = (np.asarray(a, dtype=np.float64) for a in st[:3])
        mujoco.mj_resetData(m, d)
        d.qpos[:3] = p0 * scene.scale
        d.qpos[3:7] = _quat(R0)
        d.qvel[:3] = v0
        if len(st) > 3:  # the free joint's angular velocity is in the body frame
            d.qvel[3:6] = R0.T @ np.asarray(st[3], dtype=np.float64)
        mujoco.mj_forward(m, d)
        res = None
        ck = None
        still = int(STILL_TIME / m.opt.timestep)
        mark = d.xipos[bid].copy()
        for k in range(n):
            mujoco.mj_step(m, d)
            cp = d.xipos[bid]
            if cp[2] < zmin or not np.all(np.isfinite(cp)):
                break
            if (k + 1) % still == 0:
                if np.linalg.norm(cp - mark) < STILL_DISTANCE * D:
                    break  # at rest short of the edge: stuck
                mark = cp.copy()
            loc = F.T @ (cp - O)
            on = -0.5 * D < loc[2] < 2 * D and 0 <= loc[0] <= last["width"]
            if ck is None and on and loc[1] < CHECKPOINT_Y * D:
                ck = _checkpoint(d, bid, F, O, scene.scale)
            if loc[1] < 0.5 * D and on:
                res = d.xmat[bid].reshape(3, 3).copy()
                break
        if checkpoints is not None:
            checkpoints.append(ck if res is not None else None)
        if res is None:
            where = "; ".join(
                f"plate {k + 1} ({p['width'] / D:.2f} x {p['length'] / D:.2f} D): "
                f"{np.round(p['F'].T @ (d.xipos[bid] - p['origin']) / D, 2).tolist()} D"
                for k, p in enumerate(scene.plates))
            logging.getLogger(__name__).debug(
                "segment run %d: no exit after %.2f s (max %.2f s), at %s", len(out), d.time,
                max_time, where)
        out.append(res)
        if max_failures is not None and sum(r is None for r in out) > max_failures:
            break
    return out


#: a run of :func:`segment_exits` whose centre of mass moves less than
#: ``STILL_DISTANCE`` part diameters in ``STILL_TIME`` seconds is stuck (the
#: slowest sliding part, on a 20° plate with friction 0.1, covers several
#: diameters in that time)
STILL_TIME = 2.0
STILL_DISTANCE = 0.05
