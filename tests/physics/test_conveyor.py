"""pymunk conveyor physics: support friction is Coulomb friction over the
footprint, runs are deterministic, the friction model's sign matches physics,
and the layout's tips align parts."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from tests.parts import bracket, random_convex, random_star, rectangle, regular_polygon

from partfeeder.errors import InvalidInput
from partfeeder.feeders.fences.layout import SETTLE_PUSH, layout_fences
from partfeeder.geometry import Part
from partfeeder.mechanics.push import edge_contact_directions, push_function
from partfeeder.physics.conveyor import (
    GRAVITY_MM,
    _Scene,
    run_trials,
    simulate_fences,
    simulate_layout,
    slide_along_fence,
)

PI = math.pi


def _wrapd(a: float) -> float:
    return abs((a + PI) % (2 * PI) - PI)


def _scene(part, mu_belt=0.5, v=100.0):
    return _Scene(part, [], None, mu_fence=0.0, mu_belt=mu_belt, belt_speed=v,
                  gravity=GRAVITY_MM, dt=0.004, n_support=64, fence_thickness=1.0)


def test_sliding_part_decelerates_at_mu_g():
    """Coulomb support friction: a part sliding on the belt decelerates at
    mu * g regardless of its speed (no viscous drag)."""
    part = rectangle(40, 20)
    mu = 0.4
    for v_rel in (300.0, 600.0):
        sc = _scene(part, mu_belt=mu)
        sc.place(0.0, 0.0, 0.3)
        sc.body.velocity = (v_rel, -sc.belt_speed)
        n = 10
        for _ in range(n):
            sc.step(contacts=False)
        dv = v_rel - sc.body.velocity.x
        assert dv / (n * sc.dt) == pytest.approx(mu * GRAVITY_MM, rel=0.01)
        assert abs(sc.body.angular_velocity) < 1e-9  # symmetric footprint: no spin


def test_sliding_part_turns_more_freely_than_a_resting_one():
    """Real friction resists rotation less while the part slides (the force at
    each point is bounded by mu * load); a pivot-plus-gear joint would not."""
    part = rectangle(40, 20)
    spins = []
    for v_rel in (0.0, 800.0):
        sc = _scene(part)
        sc.place(0.0, 0.0, 0.0)
        sc.body.velocity = (v_rel, -sc.belt_speed)
        sc.body.angular_velocity = 3.0
        for _ in range(10):
            sc.step(contacts=False)
        spins.append(sc.body.angular_velocity)
    assert spins[1] > spins[0] + 0.5


def test_resting_part_rides_with_the_belt():
    part = bracket()
    run = simulate_fences(part, [], [], initial_pose=(50.0, 100.0, 0.7), mu_fence=0.0,
                          mu_belt=0.5, belt_speed=120.0, end_y=-50.0)
    assert run.exited and run.touched == ()
    assert run.poses[:, 0] == pytest.approx(50.0)
    assert run.poses[:, 2] == pytest.approx(0.7)
    # y decreases at the belt speed
    assert run.poses[-1, 1] == pytest.approx(100.0 - 120.0 * run.times[-1], abs=1e-6)
    assert math.isnan(run.final_orientation)


def test_runs_are_deterministic():
    part = bracket()
    lay = layout_fences(part, [("left", -0.25 * PI), ("right", 0.2 * PI)])
    pose = (0.5 * lay.entry_width, lay.entry_y + 1.2 * part.scale, 1.1)
    a = simulate_layout(part, lay, mu_fence=0.2, mu_belt=0.5, initial_pose=pose)
    b = simulate_layout(part, lay, mu_fence=0.2, mu_belt=0.5, initial_pose=pose)
    assert np.array_equal(a.poses, b.poses) and a.touched == b.touched == (0, 1)
    r1 = run_trials(part, lay, 3, seed=4, expected=a.final_edge, mu_fence=0.2)
    r2 = run_trials(part, lay, 3, seed=4, expected=a.final_edge, mu_fence=0.2)
    r3 = run_trials(part, lay, 3, seed=5, expected=a.final_edge, mu_fence=0.2)
    assert np.array_equal(r1.initial_poses, r2.initial_poses)
    assert np.array_equal(r1.finals, r2.finals) and np.array_equal(r1.ok, r2.ok)
    assert not np.array_equal(r1.initial_poses, r3.initial_poses)


def test_trials_start_inside_the_entry_zone():
    part = bracket()
    for first in ("left", "right"):
        d = [("left", -0.3 * PI)] if first == "left" else [("right", 0.3 * PI)]
        lay = layout_fences(part, d)
        res = run_trials(part, lay, 4, seed=0, expected=0.0)
        for x, y, a in res.initial_poses:
            from partfeeder.render.fences import part_at_pose

            P = part_at_pose(part, (x, y, a))
            lo = 0.0 if first == "left" else lay.belt_width - lay.entry_width
            assert P[:, 0].min() >= lo - 1e-9
            assert P[:, 0].max() <= lo + lay.entry_width + 1e-9
            assert P[:, 1].min() >= lay.entry_y
        assert res.all_touched.all()


# ---------------------------------------------------------------- friction
# A handful of single-fence cases where the model's sign matters: the model
# (push_function offset +arctan(mu) on left fences, -arctan(mu) on right ones,
# spec 3.6 from Mason's rule, docs/friction.md) and the flipped sign predict
# different edges, both far from a step boundary.
FRICTION_CASES = [
    (rectangle(40, 20), "left", 0.3, 0.611),
    (rectangle(40, 20), "right", 0.3, 0.611),
    (bracket(), "left", 0.5, 2.88),
    (bracket(), "right", 0.5, 2.88),
    (regular_polygon(5, 20), "left", 0.5, 3.142),
    (regular_polygon(5, 20), "right", 0.5, 3.142),
]


@pytest.mark.parametrize("part, side, mu, phi0", FRICTION_CASES,
                         ids=[f"{c[0].name}-{c[1]}-{c[2]}" for c in FRICTION_CASES])
def test_friction_model_sign_matches_physics(part, side, mu, phi0):
    off = math.atan(mu) if side == "left" else -math.atan(mu)
    model = float(push_function(part, offset=off)(phi0))
    flipped = float(push_function(part, offset=-off)(phi0))
    frictionless = float(push_function(part)(phi0))
    assert _wrapd(model - flipped) > 0.1  # the case distinguishes the signs
    angle = -0.3 * PI if side == "left" else 0.3 * PI
    r = slide_along_fence(part, side, angle, phi0, mu_fence=mu, mu_belt=0.5)
    assert _wrapd(r.initial_contact - phi0) < 1e-6  # met the fence as intended
    assert _wrapd(r.final_edge - model) < 1e-9
    assert abs(r.misalignment) < 0.01  # the edge lies flush
    assert r.settle_push > 0
    del frictionless


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 100_000), convex=st.booleans(), left=st.booleans(),
       mu=st.sampled_from([0.0, 0.3, 0.5]), angle=st.floats(0.18, 0.35),
       phi0=st.floats(0.0, 2 * PI))
def test_random_parts_settle_where_the_model_says(seed, convex, left, mu, angle, phi0):
    """Random parts on one fence: away from step boundaries and on edges with
    environments of at least 0.2 rad, pymunk ends on the model's edge, flush,
    within the layout's settle push."""
    rng = np.random.default_rng(seed)
    p = random_convex(rng, 8) if convex else random_star(rng, 8)
    part = Part.from_vertices(np.asarray(p.vertices) * 25, name=p.name)
    side = "left" if left else "right"
    assume(angle * PI > math.atan(mu) + 0.15)  # clearly outside the sticking range
    f = push_function(part, offset=math.atan(mu) if left else -math.atan(mu))
    assume(min(_wrapd(u - phi0) for u in f.unstable) > 0.2)
    j = int(np.argmin([_wrapd(s - float(f(phi0))) for s in f.stable]))
    assume(min(f.left_environments[j], f.right_environments[j]) > 0.2)
    r = slide_along_fence(part, side, -angle * PI if left else angle * PI, phi0,
                          mu_fence=mu, mu_belt=0.5)
    assert _wrapd(r.final_edge - float(f(phi0))) < 1e-9
    assert abs(r.misalignment) < 0.01
    assert r.settle_push <= SETTLE_PUSH * part.scale


def test_fence_model_uses_the_physical_sign():
    """The fence engineer's model (feeders/fences/model.py) agrees."""
    model = pytest.importorskip("partfeeder.feeders.fences.model")
    assert model.side_offset("left", 0.5) == pytest.approx(math.atan(0.5))
    assert model.side_offset("right", 0.5) == pytest.approx(-math.atan(0.5))


def test_friction_makes_no_difference_without_friction():
    part = regular_polygon(5, 20)
    r = slide_along_fence(part, "left", -0.3 * PI, 3.142, mu_fence=0.0, mu_belt=0.5)
    assert _wrapd(r.final_edge - float(push_function(part)(3.142))) < 1e-9


# --------------------------------------------------------------------- tips
def _tip_runs(part, tip, scale, mu=0.0, mu_tip=None, angles=(0.4, 2.3, 4.0), speed=100.0):
    lay = layout_fences(part, [("left", -0.25 * PI)], tip=tip, tip_scale=scale)
    out = []
    for a in angles:
        run = simulate_layout(part, lay, mu_fence=mu, mu_belt=0.5, mu_tip=mu_tip,
                              initial_pose=(0.5 * lay.entry_width,
                                            lay.entry_y + 1.2 * part.scale, a),
                              belt_speed=speed)
        assert run.exited and run.touched == (0,)
        out.append(run)
    return out


def test_tractrix_tip_aligns_and_circular_tip_does_not():
    part = rectangle(40, 20)
    trac = _tip_runs(part, "tractrix", 2.0)
    circ = _tip_runs(part, "circular", 1.0)
    assert max(abs(r.misalignment) for r in trac) < 0.01
    assert min(abs(r.misalignment) for r in circ) > 0.05
    # the residual: the part is turned slightly ccw of the ideal on a left
    # fence (it lags behind the tip), in the part frame a negative residual
    assert all(r.misalignment < 0 for r in trac)


def test_frictional_tip_rolls_the_part_and_a_low_friction_tip_does_not():
    """docs/layout.md: with mu = 0.5 on the tip a pentagon rolls onto the next
    edge at the start of the tip; a low-friction tip (mu_tip = 0.05) keeps it."""
    part = regular_polygon(5, 20)
    lay = layout_fences(part, [("left", -0.9)])
    expect = float(push_function(part, offset=math.atan(0.5))(0.789))
    rolled = {0.5: 0, 0.05: 0}
    for x in (21.5, 22.25, 23.0):
        pose = (x, lay.entry_y + 1.2 * part.scale, PI / 2 - 0.9 - 0.789)
        for mu_tip in rolled:
            run = simulate_layout(part, lay, mu_fence=0.5, mu_belt=0.5, initial_pose=pose,
                                  belt_speed=50.0, mu_tip=mu_tip)
            rolled[mu_tip] += _wrapd(run.final_edge - expect) > 0.5
    assert rolled[0.5] >= 2 and rolled[0.05] == 0
    # the layout's tips are designed for a low-friction surface: the default
    assert lay.tip_friction == 0.05


def test_design_from_the_planner_succeeds_in_physics():
    """A frictionless design of the fence planner, laid out and run from
    random poses, leaves the part in the predicted orientation."""
    design_mod = pytest.importorskip("partfeeder.feeders.fences.design")
    part = rectangle(40, 20)
    design = design_mod.design_fences(part)
    lay = layout_fences(part, design.sides)
    res = run_trials(part, lay, 6, seed=2, expected=design.final_orientation,
                     period=design.period, mu_fence=0.0, mu_belt=0.5, mu_tip=0.05)
    assert res.all_touched.all()
    assert res.success_rate >= 5 / 6


def test_every_step_matches_the_exact_model():
    """Per fence, the edge the part leaves on equals the exact model's
    orientation after that fence (push functions with the side's friction
    offset, reorientations of docs/formats.md)."""
    part = bracket()
    mu = 0.3
    design = [("left", -0.3 * PI), ("right", 0.25 * PI), ("left", -0.2 * PI)]
    lay = layout_fences(part, design)
    fs = {s: push_function(part, offset=math.atan(mu) if s == "left" else -math.atan(mu))
          for s in ("left", "right")}
    th = np.asarray(edge_contact_directions(part))
    checked = 0
    for a in (1.2, 3.4, 5.4):  # first contact > 0.5 rad from a step boundary
        run = simulate_layout(part, lay, mu_fence=mu, mu_belt=0.5,
                              initial_pose=(0.5 * lay.entry_width,
                                            lay.entry_y + 1.2 * part.scale, a))
        assert run.touched == (0, 1, 2)
        phi = (PI / 2 + design[0][1] - a) % (2 * PI)
        o = float(fs["left"](phi))
        model = [o]
        for (ps, _), (s, ang) in zip(design[:-1], design[1:], strict=True):
            alpha = ang + (PI / 2 if ps == "left" else -PI / 2)
            o = float(fs[s](o + alpha))
            model.append(o)
        got = [float(th[np.argmin([_wrapd(t - e) for t in th])]) for e in run.exit_orientations]
        if min(_wrapd(u - phi) for u in fs["left"].unstable) > 0.1:
            assert got == pytest.approx(model, abs=1e-9)
            checked += 1
        assert _wrapd(run.final_edge - got[-1]) < 1e-9
    assert checked == 3


def test_bad_physics_input_is_refused():
    part = rectangle(40, 20)
    lay = layout_fences(part, [("left", -0.25 * PI)])
    with pytest.raises(InvalidInput, match="physics needs"):
        simulate_layout(part, lay, mu_fence=0.0, mu_belt=0.0, initial_pose=(20, 300, 0))
    with pytest.raises(InvalidInput, match="n >= 1"):
        run_trials(part, lay, 0, seed=0, expected=0.0)
    with pytest.raises(InvalidInput, match="side"):
        slide_along_fence(part, "up", -0.5, 0.0, mu_fence=0.1, mu_belt=0.5)
