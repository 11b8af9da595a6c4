"""Push plans for the generic two-plane jaw (spec 5.2-5.3), every plan
verified by the independent simulation."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import bracket
from typer.testing import CliRunner

from partfeeder.cli.main import app
from partfeeder.errors import InvalidDesign
from partfeeder.feeders.jaw3d import (
    collide_primary_actions,
    collide_rolls_sequence,
    jaw3d_json,
    orient_polyhedron,
    plan_jaw3d,
    pose_classes,
    resimulate,
    search_plan,
    verify_plan,
)
from partfeeder.geometry.polyhedron import Polyhedron, box, prism, random_hull, tetrahedron
from partfeeder.io.mesh import example_polyhedron
from partfeeder.mechanics.push3d import JawModel
from partfeeder.simulation.designs import resimulate as resimulate_any
from partfeeder.simulation.push3d import JawSimulator

CANONICAL = [box(3, 2, 1), tetrahedron(), prism(bracket().vertices, 10.0, name="bracket-prism"),
             example_polyhedron("wedge")]


def _twisted_frustum() -> Polyhedron:
    """A square base with a smaller, rotated rectangular top: the projection on
    the base is a square (4-fold) but the part is only 2-fold symmetric."""
    base = [[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]]
    c, s = math.cos(0.4), math.sin(0.4)
    rect = ((-1.2, -0.6), (1.2, -0.6), (1.2, 0.6), (-1.2, 0.6))
    top = [[c * x - s * y, s * x + c * y, 2.0] for x, y in rect]
    return Polyhedron.from_mesh(base + top, name="twisted-frustum")


def test_pose_classes_use_the_parts_own_symmetry():
    assert len(set(pose_classes(JawModel(box(2, 2, 2))).tolist())) == 1  # cube: one pose
    assert len(set(pose_classes(JawModel(box(3, 2, 1))).tolist())) == 6  # 24 labels / |D2|
    assert len(set(pose_classes(JawModel(tetrahedron())).tolist())) == 12


def test_collide_rolls_sequence_collides_every_roll_of_its_facet():
    m = JawModel(example_polyhedron("wedge"))
    for f in m.faces:
        states = tuple(s for s in range(len(m.states)) if m.states[s].face == f)
        for a, (lo, hi) in collide_rolls_sequence(m, f):
            assert lo < a < hi
            states = tuple(sorted({m.apply_planar(s, a) for s in states}))
        assert len(states) == 1


def test_collide_primary_action_lands_the_pair_on_one_facet():
    """Lemma 5.3, checked in the independent simulation."""
    part = example_polyhedron("bracket")
    m = JawModel(part)
    sim = JawSimulator(part)
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(40):
        s1, s2 = (int(x) for x in rng.choice(len(m.states), 2, replace=False))
        acts = collide_primary_actions(m, s1, s2)
        assert len(acts) == 2
        # the two are antipodal contact directions
        u = [m.rotation(s1).T @ Q.T[:, 2] for Q in acts]  # contact directions, part frame
        assert np.allclose(u[0], -u[1])
        assert np.allclose(m.rotation(s2).T @ acts[0].T[:, 2], u[0])  # the same for both states
        for Q in acts:
            _, k1, f1 = sim.apply(m.rotation(s1), Q)
            _, k2, f2 = sim.apply(m.rotation(s2), Q)
            if k1 == k2 == "face":
                assert f1 == f2
                checked += 1
    assert checked >= 60


@pytest.mark.slow
@pytest.mark.parametrize("part", CANONICAL, ids=lambda p: p.name)
def test_plans_for_canonical_parts_verify(part):
    orient = orient_polyhedron(part)
    search = search_plan(orient.model, max_length=orient.length)
    for plan in (orient, search):
        assert len(plan.actions[-1].possible) >= 1
        sim = verify_plan(plan, n_random=250, seed=1)
        assert sim.verified, (plan.method, sim.success_rate)
    assert search.length <= orient.length


@pytest.mark.slow
def test_printed_plan_verified_from_1000_orientations():
    plan = plan_jaw3d(example_polyhedron("wedge"))
    sim = verify_plan(plan, n_random=1000, seed=7)
    assert sim.n >= 1000 and sim.verified and sim.unstable == 0
    assert plan.up_to == "pose"


def test_the_cube_needs_one_push():
    plan = plan_jaw3d(box(2, 2, 2))
    assert plan.length == 1 and verify_plan(plan, 200).verified


@pytest.mark.slow
def test_symmetric_projection_is_reported():
    part = _twisted_frustum()
    plan = plan_jaw3d(part)
    d = jaw3d_json(plan, verify_plan(plan, 200).verified, 200)
    syms = {x["symmetry_order"] for x in d["symmetric_projections"]}
    assert 4 in syms
    assert d["verified"]


@pytest.mark.slow
@settings(max_examples=6, deadline=None)
@given(seed=st.integers(0, 100_000), n=st.integers(6, 16))
def test_random_asymmetric_hulls_have_verified_plans(seed, n):
    part = random_hull(np.random.default_rng(seed), n)
    plan = plan_jaw3d(part)
    assert plan.up_to == "pose"
    assert verify_plan(plan, n_random=120, seed=seed).verified


def test_json_fields_and_resimulate():
    plan = plan_jaw3d(tetrahedron())
    sim = verify_plan(plan, 200)
    d = json.loads(json.dumps(jaw3d_json(plan, sim.verified, sim.n)))
    assert d["schema"] == "partfeeder/jaw3d-plan@1" and d["verified"] is True
    for key in ("part", "stable_orientations", "period", "final_orientation", "stable_faces",
                "actions", "final_face"):
        assert key in d
    assert len(d["final_orientation"]) == 4
    assert all(math.isclose(sum(x * x for x in q), 1.0) for q in d["actions"])
    assert all(math.isclose(np.linalg.norm(f["normal"]), 1.0) for f in d["stable_faces"])
    assert len(d["actions"]) == plan.length
    rep = resimulate_any(d, n_random=200, seed=3)
    assert rep["verified"] and rep["success_rate"] == 1.0
    # a wrong final orientation fails
    bad = dict(d, final_orientation=[1.0, 0.0, 0.0, 0.0])
    assert not resimulate(bad, n_random=50)["verified"]
    with pytest.raises(InvalidDesign):
        resimulate({k: v for k, v in d.items() if k != "actions"})


@pytest.mark.slow
def test_cli_jaw3d(tmp_path):
    runner = CliRunner()
    path = tmp_path / "t.json"
    path.write_text(json.dumps({"name": "tet", "vertices": tetrahedron().vertices.tolist()}))
    r = runner.invoke(app, ["jaw3d", str(path), "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["verified"] and d["verified_initial_orientations"] >= 1000
    r = runner.invoke(app, ["jaw3d", str(path)])
    assert r.exit_code == 0 and "verified" in r.stdout


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]}, "coplanar"),
        ({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], "center_of_mass": [5, 5, 5]},
         "not strictly inside"),
        ({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], "faces": [[0, 1, 2]]},
         "not watertight"),
    ],
)
def test_cli_errors_are_one_line(tmp_path, content, message):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(content))
    r = CliRunner().invoke(app, ["jaw3d", str(path), "--json"])
    assert r.exit_code == 2
    lines = [x for x in r.output.splitlines() if x.strip()]
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in r.output


def test_cli_rejects_too_few_trials(tmp_path):
    r = CliRunner().invoke(app, ["jaw3d", str(tmp_path / "x.json"), "--trials", "10"])
    assert r.exit_code == 2 and "at least 1000" in r.output
