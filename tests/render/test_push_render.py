"""Figures of push functions and plans (render.push)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from tests.parts import bracket, hexagon, rectangle, square_off_center

from partfeeder.feeders.jaw import plan_push
from partfeeder.mechanics.construct import part_from_step_function
from partfeeder.mechanics.steps import StepFunction
from partfeeder.render.push import part_in_jaw_frame, plot_push_function, plot_push_plan


def _check(files: list[Path], base: Path) -> None:
    assert [f.name for f in files] == [base.name + ".png", base.name + ".svg"]
    assert files[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "<svg" in files[1].read_text()[:2000]


@pytest.mark.slow
@pytest.mark.parametrize("make", [bracket, rectangle, hexagon, square_off_center])
def test_figures_are_written(tmp_path: Path, make) -> None:  # type: ignore[no-untyped-def]
    part = make()
    pp = plan_push(part)
    base = tmp_path / "sub" / f"{part.name}-function"
    _check(plot_push_function(part, pp.function, base), base)
    base2 = tmp_path / f"{part.name}-plan"
    _check(plot_push_plan(part, pp, base2), base2)


def test_single_stable_orientation_figures(tmp_path: Path) -> None:
    part = part_from_step_function(StepFunction.from_steps([2.0], [0.5]))
    pp = plan_push(part)
    _check(plot_push_plan(part, pp, tmp_path / "p"), tmp_path / "p")
    _check(plot_push_function(part, pp.function, tmp_path / "f"), tmp_path / "f")


def test_part_in_jaw_frame_rests_on_the_jaw() -> None:
    part = bracket()
    for s in plan_push(part).function.stable:
        v, c = part_in_jaw_frame(part, float(s))
        assert math.isclose(float(v[:, 1].min()), 0.0, abs_tol=1e-9)
        assert math.isclose(float(c[0]), 0.0, abs_tol=1e-9)
        # resting on a stable edge: two hull vertices touch the jaw
        assert int(np.sum(np.abs(v[:, 1]) < 1e-9)) >= 2


@pytest.mark.slow
def test_long_plans_show_first_and_last_pushes(tmp_path: Path) -> None:
    import matplotlib.pyplot as plt

    from partfeeder.mechanics.construct import worst_case_part

    part = worst_case_part(16)
    pp = plan_push(part)
    assert pp.plan.length == 16
    seen: list[int] = []
    orig = plt.subplots

    def spy(*a, **k):  # type: ignore[no-untyped-def]
        seen.append(a[1])
        return orig(*a, **k)

    plt.subplots = spy
    try:
        _check(plot_push_plan(part, pp, tmp_path / "long", max_columns=8), tmp_path / "long")
    finally:
        plt.subplots = orig
    assert seen == [8]
