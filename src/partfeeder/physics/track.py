"""A section of vibratory bowl-feeder track with a trap, in MuJoCo 4.0.1.

The physical counterpart of the quasi-static track model of spec 6.1 (R.-P.
Berretty, *Geometric design of part feeders*, PhD thesis, Utrecht
University, 2000, §6.1; the trap geometry of §6.3).  Headless: nothing is
rendered.

World frame = the track frame of the design (docs/formats.md, "Vibratory-bowl
track"), in metres: ``x`` along the track (parts move in ``+x``), ``y``
across it (the railing is the plane ``y = 0``, the track surface the strip
``0 <= y <= W``), ``z`` the track normal; the track's top surface is
``z = 0`` at rest.

- **Track tilt.**  The spec's track is "slightly tilted towards the railing
  so the part remains in contact with the railing" (§6.1).  The model keeps
  the track axis-aligned and tilts gravity instead:
  ``g (0, -sin(tilt), -cos(tilt))`` (plus ``-sin(incline)`` along ``x`` for
  the climb of a bowl's helix; 0 by default, an in-line section).
- **Track surface with the trap.**  The strip ``[x0, x1] x [0, W]`` minus
  the design's cut-out polygons (the ``trap.polygons`` of the design, the
  geometry written to DXF) is cut into vertical slabs at every vertex ``x``;
  each slab piece is convex (a trapezoid) and becomes one box (axis-aligned
  rectangles) or one convex mesh geom of thickness ``track_thickness``.
- **Railing.**  A wall ``y in [-t_r, 0]`` higher than the part, along the
  whole section, vibrating with the track; it reaches a part diameter below
  the surface, like the bowl's wall, so a part tipping into a cut-out along
  the railing slides down it.
- **Part.**  The planar outline extruded to ``thickness`` (default
  :data:`THICKNESS_FACTOR` times the part's smallest stable height), split
  into convex pieces the same way (MuJoCo collides convex geoms); the body
  frame is at the given centre of mass, with the mass and inertia of the
  uniform extruded outline (moved to the given centre of mass).
- **Vibration.**  The track body has one slide joint along the drive
  direction ``(cos beta, 0, sin beta)`` (``beta`` the drive angle from the
  surface), a mass :data:`TRACK_MASS_RATIO` times the part's and a spring
  tuned to the drive frequency: started with velocity ``A omega`` it
  oscillates ``s(t) = A sin(omega t)`` as a resonant bowl-feeder drive does,
  undisturbed by the part (semi-implicit Euler; the phase is reset to the
  exact sinusoid once per cycle).  The part is conveyed by friction and
  micro-throws, as on a real track; nothing pushes it artificially.

Drive defaults (:class:`Drive`) are those of electromagnetic bowl feeders:
50 Hz mains frequency (50-120 Hz in practice), 0.35 mm amplitude along the
drive direction (0.1-1 mm), drive angle 20° (15-30°), so the throw number
``Gamma = A omega^2 sin(beta) / g`` is 1.2 (the part leaves the surface for
a short part of each cycle, the usual operating point, ``Gamma`` 1-3).  The measured
conveying speed at these defaults is in docs/traps.md.

A trial ends when the part is **fed** (its centre of mass 0.6 hull
diameters past the last cut-out, still on the track surface), has **fallen** (centre
of mass below the track surface by more than the part's thickness: through
the cut-out, or off the inner edge ``y > W``, back into the bowl), is
**jammed** (at the trap -- its front past the first cut-out's start -- it
advanced less than a tenth of its diameter in ``jam_time``, default
:data:`JAM_TIME` = 2 s: wedged in the cut-out, neither fed nor rejected; a
real feeder stops there), or is **stuck** (the same anywhere else, or a
diverging simulation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.angles import TWO_PI
from partfeeder.errors import InvalidDesign, InvalidInput
from partfeeder.geometry.part import Part
from partfeeder.geometry.transforms import yaw_quaternion as _yaw_quat
from partfeeder.mechanics.placements import stable_placements
from partfeeder.physics.plates import UNIT_TO_M
from partfeeder.tolerance import DEFAULT_TOLERANCE, ROUNDING

if TYPE_CHECKING:  # pragma: no cover
    from partfeeder.traps.model import Trap

__all__ = [
    "unsafe_lengths",
    "rejection_depths",
    "track_warnings",
    "Drive",
    "TrackSettings",
    "TrackScene",
    "TrackTrial",
    "convex_pieces",
    "track_scene",
    "run_trial",
    "conveying_speed",
    "physical_limits",
    "static_margin_limit",
    "railing_hold_depth",
    "physical_margin_limit",
    "trap_margin_needs",
    "jam_check",
    "MAX_JAM_RATE",
    "DYNAMIC_MARGIN_FACTOR",
    "THICKNESS_FACTOR",
    "TRACK_MASS_RATIO",
    "JAM_TIME",
]

#: default part thickness: this factor times the smallest stable height
THICKNESS_FACTOR = 0.3

#: measured: a fed orientation whose centre of mass is less than this factor
#: times the part's thickness inside its support's hull falls off the
#: vibrating track at the default drive (docs/traps.md, "On a vibrating track")
DYNAMIC_MARGIN_FACTOR = 0.2

#: length of plain track before the first cut-out, in part diameters (room
#: for a run-up in which the part reaches its conveying speed and the railing)
RUN_UP = 4.0

#: mass of the vibrating track body relative to the part (the part does not
#: disturb the drive)
TRACK_MASS_RATIO = 1.0e5

#: a part that advances less than a tenth of its diameter in this time
#: (seconds) has jammed (at the trap) or is stuck (elsewhere)
JAM_TIME = 2.0

#: a design whose measured jam rate (:func:`jam_check`) exceeds this in any
#: orientation is refused by the jam rule (docs/traps.md)
MAX_JAM_RATE = 0.05

G = 9.81


@dataclass(frozen=True)
class Drive:
    """Sinusoidal drive of the track (electromagnetic bowl feeder).

    Attributes
    ----------
    frequency : float
        Hz (default 50: mains; 50-120 Hz in practice).
    amplitude : float
        Peak displacement along the drive direction, metres (default 0.35 mm).
    angle : float
        Drive angle from the track surface, radians (default 20°).
    """

    frequency: float = 50.0
    amplitude: float = 0.35e-3
    angle: float = math.radians(20.0)

    @property
    def omega(self) -> float:
        return TWO_PI * self.frequency

    @property
    def throw_number(self) -> float:
        """``Gamma = A omega^2 sin(beta) / g``: above 1 the part leaves the
        surface once per cycle (hopping conveyance)."""
        return self.amplitude * self.omega ** 2 * math.sin(self.angle) / G

    def to_dict(self) -> dict[str, float]:
        return {"frequency": self.frequency, "amplitude_m": self.amplitude,
                "angle": self.angle, "throw_number": self.throw_number}


@dataclass(frozen=True)
class TrackSettings:
    """Everything about the physical track besides the trap.

    Attributes
    ----------
    drive : Drive
    tilt : float
        Tilt of the surface towards the railing, radians (default 3°).
    incline : float
        Climb of the track along ``+x``, radians (default 0).
    friction : float
        Coulomb friction part-track (default 0.4; steel or plastic parts on
        a steel track 0.2-0.6).
    railing_friction : float
        Coulomb friction part-railing (default 0.2).
    thickness : float or None
        Part thickness in part units (default :data:`THICKNESS_FACTOR` times
        the smallest stable height).
    density : float
        kg/m^3 (default 2700, aluminium).
    timestep : float
        Seconds (default 1 ms: 20 steps per cycle at 50 Hz; the conveying
        speed agrees within 10 % with 0.25 and 0.5 ms, docs/traps.md).
    """

    drive: Drive = field(default_factory=Drive)
    tilt: float = math.radians(3.0)
    incline: float = 0.0
    friction: float = 0.4
    railing_friction: float = 0.2
    thickness: float | None = None
    density: float = 2700.0
    timestep: float = 1.0e-3

    def to_dict(self) -> dict[str, Any]:
        return {"drive": self.drive.to_dict(), "tilt": self.tilt, "incline": self.incline,
                "friction": self.friction, "railing_friction": self.railing_friction,
                "thickness": self.thickness, "density": self.density,
                "timestep": self.timestep}


# ------------------------------------------------------------ geometry
def convex_pieces(region: Any) -> list[NDArray[np.float64]]:
    """Convex pieces covering a shapely (Multi)Polygon without overlap:
    vertical slabs at every vertex ``x`` (each slab piece is a trapezoid),
    then neighbours merged while their union stays convex.

    Examples
    --------
    >>> import shapely
    >>> L = shapely.Polygon([(0, 0), (4, 0), (4, 1), (1, 1), (1, 3), (0, 3)])
    >>> ps = convex_pieces(L)
    >>> len(ps), round(sum(shapely.Polygon(p).area for p in ps), 9)
    (2, 6.0)
    """
    import shapely

    geoms = [g for g in getattr(region, "geoms", [region]) if not g.is_empty and g.area > 0]
    pieces: list[Any] = []
    for g in geoms:
        xs = sorted({float(x) for ring in [g.exterior, *g.interiors] for x, _ in ring.coords})
        y0, y1 = g.bounds[1] - 1.0, g.bounds[3] + 1.0
        for a, b in zip(xs[:-1], xs[1:], strict=True):
            if b - a <= 0:
                continue
            s = g.intersection(shapely.box(a, y0, b, y1))
            for p in getattr(s, "geoms", [s]):
                if p.geom_type == "Polygon" and p.area > ROUNDING * g.area:
                    pieces.append(p)
    merged = True
    while merged:
        merged = False
        for i in range(len(pieces)):
            for j in range(i + 1, len(pieces)):
                a, b = pieces[i], pieces[j]
                if a.intersection(b).length <= 0:
                    continue
                u = a.union(b)
                rel = DEFAULT_TOLERANCE.length
                if u.geom_type == "Polygon" and abs(u.convex_hull.area - u.area) <= rel * u.area:
                    pieces[i] = u.convex_hull
                    del pieces[j]
                    merged = True
                    break
            if merged:
                break
    out = []
    for p in pieces:
        v = np.asarray(p.simplify(0).exterior.coords)[:-1]
        out.append(v.astype(np.float64))
    return out


def _polygon_moments(v: NDArray[np.float64]
                     ) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Area, centroid and ``(int x^2, int y^2, int xy)`` about the origin."""
    x, y = v[:, 0], v[:, 1]
    x2, y2 = np.roll(x, -1), np.roll(y, -1)
    cr = x * y2 - x2 * y
    A = 0.5 * float(np.sum(cr))
    cx = float(np.sum((x + x2) * cr)) / (6 * A)
    cy = float(np.sum((y + y2) * cr)) / (6 * A)
    ixx = float(np.sum(cr * (x * x + x * x2 + x2 * x2))) / 12
    iyy = float(np.sum(cr * (y * y + y * y2 + y2 * y2))) / 12
    ixy = float(np.sum(cr * (x * y2 + 2 * x * y + 2 * x2 * y2 + x2 * y))) / 24
    return A, np.array([cx, cy]), np.array([ixx, iyy, ixy])


def _prism(name: str, v: NDArray[np.float64], z0: float, z1: float) -> str:
    pts = np.concatenate([np.c_[v, np.full(len(v), z0)], np.c_[v, np.full(len(v), z1)]])
    return f'<mesh name="{name}" vertex="{" ".join(f"{c:.9g}" for c in pts.ravel())}"/>'


def _is_rect(v: NDArray[np.float64]) -> bool:
    if len(v) != 4:
        return False
    xs, ys = np.unique(np.round(v[:, 0], 12)), np.unique(np.round(v[:, 1], 12))
    return len(xs) == 2 and len(ys) == 2


@dataclass(frozen=True)
class TrackScene:
    """An MJCF track section with a trap and what a trial needs.

    Lengths in metres; ``placements`` and ``trap`` keep the design's part
    units (``scale`` metres per unit).
    """

    xml: str
    scale: float
    settings: TrackSettings
    part: Part
    trap: Trap
    thickness: float
    track_width: float
    x_start: float
    x_end: float
    x_fed: float
    diameter: float
    n_part_geoms: int
    n_track_geoms: int


def track_scene(part: Part, trap: Trap, settings: TrackSettings | None = None,
                *, units: str | None = None) -> TrackScene:
    """Build the MuJoCo model of a track section carrying ``trap``.

    Parameters
    ----------
    part : Part
        The part, in its own frame and units.
    trap : Trap
        The cut-out in track coordinates (part units), as the design JSON
        stores it; its ``track_width`` is the track's width.
    settings : TrackSettings, optional
    units : str, optional
        Length units of the part (default ``part.units``).

    Raises
    ------
    InvalidInput
        Unknown units, non-positive thickness, friction or timestep.
    """
    import shapely

    s = settings or TrackSettings()
    u = units or getattr(part, "units", "mm") or "mm"
    scale = UNIT_TO_M.get(u)
    if scale is None:
        raise InvalidInput(f"unknown length units {u!r} (use {', '.join(UNIT_TO_M)})")
    if not (s.friction > 0 and s.railing_friction >= 0 and s.timestep > 0 and s.density > 0):
        raise InvalidInput("track physics needs friction > 0, railing friction >= 0, "
                           "timestep > 0 and density > 0")
    d = s.drive
    if not (d.frequency > 0 and d.amplitude > 0 and 0 < d.angle < math.pi / 2):
        raise InvalidInput("drive needs frequency > 0, amplitude > 0, 0 < angle < 90°")
    W = float(trap.track_width)
    if not math.isfinite(W) or W <= 0:
        raise InvalidDesign("the trap has no finite track width")
    pl, _ = stable_placements(part)
    heights = [p.height for p in pl]
    hv = np.asarray(part.hull, dtype=np.float64)
    D = float(np.max(np.linalg.norm(hv[:, None] - hv[None], axis=2)))
    t = float(s.thickness) if s.thickness is not None else THICKNESS_FACTOR * min(heights)
    if not t > 0:
        raise InvalidInput(f"part thickness must be > 0, not {t}")
    tx0 = min(float(T[:, 0].min()) for T in trap.polygons)
    tx1 = max(float(T[:, 0].max()) for T in trap.polygons)
    x_start = tx0 - RUN_UP * D
    x_end = tx1 + 2.0 * D
    x_fed = tx1 + 0.6 * D
    strip = shapely.box(x_start, 0.0, x_end, W)
    track = strip.difference(trap.shapely())
    tpieces = convex_pieces(track)
    ppieces = convex_pieces(shapely.Polygon(np.asarray(part.vertices)))
    c = np.asarray(part.center_of_mass, dtype=np.float64)
    # mass and inertia of the extruded outline about the given centre of mass
    rho = s.density
    A_tot, m_first = 0.0, np.zeros(2)
    I2 = np.zeros(3)
    for v in [np.asarray(part.vertices, dtype=np.float64)]:
        A, cen, mom = _polygon_moments((v - c) * scale)
        A_tot += A
        m_first += A * cen
        I2 += mom
    ts = t * scale
    mass = rho * A_tot * ts
    Ixx = rho * ts * I2[1] + mass * ts ** 2 / 12
    Iyy = rho * ts * I2[0] + mass * ts ** 2 / 12
    Izz = rho * ts * (I2[0] + I2[1])
    Ixy = -rho * ts * I2[2]
    meshes, pgeoms, tgeoms = [], [], []
    for k, v in enumerate(ppieces):
        meshes.append(_prism(f"p{k}", (v - c) * scale, -ts / 2, ts / 2))
        pgeoms.append(f'<geom name="part{k}" type="mesh" mesh="p{k}" class="part"/>')
    tt = ts  # track slab thickness
    for k, v in enumerate(tpieces):
        vv = v * scale
        if _is_rect(vv):
            lo, hi = vv.min(axis=0), vv.max(axis=0)
            cen, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
            tgeoms.append(f'<geom name="track{k}" type="box" class="track" '
                          f'pos="{cen[0]:.9g} {cen[1]:.9g} {-tt / 2:.9g}" '
                          f'size="{half[0]:.9g} {half[1]:.9g} {tt / 2:.9g}"/>')
        else:
            meshes.append(_prism(f"t{k}", vv, -tt, 0.0))
            tgeoms.append(f'<geom name="track{k}" type="mesh" mesh="t{k}" class="track"/>')
    H = max(heights) * scale
    rail_h = 2.0 * ts + 0.1 * H
    Dm = D * scale
    L = (x_end - x_start) * scale
    rail = (f'<geom name="railing" type="box" class="railing" '
            f'pos="{(x_start * scale + L / 2):.9g} {-0.05 * H:.9g} {(rail_h - Dm) / 2:.9g}" '
            f'size="{L / 2:.9g} {0.05 * H:.9g} {(rail_h + Dm) / 2:.9g}"/>')
    gx = -G * math.sin(s.incline)
    gy = -G * math.cos(s.incline) * math.sin(s.tilt)
    gz = -G * math.cos(s.incline) * math.cos(s.tilt)
    M = TRACK_MASS_RATIO * mass
    k_spring = M * d.omega ** 2
    ax = f"{math.cos(d.angle):.9g} 0 {math.sin(d.angle):.9g}"
    tc = max(2.0 * s.timestep, 2.0e-3 * min(1.0, 50.0 / d.frequency))
    xml = f"""<mujoco model="partfeeder-track">
  <compiler angle="radian"/>
  <option timestep="{s.timestep:.9g}" gravity="{gx:.9g} {gy:.9g} {gz:.9g}" integrator="Euler">
    <flag multiccd="enable"/>
  </option>
  <default>
    <geom solref="{tc:.6g} 1" solimp="0.95 0.99 0.001"/>
    <default class="track"><geom friction="{s.friction:.6g} 0.005 0.0001" condim="3"
      rgba="0.7 0.72 0.75 1"/></default>
    <default class="railing"><geom friction="{s.railing_friction:.6g} 0.005 0.0001"
      condim="3" rgba="0.4 0.4 0.45 1"/></default>
    <default class="part"><geom friction="{s.friction:.6g} 0.005 0.0001" condim="3"
      rgba="0.2 0.45 0.8 1"/></default>
  </default>
  <asset>
    {chr(10).join('    ' + x for x in meshes)}
  </asset>
  <worldbody>
    <body name="track" gravcomp="1">
      <joint name="drive" type="slide" axis="{ax}" stiffness="{k_spring:.9g}" damping="0"
        armature="0" limited="false"/>
      <inertial pos="0 0 {-tt:.9g}" mass="{M:.9g}" diaginertia="{M:.9g} {M:.9g} {M:.9g}"/>
      {rail}
      {chr(10).join('      ' + g for g in tgeoms)}
    </body>
    <body name="part" pos="0 0 0.1">
      <freejoint name="free"/>
      <inertial pos="0 0 0" mass="{mass:.9g}"
        fullinertia="{Ixx:.9g} {Iyy:.9g} {Izz:.9g} {Ixy:.9g} 0 0"/>
      {chr(10).join('      ' + g for g in pgeoms)}
    </body>
  </worldbody>
</mujoco>"""
    return TrackScene(xml, scale, s, part, trap, t, W, x_start, x_end, x_fed, D,
                      len(pgeoms), len(tgeoms))


# ------------------------------------------------------------ trials
@dataclass(frozen=True)
class TrackTrial:
    """One run of the part over the trap.

    Attributes
    ----------
    outcome : str
        ``"fed"``, ``"fell"`` (through the cut-out or off the inner edge),
        ``"jammed"`` (no progress at the trap within the jam time: wedged in
        the cut-out) or ``"stuck"`` (no progress elsewhere, or the
        simulation diverged).
    where : str
        ``"trap"`` (fell over a cut-out), ``"inner edge"`` (fell off
        ``y > W``), ``"track"`` (fell elsewhere) or ``""``.
    x : float
        Centre of mass ``x`` at the end (part units).
    time : float
        Simulated seconds.
    orientation : float
        In-plane orientation at the end (contact direction, radians, the
        track-frame convention ``sigma = pi/2 - yaw``).
    entry_orientation : float
        The same when the part reached the first cut-out.
    flipped : bool
        The part ended upside down or on its side.
    speed : float
        Mean conveying speed before the trap, part units per second (over
        the run-up; ``nan`` without one).
    entry_offset : float
        How far the part rode off the railing when it reached the first
        cut-out: its lowest point's distance from ``y = 0`` (part units).
    """

    outcome: str
    where: str
    x: float
    time: float
    orientation: float
    entry_orientation: float
    flipped: bool
    speed: float
    entry_offset: float = math.nan


def _yaw_of(R: NDArray[np.float64]) -> float:
    return math.atan2(float(R[1, 0]), float(R[0, 0]))


def _rest_height_offset(part: Part, yaw: float) -> float:
    """Distance of the centre of mass from the railing when the part, turned
    by ``yaw``, touches it (part units)."""
    a = yaw
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    v = (np.asarray(part.vertices) - part.center_of_mass) @ R.T
    return float(-np.min(v[:, 1]))


def run_trial(scene: TrackScene, orientation: float, *, x_gap: float = 0.0,
              y_offset: float = 0.0, phase: float = 0.0, settle: float = 0.0,
              max_time: float = 60.0, model: Any = None,
              jam_time: float = JAM_TIME) -> TrackTrial:
    """Put the part on the track in in-plane ``orientation`` (a contact
    direction: ``orientation`` maps to ``+y``, as for a stable orientation,
    spec 6.1) with its front ``x_gap`` (part units) before the first cut-out
    plus ``settle`` (part units of extra run-up), ``y_offset`` away from the
    railing, the drive at ``phase``; run until it is fed, falls, jams at
    the trap or sticks elsewhere (less than a tenth of a diameter of progress
    in ``jam_time`` seconds), or ``max_time`` passes (``"stuck"``).
    """
    import mujoco

    m = model if model is not None else mujoco.MjModel.from_xml_string(scene.xml)
    d = mujoco.MjData(m)
    sc = scene.scale
    yaw = math.pi / 2 - float(orientation)
    cy = _rest_height_offset(scene.part, yaw)
    R = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    v = (np.asarray(scene.part.vertices) - scene.part.center_of_mass) @ R.T
    tx0 = min(float(T[:, 0].min()) for T in scene.trap.polygons)
    x0 = tx0 - float(np.max(v[:, 0])) - x_gap - settle
    x0 = max(x0, scene.x_start - float(np.min(v[:, 0])) + 0.01 * scene.diameter)
    dr = scene.settings.drive
    w, A = dr.omega, dr.amplitude
    d.qpos[0] = A * math.sin(phase)
    d.qvel[0] = A * w * math.cos(phase)
    lift = 0.02 * scene.thickness * sc
    track_z = A * math.sin(phase) * math.sin(dr.angle)
    d.qpos[1:4] = [x0 * sc, (cy + y_offset) * sc, track_z + scene.thickness * sc / 2 + lift]
    d.qpos[4:8] = _yaw_quat(yaw)
    mujoco.mj_forward(m, d)
    per = max(1, int(round(1.0 / (dr.frequency * m.opt.timestep))))
    h = m.opt.timestep
    bid = m.body("part").id
    D, W, t = scene.diameter, scene.track_width, scene.thickness
    last_x, last_t = x0, 0.0
    entry = math.nan
    t_entry = x_entry = entry_off = math.nan
    steps = 0
    outcome, where = "stuck", ""
    n_max = int(max_time / h)
    while steps < n_max:
        mujoco.mj_step(m, d, nstep=per)
        steps += per
        # reset the drive to the exact sinusoid (no drift of amplitude or phase)
        tt = steps * h
        d.qpos[0] = A * math.sin(w * tt + phase)
        d.qvel[0] = A * w * math.cos(w * tt + phase)
        p = d.xipos[bid] / sc
        x, y, z = float(p[0]), float(p[1]), float(p[2])
        if not all(map(math.isfinite, (x, y, z))):
            outcome, where = "stuck", "unstable"
            break
        if math.isnan(entry) and x + 0.5 * D >= tx0:
            Rm = d.xmat[bid].reshape(3, 3)
            entry = (math.pi / 2 - _yaw_of(Rm)) % TWO_PI
            t_entry, x_entry = tt, x
            entry_off = y - _rest_height_offset(scene.part, _yaw_of(Rm))
        if z < -t:
            outcome = "fell"
            where = "inner edge" if y > W else "trap" if x >= tx0 - 0.5 * D else "track"
            break
        if x >= scene.x_fed:
            outcome = "fed"
            break
        if x - last_x >= 0.1 * D:
            last_x, last_t = x, tt
        elif tt - last_t > jam_time:
            if x + 0.5 * D >= tx0:
                outcome, where = "jammed", "trap"
            break
    Rm = d.xmat[bid].reshape(3, 3)
    flipped = bool(Rm[2, 2] < 0.7)
    ori = (math.pi / 2 - _yaw_of(Rm)) % TWO_PI
    x_now = float(d.xipos[bid][0] / sc)
    # speed over the run-up, leaving out the first half diameter (start-up)
    speed = math.nan
    if not math.isnan(t_entry) and x_entry - x0 > 1.0 * D:
        speed = (x_entry - x0) / t_entry
    return TrackTrial(outcome, where, x_now, float(d.time), ori,
                      entry if not math.isnan(entry) else ori, flipped, speed, entry_off)


def conveying_speed(scene: TrackScene, orientation: float, *, run_up: float = 2.0,
                    model: Any = None) -> float:
    """Measured conveying speed (part units per second) of the part in
    ``orientation`` over ``run_up`` diameters of plain track before the trap."""
    tr = run_trial(scene, orientation, settle=run_up * scene.diameter, max_time=30.0,
                   model=model)
    return tr.speed


def physical_limits(thickness: float, height_of_com: float, settings: Any,
                    scale: float = 1e-3) -> dict[str, float]:
    """The two limits of the quasi-static model on a real track, for a part
    of ``thickness`` whose centre of mass is ``height_of_com`` from the
    railing (part units; ``scale`` metres per unit).

    ``static_margin``
        With the surface tilted by ``tau`` towards the railing, the railing
        carries ``m g sin(tau)``; the support's centre of pressure is then
        not under the centre of mass but anywhere within
        ``(t / 2) tan(tau)`` of it (the railing's reaction acts somewhere on
        the part's side face, height 0..t), and the railing's friction
        ``mu_r m g sin(tau)`` can carry a moment worth another
        ``mu_r c_y tan(tau)``.  A trap parameter closer than
        ``delta = tan(tau) (t / 2 + mu_r c_y)`` to its critical value is not
        decided by the model on a tilted track.
    ``fall_time``
        ``sqrt(2 t / g)``: the free-fall time through the part's thickness, a
        lower bound of the time a part unsafe over a cut-out needs to drop
        into it.  At conveying speed ``v``, an orientation unsafe over less
        than ``v * fall_time`` of track crosses the cut-out before it falls.
    """
    tau = float(settings.tilt)
    delta = math.tan(tau) * (0.5 * thickness + settings.railing_friction * height_of_com)
    return {"static_margin": float(delta),
            "fall_time": math.sqrt(2.0 * thickness * scale / G)}


def static_margin_limit(part: Part, settings: TrackSettings | None = None) -> float:
    """:func:`physical_limits` ``static_margin`` for ``part`` with the default
    thickness (or ``settings.thickness``) and its largest distance of the
    centre of mass from the railing (part units): trap parameters closer than
    this to a critical value are not decided by the quasi-static model on a
    tilted track.

    Examples
    --------
    >>> r = Part.from_vertices([[0, 0], [40, 0], [40, 20], [0, 20]])
    >>> round(static_margin_limit(r), 3)
    0.367
    """
    s = settings or TrackSettings()
    pl, _ = stable_placements(part)
    t = float(s.thickness) if s.thickness is not None else \
        THICKNESS_FACTOR * min(p.height for p in pl)
    return physical_limits(t, max(float(p.com[1]) for p in pl), s)["static_margin"]



def railing_hold_depth(thickness: float, settings: TrackSettings | None = None) -> float:
    """How far beyond the support's edge the centre of mass of a part tipping
    *towards the railing* may lie while the railing still holds it (part
    units, for a part of ``thickness``).

    Tipping towards the railing about the support's edge at ``y = nu``
    moves the part's upper railing-side edge into the railing, so the part
    can only tip by sliding away from the railing over that edge; with the
    centre of mass a horizontal distance ``e`` beyond the edge, the moments
    about the edge ask the edge's friction for
    ``m g (e cos(tau) / t - sin(tau) / 2)``, which it supplies up to
    ``mu m g cos(tau)``.  The part is held (fed although the model rejects
    it) while ``e <= t (mu + tan(tau) / 2)``.  Parts tipping away from the
    railing (balconies, the far side of canyons) are not affected.

    Examples
    --------
    >>> round(railing_hold_depth(10.0), 3)
    4.262
    """
    s = settings or TrackSettings()
    return float(thickness) * (s.friction + 0.5 * math.tan(s.tilt))



def physical_margin_limit(part: Part, settings: TrackSettings | None = None) -> float:
    """The smallest trap margin (part units) a design needs on the vibrating
    track: the larger of :func:`static_margin_limit` and
    :data:`DYNAMIC_MARGIN_FACTOR` times the part's thickness (measured at the
    default drive, docs/traps.md).

    Examples
    --------
    >>> r = Part.from_vertices([[0, 0], [40, 0], [40, 20], [0, 20]])
    >>> round(physical_margin_limit(r), 3)
    1.2
    """
    s = settings or TrackSettings()
    pl, _ = stable_placements(part)
    t = float(s.thickness) if s.thickness is not None else \
        THICKNESS_FACTOR * min(p.height for p in pl)
    return max(static_margin_limit(part, s), DYNAMIC_MARGIN_FACTOR * t)


def unsafe_lengths(verdicts: list[Any]) -> list[float]:
    """Per orientation, the longest run of placements along the track over
    which the exact analysis finds the part unsafe (0 for fed ones); a part
    that crosses it faster than it can fall passes
    (:func:`partfeeder.physics.track.physical_limits`)."""
    out = []
    for v in verdicts:
        out.append(max((b - a for a, b in v.unsafe), default=0.0) if not v.fed else 0.0)
    return [float(x) for x in out]


def rejection_depths(placements: list[Any], verdicts: list[Any], trap: Any,
                     samples: int = 60) -> list[tuple[float, bool]]:
    """Per orientation, how far the centre of mass gets outside the convex
    hull of the supported area (the lever arm gravity tips the part with),
    sampled at ``samples`` placements in every unsafe interval of the exact
    analysis, and whether the part then tips towards the railing (the hull
    lies on the side away from the railing).  ``(0, False)`` for fed
    orientations.  A diagnostic for the physics, not part of the exact
    analysis."""
    import shapely

    T = trap.shapely()
    out = []
    for p, v in zip(placements, verdicts, strict=True):
        best, towards = 0.0, False
        for a, b in v.unsafe:
            for q in np.linspace(a, b, samples + 2)[1:-1]:
                S = shapely.Polygon(p.at(float(q))).difference(T)
                c = shapely.Point(float(q), float(p.com[1]))
                if S.is_empty:
                    continue
                h = S.convex_hull
                dist = float(h.distance(c))
                if dist > best:
                    from shapely.ops import nearest_points

                    n = nearest_points(h, c)[0]
                    best, towards = dist, bool(n.y > c.y + 0.5 * dist)
        out.append((best, towards))
    return out


def track_warnings(d: Any, settings: Any = None, speed: float | None = None
                   ) -> tuple[list[dict[str, Any]], list[str]]:
    """What the vibrating track is expected to do differently from the exact
    analysis, from the limits measured with
    :func:`partfeeder.validation.traps.run_trap_physics`
    (docs/traps.md, "On a vibrating track"): per orientation
    ``{rejection_depth, tips_towards_railing, unsafe_length}`` and warnings
    for people -- the design's margin below
    :func:`partfeeder.physics.track.physical_margin_limit`, a rejected
    orientation the railing holds (:func:`partfeeder.physics.track.railing_hold_depth`),
    or one unsafe over less track than it crosses in its fall time at
    ``speed`` (part units/s; default the track speed of
    :mod:`partfeeder.throughput`)."""
    from partfeeder.throughput import default_speed

    s = settings or TrackSettings()
    part = d.part
    t = float(s.thickness) if s.thickness is not None else \
        THICKNESS_FACTOR * min(p.height for p in d.placements)
    hold = railing_hold_depth(t, s)
    v = default_speed(part.units) if speed is None else float(speed)
    scale = UNIT_TO_M.get(part.units, 1e-3)
    need = v * physical_limits(t, 0.0, s, scale)["fall_time"]
    lim = physical_margin_limit(part, s)
    u = f" {part.units}" if getattr(part, "units", None) else ""
    rows, warns = [], []
    depths = rejection_depths(d.placements, d.verdicts, d.trap, samples=24)
    for vd, ln, (dep, tow) in zip(d.verdicts, unsafe_lengths(d.verdicts), depths, strict=True):
        rows.append({"rejection_depth": dep, "tips_towards_railing": tow, "unsafe_length": ln})
        if vd.fed:
            continue
        a = f"{math.degrees(vd.orientation):.2f}°"
        if tow and dep <= hold:
            warns.append(f"{a} tips towards the railing with its centre of mass only {dep:.3g}{u} "
                         f"beyond the support: the railing holds it up to {hold:.3g}{u} "
                         "(thickness x (friction + tan(tilt)/2)); it may be fed")
        elif ln < need:
            warns.append(f"{a} is unsafe over only {ln:.3g}{u} of track, less than it travels "
                         f"in its fall time ({need:.3g}{u} at {v:.3g}{u}/s): it may cross")
    phys = getattr(d, "physical", None) or {}
    if phys and d.verified:
        if not phys["satisfied"]:
            warns.append(f"the feasible interval is too short for the track: margins "
                         f"{phys['fed_margin']:.3g}{u} on the fed side (needs "
                         f"{phys['fed_need']:.3g}{u}) and {phys['reject_margin']:.3g}{u} on the "
                         f"reject side (needs {phys['reject_need']:.3g}{u})")
    elif math.isfinite(d.margin) and d.margin < lim and d.verified:
        warns.append(f"margin {d.margin:.3g}{u} is below {lim:.3g}{u}, the margin a vibrating "
                     "track tilted towards its railing needs")
    return rows, warns

def trap_margin_needs(part: Part, kind: str, settings: TrackSettings | None = None,
                      speed: float | None = None) -> dict[str, float]:
    """The margins a one-parameter trap (balcony, reverse balcony, gap) needs
    on the track, on each side of its feasible interval (part units).

    ``fed``
        Between the parameter and the fed orientation's critical value:
        :func:`physical_margin_limit` (the static margin of the tilt and the
        railing, and the dynamic margin of a hopping part).
    ``reject``
        Between the parameter and the critical value of the nearest rejected
        orientation: the static margin ``delta``, plus, for a reverse
        balcony (the rejected part tips towards the railing),
        :func:`railing_hold_depth`, and, for a gap (unsafe over ``gamma``
        minus the critical length of track), the length the part travels in
        its fall time at ``speed`` (part units/s; default the track speed of
        :func:`partfeeder.throughput.default_speed`).

    Measured in docs/traps.md ("Design rules on the track").

    Examples
    --------
    >>> r = Part.from_vertices([[0, 0], [40, 0], [40, 20], [0, 20]])
    >>> n = trap_margin_needs(r, "reverse-balcony")
    >>> round(n["fed"], 3), round(n["reject"], 3), round(n["thickness"], 3)
    (1.2, 2.924, 6.0)
    """
    from partfeeder.throughput import default_speed

    s = settings or TrackSettings()
    pl, _ = stable_placements(part)
    t = float(s.thickness) if s.thickness is not None else \
        THICKNESS_FACTOR * min(p.height for p in pl)
    units = getattr(part, "units", "mm") or "mm"
    scale = UNIT_TO_M.get(units, 1e-3)
    lim = physical_limits(t, max(float(p.com[1]) for p in pl), s, scale)
    delta = lim["static_margin"]
    v = default_speed(units) if speed is None else float(speed)
    crossing = v * lim["fall_time"]
    reject = delta
    if kind == "reverse-balcony":
        reject += railing_hold_depth(t, s)
    elif kind == "gap":
        reject += crossing
    return {"fed": max(delta, DYNAMIC_MARGIN_FACTOR * t), "reject": float(reject),
            "thickness": t, "static_margin": delta, "crossing_length": float(crossing),
            "railing_hold_depth": railing_hold_depth(t, s)}


def jam_check(part: Part, trap: Trap, orientations: list[float], trials: int = 10,
              seed: int = 0, settings: TrackSettings | None = None) -> dict[str, Any]:
    """The jam rule's measurement: ``trials`` runs per stable orientation on
    the track (as in the validation: front 0.05-0.5 diameters before the
    cut-out after a one-diameter run-up, 0-5 % of the width off the railing,
    random drive phase) and how many of them jam at the trap (outcome
    ``"jammed"`` of :func:`run_trial`).

    Returns ``{"trials", "per_orientation": [{"orientation", "jammed",
    "rate"}], "jammed", "runs", "max_rate", "jams"}``; ``jams`` is whether
    some orientation jams in more than :data:`MAX_JAM_RATE` of its runs.
    Costs about ``0.05 s`` of CPU per run.

    Raises
    ------
    InvalidInput
        ``trials < 1`` or bad settings.
    """
    import mujoco

    if trials < 1:
        raise InvalidInput(f"the jam check needs at least 1 run per orientation, not {trials}")
    scene = track_scene(part, trap, settings)
    model = mujoco.MjModel.from_xml_string(scene.xml)
    rng = np.random.default_rng(seed)
    D, W = scene.diameter, scene.track_width
    rows = []
    for o in orientations:
        n = 0
        for _ in range(trials):
            tr = run_trial(scene, float(o), model=model,
                           x_gap=float(rng.uniform(0.05, 0.5)) * D, settle=1.0 * D,
                           y_offset=float(rng.uniform(0.0, 0.05)) * W,
                           phase=float(rng.uniform(0, TWO_PI)))
            n += int(tr.outcome == "jammed")
        rows.append({"orientation": float(o), "jammed": n, "rate": n / trials})
    jam = sum(r["jammed"] for r in rows)
    mx = max((r["rate"] for r in rows), default=0.0)
    return {"trials": trials, "per_orientation": rows, "jammed": jam,
            "runs": trials * len(rows), "max_rate": mx, "jams": bool(mx > MAX_JAM_RATE)}
