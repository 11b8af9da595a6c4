"""Fence designs in pymunk: small seeded runs, the fence-by-fence
diagnosis against the exact model, and the calibration of the model."""

from __future__ import annotations

import math

import pytest

pytest.importorskip("pymunk")

from partfeeder.feeders.fences.design import design_and_verify  # noqa: E402
from partfeeder.feeders.fences.layout import layout_fences  # noqa: E402
from partfeeder.geometry import Part  # noqa: E402
from partfeeder.physics.conveyor import simulate_layout  # noqa: E402
from partfeeder.validation.conveyor import (  # noqa: E402
    _predict,
    calibrate,
    diagnose_run,
    entry_boundary_distance,
    run_fence_physics,
)
from partfeeder.validation.physics import run_physics  # noqa: E402


@pytest.fixture(scope="module")
def plate() -> tuple[Part, dict]:
    part = Part.from_vertices([[0, 0], [40, 0], [40, 20], [12, 26], [0, 20]], name="pentagon")
    _design, _sim, data = design_and_verify(part, n_random=50)
    return part, data


def test_runs_are_seeded_and_reported(plate: tuple[Part, dict]) -> None:
    _part, data = plate
    r1 = run_physics(data, 2, seed=5)
    r2 = run_fence_physics(data, 2, seed=5)
    assert r1.success == r2.success and r1.finals == r2.finals
    assert r1.engine.startswith("pymunk") and r1.trials == 2
    d = r1.to_dict()
    assert d["kind"] == "physics" and len(d["initial_poses"]) == 2
    assert "calibration" in d and "causes" in d
    lo, hi = d["interval"]
    assert lo <= d["success_rate"] <= hi


def test_diagnosis_agrees_with_the_model_on_a_clean_run(plate: tuple[Part, dict]) -> None:
    """A run that ends where the design predicts and touched every fence is
    explained step by step by the exact model (no cause), and its measured
    tip misalignments are small."""
    part, data = plate
    fences = [(f["side"], f["angle"]) for f in data["fences"]]
    lay = layout_fences(part, fences)
    run = simulate_layout(part, lay, mu_fence=0.0, mu_belt=0.5,
                          initial_pose=(0.5 * lay.entry_width, lay.entry_y + 40.0, 0.4))
    assert run.exited and run.touched == tuple(range(len(fences)))
    dg = diagnose_run(part, fences, run, friction=0.0)
    assert len(dg["edges"]) == len(fences) == len(dg["misalignments"])
    # no cause <=> the exact model, stepped from each measured edge, predicts every next edge
    agree = all(abs(math.remainder(_predict(part, fences, i, dg["edges"][i], 0.0, 0.0)
                                   - dg["edges"][i + 1], 2 * math.pi)) < 1e-6
                for i in range(len(fences) - 1))
    assert agree == (dg["cause"] is None)
    assert max(abs(m) for m in dg["misalignments"]) < math.radians(2)  # tractrix tips align
    cal = calibrate(part, fences, [dg])
    assert cal["steps"] == len(fences) - 1
    assert 0.0 <= cal["ideal_score"] <= cal["fitted_score"] <= 1.0
    assert cal["design_score"] == cal["ideal_score"]  # a frictionless design


def test_boundary_distance_is_zero_on_an_unstable_equilibrium(plate: tuple[Part, dict]) -> None:
    from partfeeder.feeders.fences.model import reorientation
    from partfeeder.mechanics.push import push_function

    part, data = plate
    fences = [(f["side"], f["angle"]) for f in data["fences"]]
    if len(fences) < 2:
        pytest.skip("one-fence design")
    u = float(push_function(part).unstable[0])
    phi = u - reorientation(fences[0][0], fences[1][1], 0.0)
    assert entry_boundary_distance(part, fences, 0, phi, 0.0) == pytest.approx(0.0, abs=1e-9)
    assert 0 < entry_boundary_distance(part, fences, 0, phi + 0.01, 0.0) <= 0.01 + 1e-9


def test_unknown_schemas_have_no_physics(plate: tuple[Part, dict]) -> None:
    from partfeeder.errors import InvalidDesign, InvalidInput

    with pytest.raises(InvalidInput, match="no physics engine"):
        run_physics({"schema": "partfeeder/no-such-design@1"}, 1)
    with pytest.raises(InvalidDesign, match="part"):  # push plans run, but need their part
        run_physics({"schema": "partfeeder/push-plan@1"}, 1)
    with pytest.raises(InvalidInput, match="at least 1"):
        run_physics(plate[1], 0)


def test_perturbed_layout_rotates_fences_about_their_mounts(plate: tuple[Part, dict]) -> None:
    import numpy as np

    from partfeeder.validation.conveyor import perturbed_layout

    part, data = plate
    lay = layout_fences(part, [(f["side"], f["angle"]) for f in data["fences"]])
    new, worst = perturbed_layout(lay, np.random.default_rng(0), 0.01, 2.0)
    assert 0 < worst <= 0.01
    for f0, f1 in zip(lay.fences, new.fences, strict=True):
        da, dp = f1.angle - f0.angle, f1.position - f0.position
        assert abs(da) <= 0.01 and abs(dp) <= 2.0
        assert np.allclose(f1.points[0], np.asarray(f0.points[0]) + [0.0, dp])
        # rigid: lengths along the polyline are unchanged, and the face turned by da
        assert np.allclose(np.diff(f1.points, axis=0).__abs__().sum(),
                           np.diff(f0.points, axis=0).__abs__().sum(), rtol=0.02)
        d0 = np.asarray(f0.points[1]) - f0.points[0]
        d1 = np.asarray(f1.points[1]) - f1.points[0]
        turn = math.atan2(d0[0] * d1[1] - d0[1] * d1[0], d0 @ d1)
        assert turn == pytest.approx(da, abs=1e-9)
    same, w0 = perturbed_layout(lay, np.random.default_rng(0), 0.0, 0.0)
    assert w0 == 0 and all(np.allclose(a.points, b.points) for a, b in
                           zip(lay.fences, same.fences, strict=True))


def test_physics_with_feeder_tolerances(plate: tuple[Part, dict]) -> None:
    from partfeeder.validation.tolerance import ToleranceSpec

    _part, data = plate
    r = run_fence_physics(data, 2, seed=1, spec=ToleranceSpec.parse("none,angle=0.5deg,position=1"))
    d = r.to_dict()
    assert d["feeder_tolerances"]["position"] == 1.0 and len(d["max_angle_errors"]) == 2
    assert all(0 <= e <= math.radians(0.5) for e in d["max_angle_errors"])


def test_calibration_recovers_the_friction_of_synthetic_runs() -> None:
    """Runs generated by the exact model with mu = 0.3 (edges after every
    fence) are reproduced best by friction 0.3, not by the frictionless model."""
    import numpy as np
    from tests.parts import bracket

    from partfeeder.feeders.fences.design import design_fences
    from partfeeder.feeders.fences.model import FenceModel
    from partfeeder.simulation.fences import simulate_fence_traversal

    part = bracket()
    des = design_fences(part, FenceModel(friction=0.3))
    fences = des.sides
    rng = np.random.default_rng(0)
    runs = []
    for phi in rng.uniform(0, 2 * math.pi, 30):
        edges = simulate_fence_traversal(part, fences, float(phi), friction=0.3)
        runs.append({"edges": [float(e) for e in edges], "misalignments": [0.0] * len(edges)})
    cal = calibrate(part, fences, runs, design_friction=0.3)
    assert cal["fitted_friction"] == pytest.approx(0.3) and cal["fitted_score"] == 1.0
    assert cal["design_score"] == 1.0 and cal["fitted_exit_angle"] == 0.0


def test_per_side_calibration_takes_mirror_symmetric_tips() -> None:
    """Runs generated by the exact model with per-side exit angles (a left tip
    leaving the edge ccw, a right one cw, like the pymunk tractrix tips): the
    per-side fit and the design's own per-side model reproduce every step;
    the effective exit angles are minus the per-side median misalignments."""
    import numpy as np
    from tests.parts import bracket

    from partfeeder.feeders.fences.design import design_fences
    from partfeeder.feeders.fences.model import FenceModel
    from partfeeder.simulation.fences import simulate_fence_traversal

    part = bracket()
    exits = (0.012, -0.012)
    des = design_fences(part, FenceModel(exit_angle=exits))
    fences = des.sides
    rng = np.random.default_rng(3)
    runs = []
    for phi in rng.uniform(0, 2 * math.pi, 30):
        edges = simulate_fence_traversal(part, fences, float(phi), exit_angle=exits)
        mis = [-exits[0] if s == "left" else -exits[1] for s, _ in fences]
        runs.append({"edges": [float(e) for e in edges], "misalignments": mis})
    cal = calibrate(part, fences, runs, frictions=np.array([0.0]), design_exit_angle=exits)
    assert cal["design_score"] == 1.0 and cal["fitted_per_side"]["score"] == 1.0
    assert cal["fitted_per_side"]["score"] >= cal["fitted_score"]
    sides = {s for s, _ in fences}
    for s in sides:
        assert cal["effective_exit_angles"][s] == pytest.approx(exits[0 if s == "left" else 1])
    for s in {"left", "right"} - sides:
        assert cal["effective_exit_angles"][s] is None
