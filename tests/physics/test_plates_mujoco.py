"""MuJoCo plates scene: the scene matches the design's frames, a
part slides down and along a fence exactly when Coulomb friction allows it
(``mu < tan(s) sin|theta|``, checked on both sides of the threshold), and
drops are reproducible with a fixed seed."""

from __future__ import annotations

import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from partfeeder.errors import InvalidDesign, InvalidInput  # noqa: E402
from partfeeder.feeders.plates import plate_frame  # noqa: E402
from partfeeder.physics.plates import (  # noqa: E402
    _random_rotation,
    critical_friction,
    drop_once,
    plate_scene_xml,
    run_drops,
)

BOX_V = [[0, 0, 0], [40, 0, 0], [40, 20, 0], [0, 20, 0],
         [0, 0, 10], [40, 0, 10], [40, 20, 10], [0, 20, 10]]
BOX_F = [[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
         [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]]


def _design(slope_deg: float = 30.0, fence_deg: float = -40.0) -> dict:
    s = math.radians(slope_deg)
    F = plate_frame(s, 0.0)
    return {
        "schema": "partfeeder/plate-design@1",
        "part": {"name": "box", "units": "mm", "vertices": BOX_V, "faces": BOX_F,
                 "center_of_mass": [20.0, 10.0, 5.0]},
        "final_orientation_world": [1.0, 0.0, 0.0, 0.0],
        "oriented_up_to": "part symmetry",
        "plates": [{"slope": s, "heading": 0.0, "frame_matrix": F.tolist(),
                    "origin": [0.0, 0.0, 0.0], "width": 200.0, "length": 500.0,
                    "tip_radius": 40.0,
                    "fences": [{"side": "left", "angle": math.radians(fence_deg),
                                "position": 420.0, "length": 180.0, "tip_radius": 20.0}]}],
    }


def test_scene_geometry_follows_the_design_frame() -> None:
    d = _design()
    sc = plate_scene_xml(d)
    m = mujoco.MjModel.from_xml_string(sc.xml)
    da = mujoco.MjData(m)
    mujoco.mj_forward(m, da)
    # the plate's top face is the plane through the origin with normal z_P
    g = m.geom("plate0").id
    F = np.asarray(d["plates"][0]["frame_matrix"])
    centre = da.geom_xpos[g]
    half = m.geom_size[g]
    top = centre + da.geom_xmat[g].reshape(3, 3)[:, 2] * half[2]
    assert abs(float(F[:, 2] @ top)) < 1e-9
    assert np.allclose(F.T @ (centre - 0.0), [0.1, 0.25, -half[2]], atol=1e-9)
    # the part's mesh sits in the part frame and weighs density * volume
    assert m.body_mass[m.body("part").id] == pytest.approx(2700 * 40e-3 * 20e-3 * 10e-3, rel=1e-6)
    assert sc.scale == 1e-3
    assert sc.diameter == pytest.approx(math.sqrt(40**2 + 20**2 + 10**2) * 1e-3)


@pytest.mark.parametrize("factor, slides", [(0.7, True), (1.4, False)])
def test_fence_friction_threshold(factor: float, slides: bool) -> None:
    """Below the critical plate friction the part slides along the fence to the
    plate's edge; above it, it stays on the fence."""
    d = _design(30.0, -40.0)
    mu_c, plate, fence = critical_friction(d)
    assert (plate, fence) == (0, 0)
    assert mu_c == pytest.approx(math.tan(math.radians(30)) * math.sin(math.radians(40)))
    sc = plate_scene_xml(d, mu_plate=factor * mu_c)
    # flat on its largest face, long side across the plate; the damping is
    # fixed per part (terminal speed on a 60° plate), so at 70% of the critical
    # friction the part creeps along the fence: a higher terminal speed
    dr = drop_once(sc, np.asarray(d["plates"][0]["frame_matrix"]), terminal_speed=1.0,
                   max_time=6.0)
    assert dr.reached_end is slides, dr.cause
    if not slides:
        assert dr.cause == "stuck on plate 1"


def test_drops_are_reproducible_and_summarised() -> None:
    d = _design()
    a = run_drops(d, 2, seed=3, max_time=6.0)
    b = run_drops(d, 2, seed=3, max_time=6.0)
    assert a.finals == b.finals and a.trials == 2
    assert a.engine.startswith("mujoco 4.0.1")
    rd = a.to_dict()
    assert rd["kind"] == "physics" and len(rd["run_success"]) == 2
    assert all(e is None or 0 <= e <= math.pi for e in rd["errors"])


def test_random_rotations_are_rotations() -> None:
    rng = np.random.default_rng(0)
    for _ in range(5):
        R = _random_rotation(rng)
        assert np.allclose(R @ R.T, np.eye(3)) and np.linalg.det(R) == pytest.approx(1.0)


def test_bad_designs_and_options() -> None:
    d = _design()
    bad = dict(d)
    del bad["plates"]
    with pytest.raises(InvalidDesign, match="missing or has a bad field"):
        plate_scene_xml(bad)
    bad = dict(d, part=dict(d["part"], units="furlong"))
    with pytest.raises(InvalidDesign, match="unknown length units"):
        plate_scene_xml(bad)
    with pytest.raises(InvalidInput, match="at least 1"):
        run_drops(d, 0)
    with pytest.raises(InvalidInput, match="terminal speed"):
        drop_once(plate_scene_xml(d), np.eye(3), terminal_speed=0.0)


def test_body_frame_is_the_centre_of_mass_and_a_sliding_part_keeps_its_pose() -> None:
    """The free joint's damping acts at the body frame; with the frame at a
    mesh vertex (the first version) it tipped a sliding part over.  A box
    resting flat on a 30° plate with friction 0.1 slides without turning."""
    d = _design()
    d["plates"][0]["fences"] = []
    sc = plate_scene_xml(d, mu_plate=0.1)
    m = mujoco.MjModel.from_xml_string(sc.xml)
    da = mujoco.MjData(m)
    mujoco.mj_forward(m, da)
    b = m.body("part").id
    assert np.allclose(da.xipos[b], da.xpos[b], atol=1e-9)
    F = np.asarray(d["plates"][0]["frame_matrix"])
    # place the box on its largest face at mid-plate and let it slide
    from partfeeder.physics.plates import _damping, _quat

    c = _damping(m, sc, 0.3)
    m.dof_damping[:] = c * np.r_[np.ones(3), np.full(3, 0.25 * sc.diameter ** 2)]
    da.qpos[:3] = F @ np.array([0.1, 0.3, 0.005 + 1e-5])
    da.qpos[3:7] = _quat(F)
    start = da.qpos[:3].copy()
    for _ in range(400):
        mujoco.mj_step(m, da)
    R = da.xmat[b].reshape(3, 3)
    moved = float(np.linalg.norm(da.qpos[:3] - start))
    turned = math.degrees(math.acos(min(1.0, 0.5 * (float(np.trace(R @ F.T)) - 1.0))))
    assert moved > 0.02, "the box slides down the plate"
    assert turned < 1.0, f"the sliding box turned by {turned:.1f}°"


@pytest.mark.slow
def test_wedge_design_drops_reach_the_last_plate() -> None:
    """The round-2 layout: parts land in each plate's landing zone and slide
    along every fence (with --friction 0.1, plate friction 0.1): no drop
    misses a plate or sticks."""
    from partfeeder.feeders.plates import PlateLimits, design_plates, plate_design_json
    from partfeeder.io.mesh import example_polyhedron

    des = design_plates(example_polyhedron("wedge"), PlateLimits(friction=0.1))
    data = plate_design_json(des, True, 0)
    r = run_drops(data, 2, seed=1, mu_plate=0.1)
    assert r.extra["failures"].get("wrong orientation", 0) == r.trials - r.successes
    assert all(e is not None for e in r.finals), r.extra["failures"]


def test_measured_designs_resimulate_in_mujoco() -> None:
    """``partfeeder simulate`` of a measured design drops it in MuJoCo (the
    model it was designed in), not in spec 5.4's idealised model; the
    report's rate is the drops' and matches a direct run."""
    from partfeeder.feeders.plates import resimulate
    from partfeeder.physics.plates import physics_check

    d = {**_design(), "method": "measured-handover",
         "physics": {"drops": 3, "mu_plate": 0.1, "terminal_speed": 0.3}}
    rep = resimulate(d, n_random=1000, seed=2)
    assert rep["initial_orientations"] == 3  # the design's own count, not 1000
    assert "MuJoCo" in rep["model"]
    direct = physics_check(d, 3, 2, mu_plate=0.1)
    assert rep["successes"] == direct["successes"]
    assert rep["verified"] == (direct["rate"] >= 0.9)
    with pytest.raises(InvalidDesign):
        resimulate({**d, "plates": [{"slope": 0.5}]}, n_random=3)


def test_a_run_continues_from_its_checkpoint() -> None:
    """A population design runs each plate from the states its drops reach
    at the end of the plate before: restarting MuJoCo from a run's
    checkpoint (rotation, position, velocity and spin in the plate frame)
    ends where the run ended, and the checkpoint survives its list form."""
    from partfeeder.physics.plates import (
        CHECKPOINT_Y,
        Checkpoint,
        plate_exits,
        pose_error,
        segment_exits,
    )

    d = _design(40.0, -45.0)
    d["plates"][0]["landing_point"] = [100.0, 470.0]
    rng = np.random.default_rng(3)
    starts = [_random_rotation(rng) for _ in range(3)]
    cks: list = []
    ends = plate_exits(d, starts, mu_plate=0.1, resting=False, checkpoints=cks)
    assert len(cks) == 3 and all(e is not None for e in ends)
    F = np.asarray(d["plates"][0]["frame_matrix"])
    hull = np.asarray(d["part"]["vertices"], dtype=np.float64) - [20.0, 10.0, 5.0]
    D = float(np.sqrt(40.0 ** 2 + 20.0 ** 2 + 10.0 ** 2))
    for ck, R in zip(cks, ends, strict=True):
        assert ck is not None
        # taken near the lower edge, on the plate, the part sliding downhill
        assert 0.5 * D < ck.position[1] <= CHECKPOINT_Y * D and 0 < ck.position[0] < 200.0
        assert ck.velocity[1] < 0
        assert np.allclose(ck.rotation @ ck.rotation.T, np.eye(3), atol=1e-9)
        back = Checkpoint.from_list(ck.to_list())
        assert np.allclose(back.to_list(), ck.to_list())
        Rw, p, v, w = back.start(F, np.zeros(3))
        assert np.allclose(Rw, F @ ck.rotation) and np.allclose(v, F @ ck.velocity)
        (R2,) = segment_exits(d, [(Rw, p, v, w)], mu_plate=0.1)
        assert R2 is not None
        assert pose_error(R2, R, hull) < math.radians(1.0)
