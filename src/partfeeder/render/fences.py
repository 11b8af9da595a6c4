"""Figures of fence layouts on a conveyor belt (spec Fig. 3.1) and of the
friction model check (docs/friction.md).

matplotlib is imported inside the functions (Agg backend); the figure
functions write ``base.png`` and ``base.svg`` and return both paths;
:func:`animate_traversal` writes an animated GIF with the Pillow writer.
Belt coordinates follow docs/formats.md (x across from the left rail, y along
the belt, upstream positive, belt moving towards -y), so the figures show the
belt as seen from above with the belt moving down the page.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.geometry.part import Part
from partfeeder.render._common import EDGE as _EDGE
from partfeeder.render._common import PART as _PART
from partfeeder.render._common import pyplot as _pyplot
from partfeeder.render._common import save as _save
from partfeeder.tolerance import DEFAULT_TOLERANCE

if TYPE_CHECKING:  # pragma: no cover
    from partfeeder.feeders.fences.layout import BeltLayout

__all__ = ["plot_layout", "animate_traversal", "plot_friction_check", "part_at_pose"]

TWO_PI = 2.0 * math.pi
_BELT = "#f1f3f5"
_RAIL = "#343a40"
_FENCE = "#495057"
_TIP = "#e8590c"
_PATH = "#2b8a3e"


def part_at_pose(part: Part, pose: Sequence[float]) -> NDArray[np.float64]:
    """The part's polygon in belt coordinates at ``pose = (x, y, angle)``:
    centre of mass at ``(x, y)``, part frame rotated by ``angle`` (ccw).

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> p = Part.from_vertices([[0, 0], [2, 0], [2, 2], [0, 2]])
    >>> part_at_pose(p, (10.0, 0.0, 0.0))[0].tolist()
    [9.0, -1.0]
    """
    x, y, a = (float(t) for t in pose)
    v = np.asarray(part.vertices) - np.asarray(part.center_of_mass)
    c, s = math.cos(a), math.sin(a)
    return v @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def _draw_belt(ax: Any, layout: BeltLayout, *, labels: bool = True) -> None:
    W, Lb = layout.belt_width, layout.belt_length
    ax.add_patch(_patch_rect(0, 0, W, Lb, _BELT))
    ax.plot([0, 0], [0, Lb], color=_RAIL, lw=2.0)
    ax.plot([W, W], [0, Lb], color=_RAIL, lw=2.0)
    f0 = layout.fences[0]
    ex0, ex1 = (0.0, layout.entry_width) if f0.side == "left" else (W - layout.entry_width, W)
    ax.add_patch(_patch_rect(ex0, layout.entry_y, ex1 - ex0, Lb - layout.entry_y, "#d3f9d8"))
    thick = layout.thickness
    for f in layout.fences:
        out = f.outline(thickness=thick, belt_width=W)
        ax.fill(out[:, 0], out[:, 1], color=_FENCE, lw=0, zorder=3)
        pts = np.asarray(f.points)
        ax.plot(pts[1:, 0], pts[1:, 1], color=_TIP, lw=1.6, zorder=4)
    if labels:
        for text, side, (mx, my) in _fence_labels(layout):
            # left labels inside the belt, clear of the axis' tick labels
            ax.annotate(text, (mx, my), xytext=(3 if side == "left" else 6, 2),
                        textcoords="offset points", fontsize=8, color=_RAIL, zorder=7)
    ax.set_xlim(-0.08 * W, 1.08 * W)
    ax.set_ylim(-0.02 * Lb, 1.02 * Lb)
    ax.set_aspect("equal")
    ax.set_xticks([0, W])
    ax.set_xticklabels(["0", f"{W:.0f}"])
    ax.tick_params(labelsize=7)


def _fence_labels(layout: BeltLayout,
                  gap: float = 0.03) -> list[tuple[str, str, tuple[float, float]]]:
    """The fence numbers to write at the mounts: numbers of fences mounted on
    the same rail less than ``gap`` belt lengths apart share one label
    ("3, 4"), so that no two labels overlap."""
    out: list[tuple[str, str, tuple[float, float]]] = []
    near = gap * layout.belt_length
    for k, f in enumerate(layout.fences):
        mx, my = (float(t) for t in f.mount)
        for j, (text, side, (x0, y0)) in enumerate(out):
            if side == f.side and abs(y0 - my) < near:
                out[j] = (f"{text}, {k + 1}", side, (x0, max(y0, my)))
                break
        else:
            out.append((f"{k + 1}", f.side, (mx, my)))
    return out


def _arrow_span(layout: BeltLayout) -> tuple[float, float]:
    """Where the belt-direction arrow goes beside the right rail, as fractions
    of the belt length: the highest span clear of the right rail's fence
    labels.

    >>> from types import SimpleNamespace as N
    >>> _arrow_span(N(belt_length=100.0, fences=[N(side="right", mount=(1, 81))]))
    (0.6, 0.72)
    """
    right = [float(f.mount[1]) / layout.belt_length for f in layout.fences
             if f.side == "right"]
    for top in (0.92, 0.72, 0.52, 0.32, 0.12):
        if all(not (top - 0.16 < y < top + 0.04) for y in right):
            return round(top - 0.12, 2), top
    return 0.80, 0.92


def _fixed_locator(length: float) -> Any:
    from matplotlib.ticker import FixedLocator

    step = 10 ** math.floor(math.log10(max(length, 1e-9) / 4))
    return FixedLocator(np.arange(0.0, length + step, step))  # type: ignore[arg-type]


def _patch_rect(x: float, y: float, w: float, h: float, color: str) -> Any:
    from matplotlib.patches import Rectangle

    return Rectangle((x, y), w, h, facecolor=color, edgecolor="none", zorder=0)


def _snapshots(poses: NDArray[np.float64], spacing: float, n_max: int = 40) -> list[int]:
    """Indices of poses spaced ``spacing`` apart along the path (first, last
    and where the rotation changes quickly included)."""
    d = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(poses[:, :2], axis=0).T))])
    idx = [0]
    for i in range(1, len(poses)):
        if d[i] - d[idx[-1]] >= spacing:
            idx.append(i)
    if idx[-1] != len(poses) - 1:
        idx.append(len(poses) - 1)
    if len(idx) > n_max:
        idx = [idx[int(j)] for j in np.linspace(0, len(idx) - 1, n_max)]
    return idx


def plot_layout(
    part: Part,
    layout: BeltLayout,
    traversals: Sequence[NDArray[np.float64]],
    base: str | Path,
    *,
    title: str | None = None,
) -> list[Path]:
    """Overhead view of a belt layout with the part's traversals (spec Fig. 3.1).

    Parameters
    ----------
    part : Part
    layout : BeltLayout
    traversals : sequence of (n, 3) arrays
        Poses ``(x, y, angle)`` of the part's centre of mass and rotation, one
        array per traversal (e.g. ``ConveyorRun.poses`` from
        :func:`partfeeder.physics.conveyor.simulate_layout`); one panel each.
        With none, the layout alone is drawn.
    base : path
        Output without suffix: ``base.png`` and ``base.svg`` are written.

    Returns
    -------
    list of Path
    """
    plt = _pyplot()
    n = max(1, len(traversals))
    W, Lb = layout.belt_width, layout.belt_length
    h = 7.0
    w = min(4.5, max(1.6, h * W / Lb * 1.25)) * n + 0.6
    fig, axes = plt.subplots(1, n, figsize=(w, h), squeeze=False)
    for k in range(n):
        ax = axes[0, k]
        _draw_belt(ax, layout, labels=True)
        if k < len(traversals):
            poses = np.asarray(traversals[k], dtype=np.float64)
            ax.plot(poses[:, 0], poses[:, 1], color=_PATH, lw=0.8, zorder=5)
            idx = _snapshots(poses, spacing=1.6 * layout.part_radius)
            for j, i in enumerate(idx):
                P = part_at_pose(part, poses[i])
                alpha = 0.35 + 0.65 * (j == 0 or j == len(idx) - 1)
                ax.fill(P[:, 0], P[:, 1], facecolor=_PART, edgecolor=_EDGE, lw=0.6,
                        alpha=alpha, zorder=6)
            a0 = math.degrees(poses[0, 2]) % 360
            ax.set_title(f"start rotated {a0:.0f}°", fontsize=9)
        if k == 0:
            ax.set_ylabel(f"y along the belt, upstream + ({part.units})", fontsize=8)
        ax.set_xlabel(f"x across the belt ({part.units})", fontsize=8)
        lo, hi = _arrow_span(layout)
        ax.annotate("", xy=(1.04 * W, lo * Lb), xytext=(1.04 * W, hi * Lb),
                    arrowprops={"arrowstyle": "->", "color": "#868e96"})
    sides = "".join("L" if f.side == "left" else "R" for f in layout.fences)
    head = title or (f"{part.name}: {len(layout.fences)} fences ({sides}) on a "
                     f"{W:.0f} x {Lb:.0f} {part.units} belt")
    if traversals and "pymunk" not in head:
        head += f" ({len(traversals)} pymunk traversals)"
    fig.suptitle(head, fontsize=10)
    fig.legend(handles=layout_legend_handles(bool(traversals)), loc="lower center",
               ncol=3, fontsize=7, frameon=False, bbox_to_anchor=(0.5, -0.01))
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return _save(fig, base)


def layout_legend_handles(traversals: bool = True) -> list[Any]:
    """Legend entries of a belt layout figure: rails, fences, their tractrix
    tips, the entry zone, the belt's motion and (with ``traversals``) the
    part and its path."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    h = [Line2D([], [], color=_RAIL, lw=2.0, label="belt rails"),
         Patch(facecolor=_FENCE, label="fence (numbered in order)"),
         Line2D([], [], color=_TIP, lw=1.6, label="curved fence tip"),
         Patch(facecolor="#d3f9d8", label="entry zone"),
         Line2D([], [], color="#868e96", marker=r"$\downarrow$", ls="none", markersize=9,
                label="belt moves down the page")]
    if traversals:
        h += [Patch(facecolor=_PART, edgecolor=_EDGE, label="part (pymunk snapshots)"),
              Line2D([], [], color=_PATH, lw=0.8, label="path of its centre of mass")]
    return h


def animate_traversal(
    part: Part,
    layout: BeltLayout,
    trajectory: NDArray[np.float64],
    path: str | Path,
    *,
    fps: int = 15,
    max_frames: int = 72,
    dpi: int = 72,
) -> Path:
    """An animated GIF of one traversal (matplotlib animation, Pillow writer).

    Parameters
    ----------
    trajectory : (n, 3) array
        Poses ``(x, y, angle)`` over time, evenly spaced in time (as in
        ``ConveyorRun.poses``).
    path : path
        The ``.gif`` file to write.
    """
    plt = _pyplot()
    from matplotlib.animation import PillowWriter

    poses = np.asarray(trajectory, dtype=np.float64)
    if poses.ndim != 2 or poses.shape[1] != 3 or len(poses) == 0:
        from partfeeder.errors import InvalidInput

        raise InvalidInput("a trajectory is an (n, 3) array of poses (x, y, angle)")
    idx = np.unique(np.linspace(0, len(poses) - 1, min(max_frames, len(poses))).astype(int))
    W = layout.belt_width
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(8.0, 6.0),
                                   gridspec_kw={"width_ratios": [1.0, 2.2]})
    _draw_belt(ax0, layout)
    ax0.set_title("whole belt", fontsize=9)
    _draw_belt(ax1, layout, labels=False)
    half = 0.5 * max(W * 1.15, 6 * layout.part_radius)
    ax1.set_title(f"{part.name}: following the part (belt moves down)", fontsize=9)
    # fixed ticks: re-locating them for every frame's limits costs most of the time
    ax1.set_xticks([0, W])
    ax1.yaxis.set_major_locator(_fixed_locator(layout.belt_length))
    P0 = part_at_pose(part, poses[0])
    (trace,) = ax1.plot([], [], color=_PATH, lw=1.0, zorder=5)
    poly = ax1.fill(P0[:, 0], P0[:, 1], facecolor=_PART, edgecolor=_EDGE, lw=1.0, zorder=6)[0]
    (dot,) = ax0.plot([], [], "o", color=_EDGE, ms=4, zorder=7)
    cx = 0.5 * W

    def frame(j: int) -> tuple[Any, ...]:
        i = int(idx[j])
        poly.set_xy(part_at_pose(part, poses[i]))
        trace.set_data(poses[: i + 1, 0], poses[: i + 1, 1])
        dot.set_data([poses[i, 0]], [poses[i, 1]])
        ax1.set_xlim(cx - half, cx + half)
        ax1.set_ylim(poses[i, 1] - 1.2 * half, poses[i, 1] + 1.2 * half)
        return poly, trace, dot

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    # the Pillow writer of matplotlib.animation, fed frame by frame (one draw
    # per frame; FuncAnimation.save would draw each frame twice)
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(p), dpi):
        for j in range(len(idx)):
            frame(j)
            writer.grab_frame()
    plt.close(fig)
    return p


def plot_friction_check(
    part: Part,
    mu: float,
    measured: Sequence[tuple[str, float, float]],
    base: str | Path,
) -> list[Path]:
    """The friction model against physics: Mason's rule on a left and a right
    fence, and the three push functions with pymunk results on top.

    Parameters
    ----------
    part : Part
    mu : float
        Part-fence friction coefficient.
    measured : sequence of (side, initial contact direction, final edge)
        pymunk results (:func:`partfeeder.physics.conveyor.slide_along_fence`).
    base : path
    """
    from partfeeder.mechanics.push import push_function

    plt = _pyplot()
    phi = math.atan(mu)
    fig = plt.figure(figsize=(12.5, 4.6))
    gs = fig.add_gridspec(1, 3, width_ratios=[1, 1, 1.5])
    # (a), (b): a vertex in contact with a fence of angle -/+45 degrees
    for k, side in enumerate(("left", "right")):
        ax = fig.add_subplot(gs[0, k])
        theta = -math.pi / 4 if side == "left" else math.pi / 4
        t = np.array([math.cos(theta), math.sin(theta)]) * (1 if side == "left" else -1)
        n = np.array([-math.sin(theta), math.cos(theta)])
        ax.plot([-1.3 * t[0], 1.3 * t[0]], [-1.3 * t[1], 1.3 * t[1]], color=_FENCE, lw=3)
        rays = {
            "push (belt frame: +y)": (math.pi / 2, "#868e96", "-"),
            "normal n": (math.pi / 2 + theta, "#1c7ed6", "-"),
            "cone edge n+φ": (math.pi / 2 + theta + phi, "#f08c00", "--"),
            "cone edge n-φ": (math.pi / 2 + theta - phi, "#f08c00", "--"),
        }
        for name, (ang, col, ls) in rays.items():
            e = np.array([math.cos(ang), math.sin(ang)]) * 1.5
            ax.annotate("", xy=e, xytext=(0, 0),
                        arrowprops={"arrowstyle": "->", "color": col, "ls": ls, "lw": 1.4})
            ha = "left" if e[0] > 0.05 else "right" if e[0] < -0.05 else "center"
            ax.text(*(e * 1.06), name, fontsize=7, color=col, ha=ha)
        sep = math.pi / 2 + theta + (phi if side == "left" else -phi)
        e = np.array([math.cos(sep), math.sin(sep)]) * 1.5
        ax.plot([0, e[0]], [0, e[1]], color="#c92a2a", lw=3.0, alpha=0.5, zorder=1)
        # Mason's regions I-IV, left to right, between the fence and the rays
        # the fence's left arm points along -(cos theta, sin theta) on both sides
        fence_left = math.atan2(-math.sin(theta), -math.cos(theta)) % (2 * math.pi)
        fence_right = fence_left - math.pi
        bounds = sorted([math.pi / 2, math.pi / 2 + theta + phi, math.pi / 2 + theta - phi],
                        reverse=True)
        edges = [fence_left, *bounds, fence_right]
        for j in range(4):
            mid = 0.5 * (edges[j] + edges[j + 1])
            ax.text(0.62 * math.cos(mid), 0.62 * math.sin(mid), "I II III IV".split()[j],
                    fontsize=8, ha="center", va="center", color="#495057", style="italic")
        sgn = "+" if side == "left" else "-"
        ax.text(0.0, -1.3, f"II|III separator (thick red): n {sgn} arctan μ, the cone edge\n"
                f"next to the push direction; push_function offset {sgn}"
                f"{math.degrees(phi):.1f}°", fontsize=8, color="#c92a2a", ha="center")
        ax.annotate("", xy=0.9 * t, xytext=0.35 * t,
                    arrowprops={"arrowstyle": "->", "color": _PATH, "lw": 1.6})
        ax.text(*(0.6 * t - 0.22 * n), "part slides", fontsize=7, color=_PATH,
                ha="center", rotation=math.degrees(math.atan2(t[1], t[0])) % 180 - 180 * (
                    math.degrees(math.atan2(t[1], t[0])) % 180 > 90))
        ax.set_title(f"({'ab'[k]}) {side} fence, μ = {mu:g}", fontsize=9)
        ax.set_xlim(-1.8, 1.8)
        ax.set_ylim(-1.45, 1.8)
        ax.set_aspect("equal")
        ax.axis("off")
    # (c): push functions
    ax = fig.add_subplot(gs[0, 2])
    x = np.linspace(0, TWO_PI, 2000, endpoint=False)
    styles = [("frictionless", 0.0, "#adb5bd", 3.0), ("left fence", phi, "#1c7ed6", 1.6),
              ("right fence", -phi, "#e8590c", 1.6)]
    for name, off, col, lw in styles:
        f = push_function(part, offset=off)
        y = np.asarray(f(x))
        y = np.where(np.abs(np.diff(y, prepend=y[0])) > DEFAULT_TOLERANCE.length, np.nan, y)
        ax.plot(np.degrees(x), np.degrees(y), color=col, lw=lw, label=f"model: {name}")
    for side, p0, fin in measured:
        col = "#1c7ed6" if side == "left" else "#e8590c"
        ax.plot(math.degrees(p0 % TWO_PI), math.degrees(fin % TWO_PI), "o", ms=6,
                mfc="none", mec=col, mew=1.5)
    ax.plot([], [], "o", mfc="none", mec="k", label="pymunk (colour: side)")
    ax.set_xlim(0, 360)
    ax.set_ylim(-5, 365)
    ax.set_xticks(range(0, 361, 60))
    ax.set_yticks(range(0, 361, 60))
    ax.set_xlabel("initial contact direction (°, part frame)", fontsize=8)
    ax.set_ylabel("final contact direction (°)", fontsize=8)
    ax.set_title(f"(c) push functions of '{part.name}' and physics, μ = {mu:g}", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, base)
