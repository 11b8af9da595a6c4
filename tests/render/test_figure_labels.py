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


@pytest.fixture
def caught_validation(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """The figures :func:`partfeeder.render.validation.plot_validation` saves."""
    import matplotlib.pyplot as plt

    figs: list[Any] = []
    monkeypatch.setattr(plt.Figure, "savefig", lambda fig, *a, **k: figs.append(fig)
                        if fig not in figs else None)
    return figs


def _legend_names(fig: Any) -> set[str]:
    legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend())]
    return {t.get_text() for lg in legends for t in lg.get_texts()}


def _scale_bar(fig: Any) -> str:
    """The text of the figure's scale bar (a length and its unit)."""
    import re

    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    found = [t for t in texts if re.fullmatch(r"\d+(\.\d+)? [a-z]+", t)]
    assert found, f"no scale bar in {texts}"
    return found[0]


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
    _check(plan)  # pictures of the part: a legend of its marks, no axes
    assert {"part", "centre of mass", "jaw (pushes up)"} <= _legend_names(plan)
    assert _scale_bar(plan).endswith(" mm")
    assert "degrees" in _title(plan)  # what the number under each drawing is


def test_squeeze_figures(caught, tmp_path):
    from partfeeder.feeders.gripper import plan_grasp
    from partfeeder.render.squeeze import plot_grasp_plan, plot_squeeze_function

    part = example_part()
    plot_squeeze_function(part, tmp_path / "f")
    plot_grasp_plan(plan_grasp(part, "squeeze"), tmp_path / "p")
    fn, plan = caught
    _check(fn, units=("[mm]", "direction"))
    _check(plan)
    assert {"part", "centre of mass", "jaws 1 and 2"} <= _legend_names(plan)
    assert _scale_bar(plan).endswith(" mm")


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

    for kind in ("gap", "canyon"):
        d = get_device("trap").design(example_part(), kind=kind)
        plot_trap_design(d.raw, tmp_path / kind)
    for fig in caught:
        _check(fig, units=("x along track (mm)", "y from the railing (mm)"))
        assert {"track", "cut-out of the trap", "railing", "centre of mass: fed"} <= \
            _legend_names(fig)
        title = _title(fig)
        assert "mm" in fig._suptitle.get_text()  # the trap's parameters with their unit
        assert "e-" not in title and "e+" not in title  # no 8.13e-16 for 0


def test_pull_figures(caught, tmp_path):
    from partfeeder.devices import get_device
    from partfeeder.render.pull import plot_pull_model, plot_pull_plan

    dev = get_device("pull")
    pp = dev.design(example_part(), dev.parse_options()).raw
    plot_pull_model(pp.model, pp.functions, tmp_path / "m")
    plot_pull_plan(pp, tmp_path / "p")
    model, plan = caught
    _check(model, units=("[mm]", "[°]", "x, part frame (mm)"))
    assert {"centre of mass", "stable vertex v_i", "unstable contact"} <= _legend_names(model)
    _check(plan, units=("x, part frame (mm)", "y, world frame (mm)"))
    assert {"finger: straight move", "finger: slide along the rim", "part before the pull",
            "part after the pull"} <= _legend_names(plan)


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
    _check(resting, units=("x (mm)", "y (mm)", "z (mm)"))
    assert {"part", "resting facet", "primary plane z = 0"} <= _legend_names(resting)


def test_fence_labels_do_not_overlap():
    """Fences mounted close together on one rail share one label ("3, 4")."""
    from types import SimpleNamespace

    from partfeeder.render.fences import _fence_labels

    def fence(side: str, y: float) -> SimpleNamespace:
        return SimpleNamespace(side=side, mount=(0.0 if side == "left" else 800.0, y))

    lay = SimpleNamespace(belt_length=2000.0, fences=[
        fence("right", 1900), fence("right", 1600), fence("right", 1230), fence("right", 1205),
        fence("left", 1210)])
    labels = [(t, side) for t, side, _ in _fence_labels(lay)]
    assert labels == [("1", "right"), ("2", "right"), ("3, 4", "right"), ("5", "left")]


def test_validation_figure(caught_validation, tmp_path):
    from partfeeder.devices import get_device
    from partfeeder.render.validation import plot_validation
    from partfeeder.validation.report import validate_design
    from partfeeder.validation.tolerance import ToleranceSpec

    dev = get_device("push")
    data = dev.design(example_part(), dev.parse_options()).to_json()
    rep = validate_design(data, trials=20, seed=0, spec=ToleranceSpec.parse("default"),
                          robust=True, robust_extra=1)
    plot_validation(rep, tmp_path / "v")
    fig = caught_validation[0]
    _check(fig, units=("success probability (%)", "margin (°)",
                       "largest action error in the instance (°)"))
    title = fig._suptitle.get_text()
    assert "push plan" in title and "tolerances" in title and "physics" not in title
    assert "partfeeder/" not in title  # no schema ids for people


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
