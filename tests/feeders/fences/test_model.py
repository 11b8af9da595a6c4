"""The fence model: reorientation table, angle conversion, friction signs,
transitions, quotient circles (spec 3.1, 3.6, 3.7.1; docs/formats.md)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from tests.parts import bracket, hexagon, rectangle, regular_polygon, square, triangle

from partfeeder.errors import InvalidInput, NoDesignExists
from partfeeder.feeders.fences.model import (
    FenceModel,
    fence_angle,
    fence_functions,
    fence_system,
    reorientation,
    side_offset,
)
from partfeeder.feeders.jaw import jaw_system

HP = math.pi / 2


def test_reorientation_table_of_fig_3_2b() -> None:
    # every admissible angle of the next fence gives a reorientation in the spec's range
    table = {("left", "left"): (0, HP), ("left", "right"): (HP, math.pi),
             ("right", "left"): (-math.pi, -HP), ("right", "right"): (-HP, 0)}
    for (prev, nxt), (lo, hi) in table.items():
        angles = np.linspace(-HP, 0, 9)[1:-1] if nxt == "left" else np.linspace(0, HP, 9)[1:-1]
        for a in angles:
            r = reorientation(prev, float(a))
            assert lo < r < hi, (prev, nxt, a, r)


def test_transitions_equal_table_without_friction() -> None:
    tr = {(t.source, t.target): (t.lo, t.hi) for t in FenceModel().transitions()}
    assert tr[("left", "left")] == pytest.approx((0, HP))
    assert tr[("left", "right")] == pytest.approx((HP, math.pi))
    assert tr[("right", "left")] == pytest.approx((-math.pi, -HP))
    assert tr[("right", "right")] == pytest.approx((-HP, 0))


def test_transitions_with_friction_use_physical_angles() -> None:
    mu = 0.4
    phi = math.atan(mu)
    tr = {(t.source, t.target): (t.lo, t.hi) for t in FenceModel(friction=mu).transitions()}
    assert tr[("left", "left")] == pytest.approx((0, HP - phi))
    assert tr[("left", "right")] == pytest.approx((HP + phi, math.pi))
    assert tr[("right", "left")] == pytest.approx((-math.pi, -HP - phi))
    assert tr[("right", "right")] == pytest.approx((-HP + phi, 0))


@given(prev=st.sampled_from(["left", "right"]), a=st.floats(-1.5, 1.5),
       e=st.floats(-0.3, 0.3))
def test_angle_conversion_round_trip(prev: str, a: float, e: float) -> None:
    assert fence_angle(prev, reorientation(prev, a, e), e) == pytest.approx(a, abs=1e-12)


def test_exit_angle_shifts_the_last_contact_direction() -> None:
    # a tip that leaves the edge turned ccw by e: the next push is e less far away
    assert reorientation("left", -0.5, 0.1) == pytest.approx(reorientation("left", -0.5) - 0.1)
    assert reorientation("right", 0.5, -0.1) == pytest.approx(reorientation("right", 0.5) + 0.1)


@pytest.mark.parametrize("side", ["left", "right"])
@pytest.mark.parametrize("mu", [0.1, 0.5, 1.2])
def test_friction_offset_from_coulomb_force(side: str, mu: float) -> None:
    """Derive the contact force from vectors: the part slides along the fence
    in the direction of the belt's drag projected on the fence line; friction
    opposes it; the force direction is n + mu * (-t).  Its angle from the
    normal must be the offset the model uses."""
    theta = -0.9 if side == "left" else 0.9  # steeper than arctan(mu) for mu <= 1.2
    n = np.array([math.cos(HP + theta), math.sin(HP + theta)])
    drag = np.array([0.0, -1.0])
    t = drag - np.dot(drag, n) * n  # sliding direction along the fence
    t /= np.linalg.norm(t)
    force = n - mu * t
    rot = math.atan2(n[0] * force[1] - n[1] * force[0], float(np.dot(n, force)))
    assert rot == pytest.approx(side_offset(side, mu))
    # and the part does slide: the drag lies outside the friction cone about -n
    assert abs(theta) > math.atan(mu)


def test_friction_changes_the_stable_edges_per_side() -> None:
    # spec Fig. 3.6: with friction a left and a right fence can settle the part
    # on different edges; without friction both sides share one push function
    f0 = fence_functions(bracket(), 0.0)
    assert np.allclose(f0["left"].stable, f0["right"].stable)
    f = fence_functions(bracket(), 0.3)
    assert not np.array_equal(np.round(f["left"].stable, 9), np.round(f["right"].stable, 9))
    s = fence_system(bracket(), FenceModel(friction=0.3))
    assert s.m == len(np.unique(np.round(np.concatenate([f["left"].stable,
                                                         f["right"].stable]), 9)))
    # each side's first fence leaves only its own stable edges possible
    for side in ("left", "right"):
        pos = s.positions[s.initial_states(side)]
        assert np.allclose(np.sort(pos), np.sort(f[side].stable))


@pytest.mark.parametrize("part", [square(), hexagon(), regular_polygon(8), rectangle(),
                                  triangle()], ids=lambda p: f"{p.name}{len(p.hull)}")
def test_quotient_matches_the_jaw(part) -> None:  # type: ignore[no-untyped-def]
    # frictionless fences and the jaw share the quotient circle (period, states)
    s, j = fence_system(part), jaw_system(part)
    assert s.circumference == pytest.approx(j.circumference)
    assert np.allclose(s.positions, j.positions)
    assert s.symmetry == j.symmetry


def test_transition_wider_than_quotient_circle() -> None:
    # octagon: period pi/4 < pi/2; every residue of a reorientation is admissible
    s = fence_system(regular_polygon(8))
    assert s.circumference < HP
    assert all(t.width > s.circumference for t in s.transitions)


def test_model_validation() -> None:
    with pytest.raises(InvalidInput, match="friction"):
        FenceModel(friction=-1)
    with pytest.raises(InvalidInput, match="finite"):
        FenceModel(friction=math.nan)
    with pytest.raises(InvalidInput, match="modular"):
        FenceModel(angles=(0.0,))
    with pytest.raises(InvalidInput, match="exit_angle"):
        FenceModel(exit_angle=2.0)
    with pytest.raises(NoDesignExists, match="no fence angle is admissible"):
        FenceModel(friction=0.5, max_angle=0.3).magnitude_range()
    with pytest.raises(InvalidInput, match="side"):
        reorientation("middle", 0.1)


def test_modular_angles_split_by_sign() -> None:
    m = FenceModel(angles=(-math.pi / 4, math.pi / 4, math.pi / 6))
    assert m.modular_angles("left") == (-math.pi / 4,)
    assert m.modular_angles("right") == (math.pi / 6, math.pi / 4)
    # with friction an angle shallower than arctan(mu) is unusable
    assert FenceModel(friction=1.0, angles=(-0.5, 0.9)).modular_angles("left") == ()
    tr = {(t.source, t.target): t for t in m.transitions()}
    assert tr[("left", "right")].angles == pytest.approx((math.pi / 6 + HP, math.pi / 4 + HP))
    assert tr[("right", "left")].angles == pytest.approx((-math.pi / 4 - HP,))


def test_too_much_friction_leaves_no_stable_edge() -> None:
    with pytest.raises(NoDesignExists, match="no stable edge"):
        fence_system(bracket(), FenceModel(friction=3.0))


def test_remembered_fence_system_is_the_computed_one() -> None:
    """``fence_system`` remembers the last few systems by part, model object,
    tolerance and ``narrow``: a hit is the very system computed for that
    part and model (positions, responses, transitions and symmetry to the
    bit), an equal model object of another friction or a new part gets its
    own."""
    from partfeeder.feeders.fences import model as M
    from partfeeder.feeders.fences.tradeoff import practical_model
    from partfeeder.geometry.random import random_convex_part

    part = random_convex_part(20, 20261217)
    for mu in (0.0, 0.3):
        model = practical_model(mu)
        a = M.fence_system(part, model)
        assert M.fence_system(part, model) is a
        fresh = M._fence_system(part, model, M.DEFAULT_TOLERANCE, 0.0)
        assert a.positions.tobytes() == fresh.positions.tobytes()
        assert (a.symmetry, a.circumference, a.transitions, a.initial_sets) == (
            fresh.symmetry, fresh.circumference, fresh.transitions, fresh.initial_sets)
        for side in ("left", "right"):
            ra, rf = a.responses[side], fresh.responses[side]
            assert ra.positions.tobytes() == rf.positions.tobytes()
            assert ra.state_of_step.tobytes() == rf.state_of_step.tobytes()
            assert ra.function.stable.tobytes() == rf.function.stable.tobytes()
            assert ra.function.lower.tobytes() == rf.function.lower.tobytes()
    m0 = practical_model(0.0)
    s0 = M.fence_system(part, m0)
    other = random_convex_part(20, 20261218)
    assert M.fence_system(other, m0) is not s0
    assert M.fence_system(other, m0).positions.tobytes() != s0.positions.tobytes()
    # another model object (even an equal one) is computed afresh
    assert M.fence_system(part, practical_model(0.0)) is not s0
    assert M.fence_system(part, m0) is s0
