"""MuJoCo vibratory track: convex decomposition of parts and tracks with
cut-outs, the extruded part's mass properties, conveying by vibration alone,
and a balcony that feeds one orientation of a rectangle and drops the other,
as the exact analysis predicts; the physical margin limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from tests.parts import random_star

mujoco = pytest.importorskip("mujoco")

from partfeeder.errors import InvalidInput  # noqa: E402
from partfeeder.geometry import Part  # noqa: E402
from partfeeder.physics.track import (  # noqa: E402
    Drive,
    TrackSettings,
    _polygon_moments,
    convex_pieces,
    physical_limits,
    physical_margin_limit,
    railing_hold_depth,
    run_trial,
    static_margin_limit,
    track_scene,
)
from partfeeder.traps import design_trap  # noqa: E402
from partfeeder.traps.model import Trap  # noqa: E402

RECT = Part.from_vertices([[0, 0], [40, 0], [40, 20], [0, 20]], name="rect")


def _is_convex(v: np.ndarray) -> bool:
    g = shapely.Polygon(v)
    return abs(g.convex_hull.area - g.area) <= 1e-9 * g.area


@given(st.integers(0, 10_000), st.integers(5, 12))
def test_convex_pieces_tile_random_polygons(seed: int, n: int) -> None:
    part = random_star(np.random.default_rng(seed), n)
    g = shapely.Polygon(np.asarray(part.vertices))
    pieces = convex_pieces(g)
    assert all(_is_convex(p) for p in pieces)
    u = shapely.union_all([shapely.Polygon(p) for p in pieces])
    assert abs(sum(shapely.Polygon(p).area for p in pieces) - g.area) <= 1e-9 * g.area
    assert u.symmetric_difference(g).area <= 1e-9 * g.area


def test_track_pieces_leave_the_cut_out_open() -> None:
    d = design_trap(RECT, "canyon")
    sc = track_scene(RECT, d.trap)
    strip = shapely.box(sc.x_start, 0, sc.x_end, sc.track_width)
    track = strip.difference(d.trap.shapely())
    pieces = convex_pieces(track)
    u = shapely.union_all([shapely.Polygon(p) for p in pieces])
    assert u.symmetric_difference(track).area <= 1e-9 * strip.area
    assert u.intersection(d.trap.shapely()).area <= 1e-9 * strip.area
    # a canyon leaves track on both sides: boxes only, at least two
    assert sc.n_track_geoms >= 2 and 'type="mesh" mesh="t' not in sc.xml


def test_polygon_moments_of_a_rectangle() -> None:
    v = np.array([[-2.0, -1.0], [2.0, -1.0], [2.0, 1.0], [-2.0, 1.0]])
    A, c, (ixx, iyy, ixy) = _polygon_moments(v)
    assert A == pytest.approx(8.0) and np.allclose(c, 0)
    assert ixx == pytest.approx(4 ** 3 * 2 / 12) and iyy == pytest.approx(2 ** 3 * 4 / 12)
    assert ixy == pytest.approx(0.0, abs=1e-12)


def test_model_mass_and_inertia_match_the_extruded_outline() -> None:
    sc = track_scene(RECT, design_trap(RECT, "balcony").trap, TrackSettings(thickness=5.0))
    m = mujoco.MjModel.from_xml_string(sc.xml)
    b = m.body("part").id
    a, bb, t = 0.040, 0.020, 0.005
    mass = 2700.0 * a * bb * t
    assert m.body_mass[b] == pytest.approx(mass, rel=1e-6)
    want = sorted([mass * (bb ** 2 + t ** 2) / 12, mass * (a ** 2 + t ** 2) / 12,
                   mass * (a ** 2 + bb ** 2) / 12])
    assert sorted(m.body_inertia[b]) == pytest.approx(want, rel=1e-6)


def test_bad_settings_are_refused() -> None:
    trap = design_trap(RECT, "balcony").trap
    with pytest.raises(InvalidInput):
        track_scene(RECT, trap, TrackSettings(friction=0.0))
    with pytest.raises(InvalidInput):
        track_scene(RECT, trap, TrackSettings(drive=Drive(angle=math.radians(95))))
    with pytest.raises(InvalidInput):
        track_scene(RECT, trap, units="furlong")


def test_vibration_conveys_the_part_along_the_railing() -> None:
    """No force pushes the part: the sinusoidal drive alone moves it in +x,
    at a bowl feeder's speed, against the railing, in its orientation."""
    W = 30.0
    far = Trap.from_polygons([[[400, 0], [401, 0], [401, W], [400, W]]], track_width=W)
    sc = track_scene(RECT, far)
    tr = run_trial(sc, math.pi / 2, settle=1.5 * sc.diameter, y_offset=1.0, max_time=8.0)
    assert 20.0 < tr.speed < 150.0  # mm/s
    assert abs(math.remainder(tr.entry_orientation - math.pi / 2, 2 * math.pi)) < 0.05
    assert tr.entry_offset < 0.5  # slid back to the railing
    # with the drive angle halved the throw number drops and so does the speed
    slow = track_scene(RECT, far, TrackSettings(drive=Drive(angle=math.radians(10))))
    tr2 = run_trial(slow, math.pi / 2, settle=1.5 * sc.diameter, max_time=8.0)
    assert tr2.speed < tr.speed


def test_balcony_feeds_one_orientation_and_drops_the_other() -> None:
    d = design_trap(RECT, "balcony")
    sc = track_scene(RECT, d.trap)
    m = mujoco.MjModel.from_xml_string(sc.xml)
    for v in d.verdicts:
        for phase in (0.0, 2.0):
            tr = run_trial(sc, v.orientation, x_gap=2.0, settle=10.0, phase=phase, model=m)
            assert (tr.outcome == "fed") == v.fed, (v.orientation, tr)
            if not v.fed:
                assert tr.where == "trap"


def test_physical_limits() -> None:
    s = TrackSettings()
    lim = physical_limits(10.0, 20.0, s)
    assert lim["static_margin"] == pytest.approx(math.tan(s.tilt) * (5.0 + 0.2 * 20.0))
    assert lim["fall_time"] == pytest.approx(math.sqrt(2 * 0.01 / 9.81))
    # flat track, frictionless railing: nothing is lost
    flat = TrackSettings(tilt=0.0, railing_friction=0.0)
    assert physical_limits(10.0, 20.0, flat)["static_margin"] == 0.0
    assert railing_hold_depth(10.0, flat) == pytest.approx(10.0 * flat.friction)
    assert physical_margin_limit(RECT) >= static_margin_limit(RECT) > 0


def test_a_part_wedged_in_a_gap_is_reported_jammed() -> None:
    """The bracket's gap (midpoint design): in orientation 270° the part tips
    forward into the gap and wedges against its far edge -- outcome
    ``jammed``, neither fed nor fallen -- while the fed orientation passes;
    :func:`jam_check` counts the jams and applies the rule."""
    from partfeeder.io.parts import example_part
    from partfeeder.physics.track import MAX_JAM_RATE, jam_check

    part = example_part()
    d = design_trap(part, "gap", physical=False)
    by_deg = {round(math.degrees(v.orientation)): v for v in d.verdicts}
    assert not by_deg[270].fed and by_deg[232].fed
    r = jam_check(part, d.trap, [by_deg[270].orientation, by_deg[232].orientation], trials=4)
    jam, fed = r["per_orientation"]
    assert jam["jammed"] >= 2 and fed["jammed"] == 0
    assert r["jams"] and r["max_rate"] > MAX_JAM_RATE and r["runs"] == 8
    scene = track_scene(part, d.trap)
    tr = run_trial(scene, by_deg[270].orientation, x_gap=0.2 * scene.diameter,
                   settle=scene.diameter, jam_time=0.5)
    assert tr.outcome in ("jammed", "fell")  # a shorter jam time still reports it
    with pytest.raises(InvalidInput):
        jam_check(part, d.trap, [0.0], trials=0)
