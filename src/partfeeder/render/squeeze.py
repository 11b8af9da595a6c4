"""Figures of diameter, squeeze and push-grasp functions and of grasp plans
(Goldberg 1993; the analogues of spec Figs. 2.4 and 2.5 for a gripper).

matplotlib is imported inside the functions (Agg backend); each function
writes ``base.png`` and ``base.svg`` and returns both paths.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.geometry.part import Part
from partfeeder.render._common import EDGE as _EDGE
from partfeeder.render._common import PART as _PART
from partfeeder.render._common import STABLE as _STABLE
from partfeeder.render._common import UNSTABLE as _UNSTABLE
from partfeeder.render._common import deg_axis as _deg_axis
from partfeeder.render._common import pyplot as _pyplot
from partfeeder.render._common import save as _save
from partfeeder.render._common import scale_bar as _scale_bar
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance

if TYPE_CHECKING:  # pragma: no cover
    from partfeeder.feeders.gripper import GripperPlan
    from partfeeder.mechanics.squeeze import StepMap

__all__ = ["plot_squeeze_function", "plot_grasp_plan", "part_in_gripper_frame"]

TWO_PI = 2.0 * math.pi
_JAW = "#495057"
_PUSH = "#e8590c"


def part_in_gripper_frame(
    part: Part, theta: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Polygon and centre of mass rotated so that jaw 1 (contact direction
    ``theta`` in the part frame) lies below the part and pushes along +y.

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> r = Part.from_vertices([[0, 0], [3, 0], [3, 1], [0, 1]])
    >>> v, c = part_in_gripper_frame(r, 0.0)   # jaw 1 pushes along +x of the part
    >>> round(float(np.ptp(v[:, 1])), 6)       # the gripper opening is the part's x extent
    3.0
    """
    a = math.pi / 2 - theta
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    return np.asarray(part.vertices) @ R.T, R @ np.asarray(part.center_of_mass)


def _step_plot(ax: Any, H: StepMap, color: str, label: str) -> None:
    """Draw a step map on [0, 2*pi) in degrees: horizontal step segments with
    open ends, and the boundary values as points."""
    C = H.circumference
    N = H.n_steps
    for k in (-1, 0, 1):
        for j in range(N):
            lo = float(H.lower[j]) + k * C
            hi = float(H.upper[j]) + k * C
            if hi <= 0 or lo >= TWO_PI:
                continue
            v = float(np.mod(H.value[j], TWO_PI))
            a, b = max(lo, 0.0), min(hi, TWO_PI)
            ax.plot(np.degrees([a, b]), [math.degrees(v)] * 2, color=color, lw=2.2,
                    label=label if (k == 0 and j == 0) else None)
            if 0 < lo < TWO_PI:
                ax.plot([math.degrees(lo)], [math.degrees(lo % TWO_PI)], "o", ms=3,
                        color=_UNSTABLE,
                        label="step boundary (unstable)" if (k == 0 and j == 1) else None)
    ax.plot([0, 360], [0, 360], color="#adb5bd", lw=0.8, ls=":", label="no change")
    _deg_axis(ax, "x")
    _deg_axis(ax, "y")
    ax.legend(fontsize=7, loc="upper left")


def _draw_part(ax: Any, part: Part, theta: float, pushing: bool = False) -> None:
    v, c = part_in_gripper_frame(part, theta)
    ax.fill(v[:, 0], v[:, 1], color=_PART, ec=_EDGE, lw=1.2)
    ax.plot([c[0]], [c[1]], "+", color="k", ms=7, mew=1.5)
    y0, y1 = float(v[:, 1].min()), float(v[:, 1].max())
    x0, x1 = float(v[:, 0].min()), float(v[:, 0].max())
    pad = 0.25 * max(x1 - x0, y1 - y0)
    ax.plot([x0 - pad, x1 + pad], [y0, y0], color=_PUSH if pushing else _JAW, lw=4,
            solid_capstyle="butt")
    ax.plot([x0 - pad, x1 + pad], [y1, y1], color=_JAW, lw=4, solid_capstyle="butt")
    ax.text(x1 + pad, y0, " 1", va="center", fontsize=7)
    ax.text(x1 + pad, y1, " 2", va="center", fontsize=7)
    ax.set_aspect("equal")
    ax.axis("off")


def plot_squeeze_function(part: Part, base: str | Path,
                          tol: Tolerance = DEFAULT_TOLERANCE) -> list[Path]:
    """Four panels: the part between the jaws in its widest-basin squeeze
    orientation, the diameter function with its minima (stable) and maxima
    (step boundaries), the squeeze function and the push-grasp function, all
    over jaw-1 contact directions in [0°, 360°).  Returns the PNG and SVG
    paths."""
    from partfeeder.geometry.radius import diameter_function
    from partfeeder.mechanics.squeeze import (
        StepMap,
        on_full_circle,
        push_grasp_function,
        squeeze_function,
    )

    plt = _pyplot()
    S = squeeze_function(part, tol)
    S2 = on_full_circle(S)
    H = push_grasp_function(part, tol)
    fig, axs = plt.subplots(2, 2, figsize=(11, 8.2))
    j = int(np.argmax(np.asarray(S.upper) - np.asarray(S.lower)))
    _draw_part(axs[0, 0], part, float(S.stable[j]))
    axs[0, 0].set_title(f"{part.name}: squeezed at {math.degrees(S.stable[j]):.1f}° "
                        f"(widest basin)", fontsize=10)
    th = np.linspace(0, TWO_PI, 2001)
    d = diameter_function(part, th)
    ax = axs[0, 1]
    ax.plot(np.degrees(th), d, color=_EDGE, lw=1.6)
    smin = np.asarray(S2.stable)
    smax = S2.unstable
    ax.plot(np.degrees(smin), diameter_function(part, smin), "o", color=_STABLE,
            label="minimum: stable squeeze")
    ax.plot(np.degrees(smax), diameter_function(part, smax), "v", color=_UNSTABLE,
            label="maximum: step boundary")
    _deg_axis(ax, "x")
    ax.set_ylabel(f"jaw opening d(θ) [{part.units}]")
    ax.set_xlabel("jaw-1 contact direction θ")
    ax.set_title("diameter function (period 180°)", fontsize=10)
    ax.legend(fontsize=8, loc="lower center")
    ax.grid(alpha=0.3)
    ax = axs[1, 0]
    _step_plot(ax, StepMap.from_step_function(S2), _STABLE, "squeeze function")
    ax.set_xlabel("initial jaw-1 contact direction")
    ax.set_ylabel("jaw-1 contact direction after squeezing")
    ax.set_title(f"squeeze function (period {math.degrees(S.period(tol)):.1f}°)", fontsize=10)
    ax.grid(alpha=0.3)
    ax = axs[1, 1]
    _step_plot(ax, H, _PUSH, "push-grasp function")
    ax.set_xlabel("initial jaw-1 contact direction (pushing jaw)")
    ax.set_ylabel("jaw-1 contact direction after the push-grasp")
    ax.set_title(f"push-grasp function S∘P (period "
                 f"{math.degrees(H.circumference / H.symmetry_order(tol)):.1f}°)", fontsize=10)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, base)


def plot_grasp_plan(gp: GripperPlan, base: str | Path, n_traces: int = 3,
                    tol: Tolerance = DEFAULT_TOLERANCE) -> list[Path]:
    """Traversals of a squeeze or push-grasp plan from ``n_traces`` initial
    orientations in different basins (like spec Fig. 2.5): one row per
    initial orientation, one column per action, the part drawn in the gripper
    frame after each action (jaw 1 below; orange when it pushes first).
    Returns the PNG and SVG paths."""
    from partfeeder.simulation.squeeze import simulate_push_grasp, simulate_squeeze

    plt = _pyplot()
    act = simulate_squeeze if gp.kind == "squeeze" else simulate_push_grasp
    b = np.sort(np.asarray(gp.basin_boundaries))
    mids = 0.5 * (b + np.append(b[1:], b[0] + TWO_PI))
    pick = mids[np.linspace(0, len(mids) - 1, min(n_traces, len(mids))).round().astype(int)]
    cols = gp.plan.length + 1
    fig, axs = plt.subplots(len(pick), cols, figsize=(2.3 * cols, 2.3 * len(pick)),
                            squeeze=False)
    for r, phi0 in enumerate(pick):
        o = float(phi0)
        _draw_part(axs[r, 0], gp.part, o)
        axs[r, 0].set_title(f"start {math.degrees(o % TWO_PI):.0f}°", fontsize=8)
        o = act(gp.part, o, tol)
        for k in range(gp.plan.length):
            if k > 0:
                a = gp.reorientations[k - 1]
                o = act(gp.part, o + a, tol)
                head = f"rotate {math.degrees(a):+.1f}°, {gp.kind}"
            else:
                head = f"{gp.kind} 1"
            _draw_part(axs[r, k + 1], gp.part, o, pushing=gp.kind == "push-grasp")
            axs[r, k + 1].set_title(f"{head}\n→ {math.degrees(o % TWO_PI):.1f}°", fontsize=8)
    fig.suptitle(f"{gp.kind} plan for {gp.part.name!r}: {gp.plan.length} actions, final "
                 f"{math.degrees(gp.final_orientation):.1f}° (mod {math.degrees(gp.period):.0f}°)"
                 "\none row per start; angles: jaw-1 contact direction (degrees)", fontsize=10)
    ax = axs[-1, 0]
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    _scale_bar(ax, x1 - x0, gp.part.units, x0, y0 - 0.12 * (y1 - y0))  # below jaw 1
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Patch(fc=_PART, ec=_EDGE, label="part"),
               Line2D([], [], ls="", marker="+", color="k", ms=7, mew=1.5,
                      label="centre of mass"),
               Line2D([], [], color=_JAW, lw=4, label="jaws 1 and 2")]
    if gp.kind == "push-grasp":
        handles.append(Line2D([], [], color=_PUSH, lw=4, label="jaw 1 pushes first"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8,
               frameon=False)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return _save(fig, base)
