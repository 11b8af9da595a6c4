"""The small-system paths on Python scalars against the array paths they
replace, bit for bit: the output-sensitive plan (``planning.small``), the
push function and edge classes, ``nearest_on_circle``, the symmetry
deviation, ``PushSimulator.one`` and the fence verification.  Every one is a
speed-up that must not change a plan, a margin or a verdict."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import partfeeder.mechanics.push as mpush
import partfeeder.planning.output_sensitive as os_
import partfeeder.planning.system as psys
import partfeeder.simulation.fences as sfences
from partfeeder.errors import NoDesignExists
from partfeeder.feeders.fences import FenceModel, fence_system
from partfeeder.feeders.fences.design import design_fences, verify_design
from partfeeder.feeders.jaw import jaw_system
from partfeeder.geometry.part import Part
from partfeeder.geometry.random import near_regular_part, random_convex_part, random_simple_part
from partfeeder.mechanics.steps import StepFunction
from partfeeder.simulation.push import PushSimulator, initial_orientations

MODELS = (
    FenceModel(),
    FenceModel(friction=0.2, min_angle=math.radians(20)),
    FenceModel(min_angle=math.radians(10), max_angle=math.radians(80)),
    FenceModel(angles=(-math.radians(40), math.radians(25), math.radians(60))),
    FenceModel(exit_angle=(0.004, -0.004)),
)


def _part(seed: int, n: int, kind: int) -> Part:
    if kind == 0:
        return random_convex_part(n, seed)
    if kind == 1:
        return near_regular_part(n, seed)
    return random_simple_part(max(n, 5), seed)


def _fresh(part: Part) -> Part:
    """A new part object with the same geometry (nothing remembered of it)."""
    return Part.from_vertices(part.vertices, name=part.name)


def _plan_fields(plan):  # type: ignore[no-untyped-def]
    return [(s.mode, s.reorientation, s.interval, s.margin, s.possible) for s in plan.steps]


def _outcome(fn):  # type: ignore[no-untyped-def]
    try:
        return fn()
    except (NoDesignExists, ValueError, RuntimeError) as exc:
        return [type(exc).__name__, str(exc)]


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(3, 30), kind=st.integers(0, 2))
def test_small_plan_is_the_array_plan(seed: int, n: int, kind: int) -> None:
    """Reorientation for reorientation, interval for interval, margin for
    margin, possible set for possible set (or the same refusal), on fence
    systems under every kind of model and on the jaw."""
    part = _part(seed, n, kind)
    systems = [jaw_system(part)]
    for model in MODELS:
        try:
            systems.append(fence_system(part, model))
        except NoDesignExists:
            pass
    for system in systems:
        old = os_.SCALAR_MAX_STATES
        try:
            os_.SCALAR_MAX_STATES = 0
            want = _outcome(lambda s=system: _plan_fields(os_.output_sensitive_plan(s)))
            os_.SCALAR_MAX_STATES = 10**6
            got = _outcome(lambda s=system: _plan_fields(os_.output_sensitive_plan(s)))
        finally:
            os_.SCALAR_MAX_STATES = old
        assert got == want


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(3, 70), kind=st.integers(0, 2),
       offset=st.sampled_from([0.0, -0.0, 0.2, -0.35, 1e-9]))
def test_push_function_and_edge_classes_on_floats_are_the_array_ones(
        seed: int, n: int, kind: int, offset: float) -> None:
    part = _part(seed, n, kind)
    old = mpush.SCALAR_MAX_VERTICES
    try:
        mpush.SCALAR_MAX_VERTICES = 0  # the array path (edge_feet, from_steps)
        a = _fresh(part)
        cls_a = mpush.edge_classes(a, offset=offset)
        f_a = _outcome(lambda: mpush.push_function(a, offset=offset))
        mpush.SCALAR_MAX_VERTICES = 10**6
        b = _fresh(part)
        cls_b = mpush.edge_classes(b, offset=offset)
        f_b = _outcome(lambda: mpush.push_function(b, offset=offset))
    finally:
        mpush.SCALAR_MAX_VERTICES = old
    assert cls_a.tolist() == cls_b.tolist() == mpush.edge_feet(b, offset)[1].tolist()
    if isinstance(f_a, list) or isinstance(f_b, list):
        assert f_a == f_b
        return
    for name in ("stable", "lower", "upper"):
        assert getattr(f_a, name).tobytes() == getattr(f_b, name).tobytes()
    ref = StepFunction.from_steps(f_b.stable, f_b.lower, merge=False)
    assert ref.lower.tobytes() == f_b.lower.tobytes()


def test_frictionless_sides_share_one_function_to_the_bit() -> None:
    """Without friction the right fence's offset is -0.0: the same function
    as the left one's, which fence_functions therefore computes once."""
    for seed in range(20):
        part = random_convex_part(5 + seed, seed)
        left = mpush.push_function(_fresh(part), offset=0.0)
        right = mpush.push_function(_fresh(part), offset=-0.0)
        for name in ("stable", "lower", "upper"):
            assert getattr(left, name).tobytes() == getattr(right, name).tobytes()


@settings(max_examples=40, deadline=None)
@given(values=st.lists(st.floats(-20, 20), min_size=1, max_size=40),
       positions=st.lists(st.floats(0, 6.28), min_size=1, max_size=40))
def test_nearest_on_circle_on_floats_is_the_array_one(values: list[float],
                                                      positions: list[float]) -> None:
    C = 2 * math.pi
    got = psys.nearest_on_circle(values, positions, C)
    old = psys._SCALAR_NEAREST
    try:
        psys._SCALAR_NEAREST = 0
        want = psys.nearest_on_circle(values, positions, C)
    finally:
        psys._SCALAR_NEAREST = old
    assert got.tolist() == want.tolist()


def _deviation_array(f: StepFunction, q: int) -> float:
    N, C = f.n_stable, f.circumference
    if q < 1 or N % q:
        return math.inf
    m, d, dev = N // q, C / q, 0.0
    for arr in (f.stable, f.lower):
        a = np.asarray(arr)
        shifted = np.roll(a, -m)
        shifted[N - m:] += C
        dev = max(dev, float(np.max(np.abs(shifted - a - d))))
    return dev


@pytest.mark.parametrize("seed", range(6))
def test_symmetry_deviation_on_floats_is_the_array_one(seed: int) -> None:
    for f in (mpush.push_function(near_regular_part(6 + 3 * seed, seed)),
              mpush.push_function(random_convex_part(8 + seed, seed))):
        for q in range(1, f.n_stable + 1):
            assert f.symmetry_deviation(q) == _deviation_array(f, q)


def _probes(part: Part, rng: np.random.Generator) -> list[float]:
    th = mpush.edge_contact_directions(part)
    b = mpush.push_function(part).unstable
    beta = mpush.vertex_max_directions(part)
    return np.concatenate([rng.uniform(-7, 13, 60), th, th + 1e-9, th - 1e-9, th + 2e-9,
                           th + 1e-6, th - 1e-6, th + 2 * math.pi, b, b + 1e-6, b - 1e-6,
                           beta, np.nextafter(beta, 10), np.nextafter(beta, -10)]).tolist()


@pytest.mark.parametrize(("offset", "angle"), [(0.0, None), (0.3, None), (-0.25, None),
                                               (0.0, 0.0), (0.1, 1e-4)])
def test_push_simulator_one_is_its_array_call(offset: float, angle: float | None) -> None:
    """``PushSimulator.one`` against the array call, at random directions and
    on and beside every edge normal, basin boundary and vertex direction
    (where flush and turn are decided), also with no and with a wide flush
    tolerance."""
    from dataclasses import replace

    from partfeeder.tolerance import DEFAULT_TOLERANCE

    tol = DEFAULT_TOLERANCE if angle is None else replace(DEFAULT_TOLERANCE, angle=angle)
    rng = np.random.default_rng(7)
    for seed in range(25):
        part = _part(seed, 3 + seed % 23, seed % 3)
        sim = PushSimulator(part, tol, offset=offset)
        probes = _probes(part, rng)
        if sim.all_settle:
            assert [sim.one(p) for p in probes] == sim(np.array(probes)).tolist()
            continue
        # a chain of roll-overs that never settles (an offset too large for
        # the part): both refuse the same starts
        for p in probes:
            assert _outcome(lambda p=p, sim=sim: sim.one(p)) == _outcome(
                lambda p=p, sim=sim: float(sim(np.array([p]))[0]))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(3, 30), kind=st.integers(0, 2),
       model=st.sampled_from(MODELS))
def test_fence_verification_on_floats_is_the_array_one(seed: int, n: int, kind: int,
                                                       model: FenceModel) -> None:
    """Start for start, the same final orientation and the same verdict."""
    part = _part(seed, n, kind)
    try:
        d = design_fences(part, model)
    except NoDesignExists:
        return
    got = verify_design(d)
    old = sfences._SCALAR_DISTINCT
    try:
        sfences._SCALAR_DISTINCT = 0  # every fence as one array call
        want = verify_design(d)
    finally:
        sfences._SCALAR_DISTINCT = old
    assert got.initial.tobytes() == want.initial.tobytes()
    assert got.final.tobytes() == want.final.tobytes()
    assert got.verified == want.verified == bool(np.all(got.ok))
    assert got.verified  # and the design verifies


def test_verdict_on_floats_is_the_array_one() -> None:
    """``PushSimulation.verified`` of a few hundred runs (Python floats)
    against ``all(ok)`` (arrays), on finals at and just beyond the tolerance."""
    from partfeeder.simulation.push import PushSimulation
    from partfeeder.tolerance import ORIENTATION

    rng = np.random.default_rng(3)
    for _ in range(300):
        period = float(rng.choice([2 * math.pi, math.pi, 2 * math.pi / 3]))
        expected = float(rng.uniform(0, period))
        k = int(rng.integers(1, 40))
        off = rng.choice([0.0, ORIENTATION, np.nextafter(ORIENTATION, 1), -ORIENTATION,
                          period, -period, 1e-3], size=k)
        sim = PushSimulation(np.zeros(k), expected + off, period, expected)
        assert sim.verified == bool(np.all(sim.ok))


def test_settling_chains_are_the_pointer_doubling_ones() -> None:
    from partfeeder.simulation.push import _settle_small

    rng = np.random.default_rng(5)
    for _ in range(3000):
        n = int(rng.integers(1, 12))
        side = rng.choice([-1, 0, 0, 1], size=n)
        idx = np.arange(n)
        nxt = np.where(side == 0, idx, np.where(side > 0, (idx + 1) % n, (idx - 1) % n))
        for _ in range(max(1, n.bit_length() + 1)):
            nxt = nxt[nxt]
        got = _settle_small(side.tolist())
        if bool(np.all(side[nxt] == 0)):
            assert got == nxt.tolist()
        else:
            assert got is None


def test_random_starts_are_drawn_as_before() -> None:
    u = [0.5, 2.0, 4.0]
    for seed in (0, 1, 12345):
        for k in (0, 5, 32):
            a = initial_orientations(u, k, seed)
            b = initial_orientations(u, k, seed)
            rng = np.random.default_rng(seed)
            assert a.tobytes() == b.tobytes()
            assert a[9:].tolist() == (rng.uniform(0, 2 * math.pi, k) % (2 * math.pi)).tolist()
