"""The output-sensitive planner (spec 3.3): sparse-table range minima against
brute force, and agreement of graph, output-sensitive and interval BFS on
random parts up to 200 hull vertices."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from tests.parts import bracket
from tests.planning.opaque import Opaque

from partfeeder.feeders.fences import FenceModel, fence_system
from partfeeder.feeders.jaw import jaw_system
from partfeeder.geometry.random import near_regular_part, random_convex_part, random_simple_part
from partfeeder.planning import shortest_plan
from partfeeder.planning.graph import graph_plan
from partfeeder.planning.output_sensitive import SparseMin, output_sensitive_plan


@given(values=st.lists(st.floats(-1e6, 1e6), min_size=1, max_size=70), data=st.data())
def test_sparse_min_against_brute_force(values: list[float], data) -> None:  # type: ignore[no-untyped-def]
    v = np.array(values)
    t = SparseMin(v)
    n = len(v)
    lo = np.array(data.draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=20)))
    width = np.array(data.draw(st.lists(st.integers(1, n), min_size=len(lo), max_size=len(lo))))
    hi = np.minimum(lo + width, n)
    got = t.argmin(lo, hi)
    for a, b, g in zip(lo, hi, got, strict=True):
        assert a <= g < b
        assert v[g] == v[a:b].min()


def _agree(system) -> int:  # type: ignore[no-untyped-def]
    a = output_sensitive_plan(system)
    b = graph_plan(system)
    c = shortest_plan(system)
    assert a.length == b.length == c.length
    for p in (a, b, c):
        assert np.all(p.run() == p.final_state)
    return a.length


def test_agreement_on_random_parts_up_to_200_hull_vertices() -> None:
    rng = np.random.default_rng(200)
    sizes = []
    for n in [10, 20, 40, 80, 120, 160, 200]:
        for make in (random_convex_part, random_simple_part):
            part = make(n, rng)
            for mu in (0.0, 0.2):
                _agree(fence_system(part, FenceModel(friction=mu)))
            sizes.append(len(part.hull))
    assert max(sizes) >= 150
    # many stable states and long designs: near-regular polygons
    for n in (12, 25, 45):
        length = _agree(fence_system(near_regular_part(n, rng, jitter=0.05)))
        assert length >= n // 2


@pytest.mark.slow
def test_agreement_on_a_200_vertex_hull_with_200_states() -> None:
    part = near_regular_part(200, np.random.default_rng(1), jitter=0.05)
    system = fence_system(part)
    assert len(part.hull) == 200 and system.m == 200
    assert output_sensitive_plan(system).length == graph_plan(system).length


def test_jaw_systems_too() -> None:
    rng = np.random.default_rng(12)
    for _ in range(20):
        _agree(jaw_system(random_simple_part(int(rng.integers(4, 30)), rng)))


def test_needs_shift_responses() -> None:
    import dataclasses

    system = fence_system(bracket())
    wrapped = dataclasses.replace(
        system, responses={k: Opaque(v) for k, v in system.responses.items()})
    with pytest.raises(ValueError, match="shift responses"):
        output_sensitive_plan(wrapped)
    assert graph_plan(wrapped).length == graph_plan(system).length


def test_gripper_step_maps_agree_with_bfs_graph_and_exhaustive() -> None:
    """Push-grasp responses are step maps whose values need not lie in their
    steps; the output-sensitive planner (their default) must agree with the
    interval BFS, the reduced graph and the exhaustive search."""
    from partfeeder.feeders.gripper import grasp_system, plan_grasp
    from partfeeder.planning import exhaustive_plan

    rng = np.random.default_rng(77)
    for k in range(30):
        n = int(rng.integers(3, 16))
        part = random_simple_part(n, rng) if k % 2 else random_convex_part(n, rng)
        for kind in ("squeeze", "push-grasp"):
            system = grasp_system(part, kind)
            length = _agree(system)
            assert exhaustive_plan(system).length == length
            gp = plan_grasp(part, kind)
            assert gp.plan.planner == "output-sensitive" and gp.plan.length == length


def _plan_fields(plan):  # type: ignore[no-untyped-def]
    return [(s.mode, s.reorientation, s.interval, s.margin, s.possible) for s in plan.steps]


@pytest.mark.parametrize("seed", range(8))
def test_the_scalar_level_step_gives_the_array_steps_plans(seed: int,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """Small systems run the level step on Python scalars: the plans (every
    reorientation, interval, margin and possible set) are those of the array
    version, for fences with and without friction, modular fences and jaws."""
    import math

    import partfeeder.planning.output_sensitive as os_

    part = (random_convex_part(8 + 3 * seed, 300 + seed) if seed % 3 else
            near_regular_part(5 + seed, seed) if seed % 2 else random_simple_part(12, seed))
    systems = [jaw_system(part)]
    for model in (FenceModel(), FenceModel(friction=0.2, min_angle=math.radians(20)),
                  FenceModel(angles=(-math.radians(40), math.radians(25), math.radians(60)))):
        try:
            systems.append(fence_system(part, model))
        except Exception:  # noqa: BLE001 - no stable edge with this friction
            pass
    compared = 0
    for system in systems:
        assert system.m <= os_.SCALAR_MAX_STATES or seed % 3 == 0
        monkeypatch.setattr(os_, "SCALAR_MAX_STATES", 0)
        try:
            want = _plan_fields(output_sensitive_plan(system))
        except Exception as exc:  # noqa: BLE001 - then both must fail alike
            want = [type(exc).__name__, str(exc)]  # type: ignore[list-item]
        monkeypatch.setattr(os_, "SCALAR_MAX_STATES", 1000)
        try:
            got = _plan_fields(output_sensitive_plan(system))
        except Exception as exc:  # noqa: BLE001
            got = [type(exc).__name__, str(exc)]  # type: ignore[list-item]
        assert got == want
        compared += 1
    assert compared >= 2
