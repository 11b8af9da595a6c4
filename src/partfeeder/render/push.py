"""Figures of push functions and push plans (spec Figs. 2.4 and 2.5).

matplotlib is imported inside the functions (Agg backend); each function
writes ``base.png`` and ``base.svg`` and returns both paths.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from partfeeder.geometry.part import Part
from partfeeder.mechanics.steps import StepFunction
from partfeeder.render._common import EDGE as _EDGE
from partfeeder.render._common import PART as _PART
from partfeeder.render._common import STABLE as _STABLE
from partfeeder.render._common import UNSTABLE as _UNSTABLE
from partfeeder.render._common import deg_axis as _deg_axis
from partfeeder.render._common import pyplot as _pyplot
from partfeeder.render._common import save as _save
from partfeeder.render._common import scale_bar as _scale_bar

if TYPE_CHECKING:  # pragma: no cover
    from partfeeder.feeders.jaw import PushPlan

__all__ = ["plot_push_function", "plot_push_plan", "part_in_jaw_frame"]

TWO_PI = 2.0 * math.pi
_JAW = "#495057"


def part_in_jaw_frame(part: Part, phi: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The part's polygon and centre of mass drawn against a horizontal jaw.

    The part is rotated so that the contact direction ``phi`` (part frame,
    docs/formats.md) points up (+y, the jaw's push direction) and translated so
    that it rests on the jaw line ``y = 0`` with its centre of mass at
    ``x = 0``.

    Examples
    --------
    >>> sq = Part.from_vertices([[0, 0], [2, 0], [2, 2], [0, 2]])
    >>> v, c = part_in_jaw_frame(sq, math.pi / 2)
    >>> float(v[:, 1].min()), c.tolist()
    (0.0, [0.0, 1.0])
    """
    rot = math.pi / 2 - phi
    cs, sn = math.cos(rot), math.sin(rot)
    R = np.array([[cs, -sn], [sn, cs]])
    v = np.asarray(part.vertices) @ R.T
    c = R @ np.asarray(part.center_of_mass)
    shift = np.array([-c[0], -float(v[:, 1].min())])
    return v + shift, c + shift


def plot_push_function(part: Part, f: StepFunction, base: str | Path) -> list[Path]:
    """Draw a part, its radius function and its push function (spec Fig. 2.4).

    Left: the part (shaded), its convex hull (dashed) and centre of mass.
    Right, top: the radius function ``delta(phi)`` with its minima (stable
    orientations, filled) and maxima (unstable equilibria, open).  Right,
    bottom: the push function as steps, stable fixed points filled, unstable
    (isolated) fixed points open.  Angles are contact directions in degrees
    (docs/formats.md).

    Parameters
    ----------
    part : Part
    f : StepFunction
        Its push function (:func:`partfeeder.mechanics.push.push_function`).
    base : path
        Output path without suffix: writes ``base.png`` and ``base.svg``.

    Returns
    -------
    list of Path
        The PNG and SVG files.
    """
    from partfeeder.geometry.radius import radius_function

    plt = _pyplot()
    fig = plt.figure(figsize=(11, 5.2))
    gs = fig.add_gridspec(2, 2, width_ratios=[1, 1.6], hspace=0.35, wspace=0.22)
    ax_p = fig.add_subplot(gs[:, 0])
    ax_r = fig.add_subplot(gs[0, 1])
    ax_f = fig.add_subplot(gs[1, 1], sharex=ax_r)

    # the part
    v = np.asarray(part.vertices)
    h = np.asarray(part.hull)
    c = np.asarray(part.center_of_mass)
    ax_p.fill(v[:, 0], v[:, 1], color=_PART, ec=_EDGE, lw=1.2, zorder=1, label="part")
    hh = np.vstack([h, h[:1]])
    ax_p.plot(hh[:, 0], hh[:, 1], "--", color=_JAW, lw=0.9, zorder=2, label="convex hull")
    ax_p.plot(*c, "o", color="black", ms=6, zorder=4, label="centre of mass")
    # the stable orientations: perpendicular from c to the resting edge
    d = radius_function(part, np.asarray(f.stable))
    from matplotlib.collections import LineCollection

    sv = np.asarray(f.stable)
    feet = c - d[:, None] * np.c_[np.cos(sv), np.sin(sv)]
    segs = np.stack([np.broadcast_to(c, feet.shape), feet], axis=1)
    ax_p.add_collection(LineCollection(segs, colors=_STABLE, linewidths=0.9, zorder=3))  # type: ignore[arg-type]
    ax_p.plot([], [], color=_STABLE, lw=0.9, label="to stable edges")
    ax_p.set_aspect("equal")
    ax_p.set_title(f"{part.name}: {part.n} vertices, hull {len(h)}", fontsize=10)
    ax_p.set_xlabel(f"x [{part.units}]")
    ax_p.set_ylabel(f"y [{part.units}]")
    ax_p.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=8,
                frameon=False)

    # the radius function
    phi = np.linspace(0.0, TWO_PI, 2000)
    ax_r.plot(np.degrees(phi), radius_function(part, phi), color=_EDGE, lw=1.2)
    uns = np.asarray(f.unstable)
    ax_r.plot(np.degrees(np.asarray(f.stable)), d, "o", color=_STABLE, ms=5,
              label="minimum: stable")
    ax_r.plot(np.degrees(uns), radius_function(part, uns), "o", mfc="white", color=_UNSTABLE,
              ms=5, label="maximum: unstable")
    for ax in (ax_r, ax_f):  # one collection each: fine for thousands of equilibria
        ax.vlines(np.degrees(uns), 0, 1, transform=ax.get_xaxis_transform(), colors=_UNSTABLE,
                  linewidths=0.5, linestyles=":")
    ax_r.set_ylabel(f"radius δ(φ) [{part.units}]")
    ax_r.set_title("radius function", fontsize=10)
    ax_r.legend(fontsize=8, loc="best")
    plt.setp(ax_r.get_xticklabels(), visible=False)

    # the push function as steps (a step may wrap around 0)
    steps = []
    for s, lo, up in zip(np.asarray(f.stable), np.asarray(f.lower), np.asarray(f.upper),
                         strict=True):
        y = math.degrees(s)
        for shift in (-TWO_PI, 0.0, TWO_PI):
            a, b = max(lo + shift, 0.0), min(up + shift, TWO_PI)
            if a < b:
                steps.append([(math.degrees(a), y), (math.degrees(b), y)])
    ax_f.add_collection(LineCollection(steps, colors=_STABLE, linewidths=2.2,
                                       capstyle="butt"))
    ax_f.plot([0, 360], [0, 360], color=_JAW, lw=0.5, ls="--")
    ax_f.plot(np.degrees(np.asarray(f.stable)), np.degrees(np.asarray(f.stable)), "o",
              color=_STABLE, ms=5, label="stable equilibrium")
    ax_f.plot(np.degrees(uns), np.degrees(uns), "o", mfc="white", color=_UNSTABLE, ms=5,
              label="unstable equilibrium")
    _deg_axis(ax_f, "x")
    _deg_axis(ax_f, "y")
    ax_f.set_ylim(-10, 370)  # a step at 0° stays visible
    ax_f.set_xlabel("contact direction φ before the push")
    ax_f.set_ylabel("after the push")
    period = f.period()
    sym = "" if f.symmetry_order() == 1 else f", period {math.degrees(period):.1f}°"
    ax_f.set_title(f"push function: {f.n_stable} stable orientations{sym}", fontsize=10)
    ax_f.legend(fontsize=8, loc="upper left")
    return _save(fig, base)


def _initial_rows(f: StepFunction, rows: int) -> list[float]:
    """Up to ``rows`` initial contact directions, one per step (middle of the
    step), spread over the steps."""
    mids = 0.5 * (np.asarray(f.lower) + np.asarray(f.upper))
    idx = np.unique(np.linspace(0, f.n_stable - 1, min(rows, f.n_stable)).round().astype(int))
    return [float(np.mod(mids[i], TWO_PI)) for i in idx]


def plot_push_plan(
    part: Part, push_plan: PushPlan, base: str | Path, rows: int = 6, max_columns: int = 10
) -> list[Path]:
    """Draw a push plan's traversal from several initial orientations (spec Fig. 2.5).

    One row per initial orientation (the middle of up to ``rows`` steps of the
    push function); the first column shows the part as the first push meets
    it, every further column the part lying against the jaw (the grey line,
    pushing up) after that push, simulated exactly
    (:func:`partfeeder.simulation.push.simulate_push`).  The label under
    each drawing is the contact direction; the final column is green where the
    part ends in the plan's final orientation (up to the period).

    Parameters
    ----------
    part : Part
    push_plan : PushPlan
        From :func:`partfeeder.feeders.jaw.plan_push`.
    base : path
        Output path without suffix: writes ``base.png`` and ``base.svg``.
    rows : int
        Largest number of initial orientations drawn.
    max_columns : int
        Longer plans show the first and the last pushes only (the title says
        how many are left out).

    Returns
    -------
    list of Path
        The PNG and SVG files.
    """
    from partfeeder.simulation.push import simulate_push
    from partfeeder.tolerance import DEFAULT_TOLERANCE

    plt = _pyplot()
    reo = push_plan.reorientations
    k = len(reo) + 1
    starts = _initial_rows(push_plan.function, rows)
    # column j shows the part after push j (j = 0: as the first push meets it)
    shown = list(range(k + 1))
    max_columns = max(int(max_columns), 3)
    if len(shown) > max_columns:
        head = max_columns // 2
        shown = shown[:head] + shown[-(max_columns - head):]
    cols = len(shown)
    size = 1.55
    fig, axes = plt.subplots(len(starts), cols, squeeze=False,
                             figsize=(size * cols + 0.6, size * len(starts) + 0.9))
    R = part.scale
    final = push_plan.final_orientation
    period = push_plan.period
    for r, phi0 in enumerate(starts):
        seq = [phi0]
        o = simulate_push(part, phi0)
        seq.append(o)
        for a in reo:
            o = simulate_push(part, o + a)
            seq.append(o)
        for col, j in enumerate(shown):
            phi = seq[j]
            ax = axes[r][col]
            v, c = part_in_jaw_frame(part, phi)
            done = j == k
            ok = done and abs(math.remainder(phi - final, period)) <= DEFAULT_TOLERANCE.margin
            face = "#b2f2bb" if ok else ("#ffc9c9" if done else _PART)
            ax.fill(v[:, 0], v[:, 1], color=face, ec=_EDGE, lw=0.8)
            ax.plot(*c, "o", color="black", ms=2.5)
            ax.axhline(0.0, color=_JAW, lw=2.0)
            ax.set_xlim(-1.25 * R, 1.25 * R)
            ax.set_ylim(-0.25 * R, 2.25 * R)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            for sp in ax.spines.values():
                sp.set_visible(False)
            ax.set_xlabel(f"{math.degrees(phi % TWO_PI):.1f}°", fontsize=7, labelpad=1)
            if r == 0:
                if j == 0:
                    title = "first push\nmeets it at"
                elif j == 1:
                    title = "after push 1"
                else:
                    title = f"reorient {math.degrees(reo[j - 2]):+.1f}°,\nafter push {j}"
                if col > 0 and shown[col - 1] != j - 1:
                    title = f"(pushes {shown[col - 1] + 1}–{j - 1} not shown)\n" + title
                ax.set_title(title, fontsize=7.5)
    sym = "" if not push_plan.symmetric else f" (up to the period {math.degrees(period):.1f}°)"
    fig.suptitle(f"{part.name}: {k}-push plan; every start ends in "
                 f"{math.degrees(final):.1f}°{sym}\none row per start; under each drawing: the "
                 "contact direction (jaw frame, degrees)", fontsize=9.5)
    _scale_bar(axes[0][0], 2 * R, part.units, -1.2 * R, 1.95 * R)
    _storyboard_legend(fig, [("jaw (pushes up)", _JAW)])
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    return _save(fig, base)


def _storyboard_legend(fig: object, lines: list[tuple[str, str]]) -> None:
    """The legend of a plan's storyboard (this module and
    :mod:`partfeeder.render.squeeze`): the part, its centre of mass, the
    jaws (``lines``: label and colour) and the colour of a finished run."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Patch(fc=_PART, ec=_EDGE, label="part"),
               Patch(fc="#b2f2bb", ec=_EDGE, label="after the last action: final orientation"),
               Line2D([], [], ls="", marker="o", color="black", ms=3, label="centre of mass"),
               *(Line2D([], [], color=c, lw=3, label=t) for t, c in lines)]
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 4),  # type: ignore[attr-defined]
               fontsize=7, frameon=False)
