"""The design to build: trade-off, compact layout, physics before printing."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from tests.parts import bracket, random_convex, random_star
from typer.testing import CliRunner

from partfeeder.cli.main import app
from partfeeder.feeders.fences.layout import layout_fences
from partfeeder.feeders.fences.model import fence_system
from partfeeder.feeders.fences.tradeoff import (
    DEFAULT_MIN_MARGIN,
    candidate_designs,
    layered_plan,
    order,
    practical_model,
    recommend,
)
from partfeeder.geometry import Part
from partfeeder.planning.robust import most_robust_plan

runner = CliRunner()


def _succ(modes: list[str]) -> int:
    return sum(a == b for a, b in zip(modes, modes[1:], strict=False))


@pytest.mark.parametrize("seed", range(6))
def test_layered_plan_matches_most_robust_and_respects_floor(seed: int) -> None:
    rng = np.random.default_rng(seed)
    part = random_convex(rng, 7) if seed % 2 else random_star(rng, 8)
    sysm = fence_system(part, practical_model())
    k = most_robust_plan(sysm).length
    for n in (k, k + 1):
        ref = most_robust_plan(sysm, length=n)
        mine = layered_plan(sysm, n)
        # the same leximin optimum (an independent implementation of it)
        assert mine is not None and mine.min_margin == pytest.approx(ref.min_margin, abs=1e-9)
        narrow = layered_plan(sysm, n, floor=DEFAULT_MIN_MARGIN, narrow=True)
        if narrow is None:
            continue
        assert all(s.margin >= DEFAULT_MIN_MARGIN - 1e-12 for s in narrow.steps[1:])
        assert _succ([s.mode for s in narrow.steps]) <= _succ([s.mode for s in mine.steps])
        assert set(narrow.run().tolist()) == {narrow.final_state}
        # and it verifies in the exact (continuous) fence simulation
        from partfeeder.feeders.fences.design import FenceDesign, fences_from_plan, verify_design

        m = practical_model()
        d = FenceDesign(part, m, sysm, narrow, fences_from_plan(narrow, m), "narrowest")
        assert verify_design(d, n_random=100).verified


def test_practical_bounds_and_friction_clearance() -> None:
    m = practical_model(0.3)
    assert m.min_angle == pytest.approx(math.atan(0.3) + math.radians(10))
    assert practical_model(min_angle=0.0, max_angle=math.pi / 2).magnitude_range() == \
        (0.0, math.pi / 2)


def test_exact_first_contacts_never_widen_the_belt() -> None:
    for seed in range(4):
        rng = np.random.default_rng(seed)
        part = random_star(rng, 8)
        for c in candidate_designs(part, practical_model(), max_extra=1):
            d = c.design
            plain = layout_fences(part, d.sides, face_reserve=c.layout.face_reserve)
            assert c.layout.min_belt_width <= plain.min_belt_width + 1e-9


def test_bracket_default_is_compact_robust_and_passes_physics() -> None:
    rec = recommend(bracket(), practical_model(), physics_trials=3, seed=1)
    c = rec.chosen
    assert c.min_margin >= DEFAULT_MIN_MARGIN
    assert c.width_diameters <= 5.0
    assert rec.physics is not None and rec.physics.trials == 3 and rec.physics.passed
    lo, hi = rec.physics.interval
    assert lo < rec.physics.success_rate <= hi
    # the shortest design is on the table and is worse on margin or width
    short = next(x for x in rec.candidates if x.label == "shortest")
    assert short.min_margin < DEFAULT_MIN_MARGIN or short.width_diameters > c.width_diameters
    assert order(rec.candidates, DEFAULT_MIN_MARGIN)[0] is c


def test_a_design_failing_physics_is_not_recommended(monkeypatch: pytest.MonkeyPatch) -> None:
    import partfeeder.feeders.fences.tradeoff as T

    def fail(design, layout, trials, seed, **kw):  # type: ignore[no-untyped-def]
        return T.PhysicsCheck(trials, 0, seed, 0.5, 150.0, "pymunk")

    monkeypatch.setattr(T, "physics_check", fail)
    rec = recommend(bracket(), practical_model(), physics_trials=4)
    assert not rec.recommended and len(rec.tried) == T.MAX_PHYSICS_TRIES
    assert any("NO design on the trade-off passed physics" in n for n in rec.notes)


def test_after_a_physics_failure_the_next_design_clears_its_margin(
        monkeypatch: pytest.MonkeyPatch) -> None:
    import partfeeder.feeders.fences.tradeoff as T

    calls: list[object] = []

    def first_fails(design, layout, trials, seed, **kw):  # type: ignore[no-untyped-def]
        calls.append(design)
        return T.PhysicsCheck(trials, 0 if len(calls) == 1 else trials, seed, 0.5, 150.0,
                              "pymunk")

    monkeypatch.setattr(T, "physics_check", first_fails)
    rec = recommend(bracket(), practical_model(), physics_trials=4)
    first, second = rec.tried[0][0], rec.tried[1][0]
    assert rec.recommended and rec.chosen is second
    # not the failed design with a fence prepended: every margin clears the failed one
    assert second.min_margin >= first.min_margin + T.FAILED_MARGIN_STEP - 1e-9
    assert any("failed physics" in n for n in rec.notes)


def _write(tmp: Path, verts: list[list[float]]) -> Path:
    p = tmp / "L.json"
    p.write_text(json.dumps({"name": "L-bracket", "units": "mm", "vertices": verts}))
    return p


@pytest.mark.slow
def test_l_bracket_newcomer_cases_pass_physics(tmp_path: Path) -> None:
    f = _write(tmp_path, [[0, 0], [50, 0], [50, 10], [10, 10], [10, 30], [0, 30]])
    for extra in ([], ["--friction", "0.3", "--belt-width", "400"]):
        r = runner.invoke(app, ["fences", str(f), "--alternate", "--physics-trials", "3",
                                "--json", *extra])
        assert r.exit_code == 0, r.output
        d = json.loads(r.stdout)
        assert d["recommended"] and d["physics"]["passed"] and d["physics"]["trials"] == 3
        assert d["min_margin"] >= DEFAULT_MIN_MARGIN
        mu = d["friction"]
        assert all(abs(x["angle"]) >= math.atan(mu) + math.radians(10) - 1e-9
                   for x in d["fences"])
        assert any(row["chosen"] for row in d["tradeoff"])
        if extra:
            assert d["belt_width"] == 400.0


def test_shortest_keeps_the_spec_design(tmp_path: Path) -> None:
    f = _write(tmp_path, [[0, 0], [50, 0], [50, 10], [10, 10], [10, 30], [0, 30]])
    r = runner.invoke(app, ["fences", str(f), "--shortest", "--physics-trials", "0", "--json"])
    d = json.loads(r.stdout)
    from partfeeder.feeders.fences.design import design_fences
    from partfeeder.feeders.fences.model import FenceModel
    from partfeeder.io.parts import load_part

    ref = design_fences(load_part(f), FenceModel())
    assert [(x["side"], x["angle"]) for x in d["fences"]] == [(s, a) for s, a in ref.sides]
    assert d["selection"] == "shortest" and d["physics"] is None


def test_table_and_notes_are_printed(tmp_path: Path) -> None:
    f = _write(tmp_path, [[0, 0], [50, 0], [50, 10], [10, 10], [10, 30], [0, 30]])
    r = runner.invoke(app, ["fences", str(f), "--physics-trials", "2"])
    assert r.exit_code == 0, r.output
    assert "trade-off" in r.stdout and "Wilson" in r.stdout and "part diameters" in r.stdout


def test_unit_scale_parts_are_checked_at_their_own_speed() -> None:
    # a 2-unit part and the same part at 50 units: the same physics outcome
    part = Part.from_vertices(np.array([[0, 0], [2, 0], [2, 0.4], [0.4, 0.4], [0.4, 1.2],
                                        [0, 1.2]]))
    rec = recommend(part, practical_model(), physics_trials=2, seed=3)
    assert rec.physics is not None and rec.physics.belt_speed < 50
    assert rec.physics.passed


def test_friction_demo_belt_is_proportionate() -> None:
    # the demo bracket at mu = 0.3 has no compact design; taking the narrowest
    # belt at any cost chose 7 fences and 75 diameters of belt to save half a
    # diameter of width over a 5-fence design
    from partfeeder.feeders.fences.tradeoff import COMPACT_WIDTH, MAX_WIDTH, WIDTH_SLACK

    rec = recommend(bracket(), practical_model(0.3), physics_trials=0)
    c = rec.chosen
    floor_ok = [x for x in rec.candidates
                if x.layout is not None and x.min_margin >= DEFAULT_MIN_MARGIN]
    narrowest = min(x.width_diameters for x in floor_ok)
    assert narrowest > COMPACT_WIDTH  # the case the slack rule is about
    assert c.width_diameters <= min(MAX_WIDTH, narrowest + WIDTH_SLACK) + 1e-9
    assert c.n_fences == min(x.n_fences for x in floor_ok
                             if x.width_diameters <= narrowest + WIDTH_SLACK + 1e-9)
    # a narrower design with more fences exists and is not taken
    assert any(x.width_diameters < c.width_diameters and x.n_fences > c.n_fences
               for x in floor_ok)
    length_d = c.belt_length / c.diameter
    assert length_d <= 12.5 * c.n_fences and length_d < 60


@pytest.mark.parametrize("seed", range(3))
def test_default_designs_are_compact_and_short(seed: int) -> None:
    # none wider than 8 part diameters where the trade-off has such a design,
    # and about 8-12 diameters of belt per fence (docs/layout.md)
    from partfeeder.feeders.fences.tradeoff import MAX_WIDTH

    rng = np.random.default_rng(100 + seed)
    for part in (random_convex(rng, 7), random_star(rng, 8)):
        rec = recommend(part, practical_model(), physics_trials=0)
        c = rec.chosen
        fits = [x.width_diameters for x in rec.candidates if x.layout is not None]
        if min(fits) <= MAX_WIDTH:
            assert c.width_diameters <= MAX_WIDTH + 1e-9
        assert c.belt_length / c.diameter <= 12.5 * c.n_fences + 2


@pytest.mark.parametrize("seed", range(6))
def test_scalar_interval_edges_equal_the_vectorised_ones(seed: int) -> None:
    """The trade-off's scalar edges are the numpy ones, candidate for
    candidate (same cells, arithmetic and order), on every interval node of
    random parts, with and without friction, for continuous and modular fences."""
    from partfeeder.feeders.fences.model import FenceModel
    from partfeeder.geometry.random import near_regular_part, random_convex_part
    from partfeeder.planning.robust import interval_edges, scalar_interval_edges

    part = random_convex_part(12 + seed, 100 + seed) if seed % 2 else \
        near_regular_part(7 + seed, seed)
    models = [practical_model(), practical_model(0.3), FenceModel(friction=0.1),
              FenceModel(angles=(-math.radians(40), math.radians(25), math.radians(60)))]
    compared = 0
    for model in models:
        try:
            system = fence_system(part, model)
        except Exception:  # noqa: BLE001 - no stable edge with this friction
            continue
        cache: dict = {}  # type: ignore[type-arg]
        for tr in system.transitions:
            for i in range(system.m):
                for L in range(system.m):
                    want = interval_edges(system, tr, (i, L))
                    got = scalar_interval_edges(system, tr, (i, L), cache=cache)
                    assert got == want, (model, tr, i, L)
                    compared += len(want)
    assert compared > 100


def test_big_systems_skip_the_layered_search_and_say_so() -> None:
    """Above TRADEOFF_MAX_STATES states the shortest design is the only
    candidate (the layered programme would take hours on a 300-gon)."""
    from partfeeder.feeders.fences import tradeoff as T
    from partfeeder.geometry.random import near_regular_part

    part = near_regular_part(T.TRADEOFF_MAX_STATES + 8, 3)
    rec = recommend(part, practical_model(), physics_trials=0)
    assert [c.label for c in rec.candidates] == ["shortest"]
    assert rec.chosen.design.system.m > T.TRADEOFF_MAX_STATES
    assert any("trade-off's search" in n for n in rec.notes)
    small = recommend(near_regular_part(12, 3), practical_model(), physics_trials=0)
    assert len(small.candidates) > 1 and not any("trade-off's search" in n for n in small.notes)
