"""Every figure the demo writes says what it shows: a title, labelled axes
with units (the part's units, degrees) on every plot with scales, and a
legend where there is more than one kind of mark.  The figure functions are
run with their ``save`` replaced, so the test reads the matplotlib Figure."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from partfeeder.io.parts import example_part

matplotlib = pytest.importorskip("matplotlib")


@pytest.fixture
def caught(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """The figures the render modules would save."""
    import partfeeder.render.fences as rf
    import partfeeder.render.pull as rl
    import partfeeder.render.push as rp
    import partfeeder.render.push3d as r3
    import partfeeder.render.squeeze as rs
    import partfeeder.render.traps as rt

    figs: list[Any] = []

    def keep(fig: Any, base: Any, *a: Any, **k: Any) -> list[Path]:
        figs.append(fig)
        return [Path(str(base) + ".png")]

    for mod in (rf, rl, rp, r3, rs, rt):
        monkeypatch.setattr(mod, "_save", keep)
    return figs


def _title(fig: Any) -> str:
    sup = fig._suptitle.get_text() if fig._suptitle is not None else ""
    return " ".join([sup, *(ax.get_title() for ax in fig.axes)]).strip()


def _has_legend(fig: Any) -> bool:
    return bool(fig.legends) or any(ax.get_legend() is not None for ax in fig.axes)


def _labels(fig: Any) -> list[str]:
    out = []
    for ax in fig.axes:
        out += [ax.get_xlabel(), ax.get_ylabel()]
        if hasattr(ax, "get_zlabel"):
            out.append(ax.get_zlabel())
    return [s for s in out if s]


def _check(fig: Any, *, units: tuple[str, ...] = (), legend: bool = True) -> None:
    assert _title(fig), "figure without a title"
    if legend:
        assert _has_legend(fig), f"no legend in {_title(fig)!r}"
    labels = " | ".join(_labels(fig))
    for u in units:
        assert u in labels, f"no axis in {u} in {_title(fig)!r}: {labels}"


def test_push_figures(caught, tmp_path):
    from partfeeder.feeders.jaw import plan_push
    from partfeeder.render.push import plot_push_function, plot_push_plan

    part = example_part()
    pp = plan_push(part)
    plot_push_function(part, pp.function, tmp_path / "f")
    plot_push_plan(part, pp, tmp_path / "p")
    fn, plan = caught
    _check(fn, units=("[mm]", "φ"))
    _check(plan, legend=False)  # pictures of the part, one kind of mark


def test_squeeze_figures(caught, tmp_path):
    from partfeeder.feeders.gripper import plan_grasp
    from partfeeder.render.squeeze import plot_grasp_plan, plot_squeeze_function

    part = example_part()
    plot_squeeze_function(part, tmp_path / "f")
    plot_grasp_plan(plan_grasp(part, "squeeze"), tmp_path / "p")
    fn, plan = caught
    _check(fn, units=("[mm]", "direction"))
    _check(plan, legend=False)


def test_fence_layout_figure(caught, tmp_path):
    from partfeeder.devices import get_device
    from partfeeder.feeders.fences.design import belt_layout
    from partfeeder.render.fences import plot_layout

    part = example_part()
    dev = get_device("fences")
    d = dev.design(part, dev.parse_options(physics_trials=0))
    lay = belt_layout(d.raw, d.to_json().get("belt_width"))
    run = np.c_[np.full(20, lay.belt_width / 2), np.linspace(lay.belt_length, 0, 20),
                np.zeros(20)]
    plot_layout(part, lay, [run], tmp_path / "l", title="bracket: fences")
    plot_layout(part, lay, [], tmp_path / "n", title="bracket: fences")
    with_run, without = caught
    _check(with_run, units=("x across the belt (mm)", "y along the belt"))
    assert "pymunk traversals" in _title(with_run)
    assert "pymunk" not in _title(without)  # none drawn, none announced
    names = {t.get_text() for t in with_run.legends[0].get_texts()}
    assert {"curved fence tip", "entry zone", "belt moves down the page"} <= names


def test_trap_figure(caught, tmp_path):
    from partfeeder.devices import get_device
    from partfeeder.render.traps import plot_trap_design

    d = get_device("trap").design(example_part(), kind="gap")
    plot_trap_design(d.raw, tmp_path / "t")
    _check(caught[0], units=("x along track (mm)", "y from the railing (mm)"), legend=False)


def test_pull_figures(caught, tmp_path):
    from partfeeder.devices import get_device
    from partfeeder.render.pull import plot_pull_model, plot_pull_plan

    dev = get_device("pull")
    pp = dev.design(example_part(), dev.parse_options()).raw
    plot_pull_model(pp.model, pp.functions, tmp_path / "m")
    plot_pull_plan(pp, tmp_path / "p")
    model, _plan = caught
    _check(model, units=("[mm]", "[°]"), legend=False)
    _check(_plan, legend=False)


def test_jaw3d_figures(caught, tmp_path):
    from partfeeder.devices import get_device
    from partfeeder.io.mesh import example_polyhedron
    from partfeeder.render.push3d import plot_jaw_plan, plot_resting_poses

    dev = get_device("jaw3d")
    plan = dev.design(example_polyhedron(), dev.parse_options()).raw
    plot_jaw_plan(plan, tmp_path / "j")
    plot_resting_poses(plan.model, tmp_path / "r")
    jaw, resting = caught
    _check(jaw, units=("x (mm)", "y (mm)", "z (mm)", "possible poses"))
    names = {t.get_text() for ax in jaw.axes if ax.get_legend() for t in
             ax.get_legend().get_texts()}
    assert "first: meets an unknown pose" in names  # the grey bar is explained
    _check(resting, legend=False)


@pytest.mark.slow
def test_plate_design_figure(caught, tmp_path):
    from partfeeder.devices import get_device
    from partfeeder.io.mesh import example_polyhedron
    from partfeeder.render.push3d import plot_plate_design

    dev = get_device("plates")
    design = dev.design(example_polyhedron(), dev.parse_options(physics=False)).raw
    plot_plate_design(design, tmp_path / "p")
    fig = caught[0]
    _check(fig, units=("x (mm)", "y (mm)", "z, up (mm)"))
    # one to-scale plan view per plate: its outline, and the part's footprint
    # after each fence, on axes in the part's units
    diam = float(np.ptp(np.asarray(design.model.part.hull_vertices), axis=0).max())
    views = [ax for ax in fig.axes if ax.get_title().startswith("plate ")]
    assert len(views) == len(design.plates)
    n_fences = sum(len(p.fences) for p in design.plates)
    assert sum(len(ax.patches) for ax in views) == len(views) + n_fences
    for ax in views:
        assert ax.get_xlabel() == "x (mm)"
        assert ax.get_aspect() == 1.0
    assert math.isfinite(diam)
