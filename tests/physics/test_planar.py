"""pymunk jaw, gripper and pulling finger against the quasi-static models."""

from __future__ import annotations

import math

import numpy as np
import pytest

from partfeeder.geometry import Part
from partfeeder.mechanics.push import edge_contact_directions, push_function
from partfeeder.physics.planar import pull_action, push_action, squeeze_action
from partfeeder.simulation.pull import FingerSimulator

BAR = Part.from_vertices([[0, 0], [60, 0], [60, 20], [0, 20]], name="bar")
TRI = Part.from_vertices([[0, 0], [60, 0], [15, 35]], name="triangle")


def _edge(part: Part, phi: float) -> float:
    th = edge_contact_directions(part)
    return float(th[np.argmin(np.abs((th - phi + math.pi) % (2 * math.pi) - math.pi))])


@pytest.mark.parametrize("part", [BAR, TRI])
@pytest.mark.parametrize("contact", [0.4, 2.0, 3.9])
def test_push_ends_on_the_push_function_edge(part: Part, contact: float) -> None:
    ang = push_action(part, math.pi / 2 - contact)
    phi = (math.pi / 2 - ang) % (2 * math.pi)
    assert _edge(part, phi) == pytest.approx(float(push_function(part)(contact)) % (2 * math.pi))
    assert abs(math.remainder(phi - _edge(part, phi), 2 * math.pi)) < 0.02  # flush


@pytest.mark.parametrize("kind", ["squeeze", "push-grasp"])
def test_bar_is_gripped_flat(kind: str) -> None:
    # a bar squeezed from 30° off its long side ends with a long side on jaw 1
    ang = squeeze_action(BAR, math.radians(30), kind=kind)
    phi = (math.pi / 2 - ang) % math.pi
    assert min(abs(phi - math.pi / 2), abs(phi - math.pi / 2 + math.pi)) < 0.03


def test_pull_matches_the_finger_model_on_a_convex_part() -> None:
    sim = FingerSimulator(TRI)
    com = np.asarray(TRI.center_of_mass)
    v = np.asarray(TRI.vertices)
    agree = 0
    for k, (p, d) in enumerate([((20.0, 8.0), 0.3), ((30.0, 5.0), 2.5), ((15.0, 20.0), 4.4)]):
        ang, fp = pull_action(TRI, 0.0, np.array(p), d)
        got = int(np.argmin(np.hypot(*(v - fp).T)))
        agree += got == sim.first_pull(p, d)
        # the finger trails the centre of mass: com, finger and pull direction aligned
        w = fp - com
        world = math.atan2(w[1], w[0]) + ang
        assert abs(math.remainder(world - d, 2 * math.pi)) < 0.1, k
    assert agree == 3


def test_narrow_squeeze_basins_match_a_brute_force_width_function() -> None:
    # the push-grasp risk note of validate --physics: push-stable orientations
    # within 2° of a local maximum of the jaw distance (docs/validation.md)
    from tests.parts import random_star

    from partfeeder.validation.physics import NARROW_SQUEEZE_BASIN, narrow_squeeze_basins

    rng = np.random.default_rng(7)
    found = 0
    for _ in range(16):  # the parts of benchmarks/bench_planar_physics.py (shape only)
        rng.uniform(40, 80)
        part = random_star(rng, int(rng.integers(6, 10)))
        h = np.asarray(part.hull)
        reported = {round(p, 9): d for p, d in narrow_squeeze_basins(part)}
        for p in np.asarray(push_function(part).stable):
            t = p + np.radians(np.linspace(-3, 3, 12001))
            u = np.stack([np.cos(t), np.sin(t)], axis=1)
            w = (h @ u.T).max(axis=0) - (h @ u.T).min(axis=0)
            peak = np.flatnonzero((w[1:-1] > w[:-2]) & (w[1:-1] >= w[2:])) + 1
            d = float(np.min(np.abs(t[peak] - p))) if len(peak) else math.inf
            if d < NARROW_SQUEEZE_BASIN - 1e-3:
                assert reported[round(float(p), 9)] == pytest.approx(d, abs=1e-3)
                found += 1
            elif d > NARROW_SQUEEZE_BASIN + 1e-3:
                assert round(float(p), 9) not in reported
    assert found == 4  # star-6, star-14 (two orientations), star-15


def test_validate_physics_names_narrow_squeeze_basins_of_a_push_grasp_plan() -> None:
    from tests.parts import random_star

    from partfeeder.feeders.gripper import plan_grasp, squeeze_plan_json
    from partfeeder.validation.physics import run_physics

    rng = np.random.default_rng(7)
    for _ in range(15):
        rng.uniform(40, 80)
        random_star(rng, int(rng.integers(6, 10)))
    rng.uniform(40, 80)
    star14 = random_star(rng, int(rng.integers(6, 10)))
    data = squeeze_plan_json(plan_grasp(star14, "push-grasp"), True)
    res = run_physics(data, 1, seed=0)
    assert any("from a squeeze maximum" in n for n in res.notes)
