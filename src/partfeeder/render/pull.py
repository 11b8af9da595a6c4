"""Figures for the inside-out pulling finger (spec 4.1, Figs. 4.3-4.5).

matplotlib is imported inside the functions (Agg backend); every function
writes ``<stem>.png`` and ``<stem>.svg`` and returns both paths.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from partfeeder.mechanics.pull import PullFunction, PullModel, rim_distance
from partfeeder.render._common import pyplot as _plt
from partfeeder.render._common import save as _save

__all__ = ["plot_pull_model", "plot_pull_plan", "finger_path"]

TWO_PI = 2.0 * math.pi


def _colors(m: int) -> list[Any]:
    import matplotlib

    cmap = matplotlib.colormaps["tab10" if m <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(m)]


def _rim_polyline(model: PullModel, t0: float, t1: float) -> NDArray[np.float64]:
    """Rim points from coordinate ``t0`` to ``t1`` (either direction, ``|t1 - t0| <= 1``)."""
    arc = np.asarray(model.arc)
    lo, hi = min(t0, t1), max(t0, t1)
    ks = [float(a + w) for w in (-1, 0, 1) for a in arc[:-1] if lo < a + w < hi]
    ts = np.array(sorted([lo, hi, *ks]))
    if t1 < t0:
        ts = ts[::-1]
    return model.point_at(ts)


def _edge_of(model: PullModel, t: float) -> tuple[int, float]:
    """Edge and edge parameter of rim coordinate ``t`` (any lift)."""
    tt = t % 1.0
    k = int(np.clip(np.searchsorted(model.arc, tt, side="right") - 1, 0, model.n - 1))
    return k, float((tt - model.arc[k]) / (model.arc[k + 1] - model.arc[k]))


def finger_path(model: PullModel, state: int, theta: float) -> tuple[list[Any], int]:
    """The finger's path for one pull from stable vertex ``state`` in
    direction ``theta``: a list of ``("free", (2, 2) array)`` straight moves
    and ``("slide", (k, 2) array)`` slides along the rim, and the final state."""
    from partfeeder.mechanics.pull import tau

    segs: list[Any] = []
    i = int(model.stable[state])
    t_hit = float(tau(model, state, np.array([theta]))[0])
    if abs(t_hit - model.arc[i]) <= model.tol.length:
        return segs, state
    p0 = model.vertices[i]
    hit = model.point_at(t_hit)
    segs.append(("free", np.array([p0, hit])))
    cur_t = t_hit
    for _ in range(model.n + 1):
        k, u = _edge_of(model, cur_t)
        j = int(model.slide(np.array([k]), np.array([u]))[0])
        tj = float(model.arc[j])
        fwd = (tj - cur_t % 1.0) % 1.0
        bwd = (cur_t % 1.0 - tj) % 1.0
        kind = int(model.edge_kind[k])
        forward = kind == 0 or (kind == 2 and u > model.edge_foot[k])
        end = cur_t + (fwd if forward else -bwd)
        segs.append(("slide", _rim_polyline(model, cur_t, end)))
        s = int(model.settle[j])
        if int(model.stable[s]) == j:
            return segs, s
        w = model.vertices[j] - model.center
        kk, uu, _d = model.cast(model.vertices[j][None], [math.atan2(w[1], w[0])], [j])
        nxt = float(model.edge_t(kk, uu)[0])
        segs.append(("free", np.array([model.vertices[j], model.point_at(nxt)])))
        cur_t = nxt
    return segs, int(model.settle[int(model.local_max[0])])  # pragma: no cover


def _draw_part(ax: Any, model: PullModel, colors: list[Any] | None = None, lw: float = 1.2,
               labels: bool = True) -> None:
    v = np.asarray(model.vertices)
    ax.fill(v[:, 0], v[:, 1], color="0.93", zorder=0)
    ax.plot(*np.vstack([v, v[:1]]).T, color="0.35", lw=0.8, zorder=1)
    c = model.center
    if colors is not None and len(model.unstable_t):
        # colour every basin of the rim by its stable vertex
        ut = np.asarray(model.unstable_t)
        for a, b in zip(ut, np.append(ut[1:], ut[0] + 1.0), strict=True):
            k, u = _edge_of(model, 0.5 * (a + b))
            s = int(model.settle[int(model.slide(np.array([k]), np.array([u]))[0])])
            ax.plot(*_rim_polyline(model, a, b).T, color=colors[s], lw=lw * 3, alpha=0.55,
                    solid_capstyle="butt", zorder=2)
        for q in model.unstable_points:
            ax.plot(*np.array([c, c + 1.15 * (q - c)]).T, ls=":", color="0.5", lw=0.7, zorder=1)
        ax.plot(*np.asarray(model.unstable_points).T, "o", mfc="white", mec="0.2", ms=4, zorder=4)
    ax.plot(*c, marker="+", color="k", ms=9, mew=1.5, zorder=5)
    pts = model.stable_points
    ax.plot(*pts.T, "o", color="k", ms=4, zorder=5)
    if labels:
        scale = model.scale
        for i, p in enumerate(pts):
            d = p - c
            d = d / (np.hypot(*d) or 1.0)
            ax.annotate(f"v{i + 1}", p + 0.09 * scale * d, ha="center", va="center", fontsize=8,
                        zorder=6)
    ax.set_aspect("equal")
    ax.margins(0.12)
    _part_axes(ax, model.part.units, "part frame")


def _part_axes(ax: Any, units: str, frame: str) -> None:
    """Small ticks and axis labels in the part's units on a picture of the part."""
    ax.tick_params(labelsize=7)
    ax.set_xlabel(f"x, {frame} ({units})", fontsize=8)
    ax.set_ylabel(f"y, {frame} ({units})", fontsize=8)


def _model_legend(ax: Any) -> None:
    """What the marks of :func:`_draw_part` are."""
    from matplotlib.lines import Line2D

    ax.legend(handles=[
        Line2D([], [], ls="", marker="+", color="k", ms=8, mew=1.5, label="centre of mass"),
        Line2D([], [], ls="", marker="o", color="k", ms=4, label="stable vertex v_i"),
        Line2D([], [], ls="", marker="o", mfc="white", mec="0.2", ms=4,
               label="unstable contact"),
        Line2D([], [], color="tab:blue", lw=3.6, alpha=0.55,
               label="rim basin, coloured by its vertex"),
        Line2D([], [], color="0.25", lw=0.7, ls="--",
               label="pull meeting an unstable contact"),
    ], fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)


def _plan_legend(fig: Any) -> None:
    """What the marks of :func:`plot_pull_plan` are."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig.legend(handles=[
        Line2D([], [], color="tab:blue", lw=1.0, label="finger: straight move"),
        Line2D([], [], color="tab:blue", lw=2.4, label="finger: slide along the rim"),
        Line2D([], [], ls="", marker="o", mfc="none", mec="tab:blue", ms=10, mew=1.8,
               label="finger keeps its vertex"),
        Line2D([], [], color="0.45", lw=1, ls="--", label="part before the pull"),
        Patch(fc="tab:blue", alpha=0.3, ec="0.1", label="part after the pull"),
        Line2D([], [], color="k", lw=1, marker=">", ms=4, label="pull direction"),
        Line2D([], [], ls="", marker="+", color="k", ms=8, label="centre of mass"),
    ], loc="lower center", ncol=7, fontsize=8, frameon=False)


def plot_pull_model(model: PullModel, functions: tuple[PullFunction, ...], stem: Path,
                    state: int = 0) -> list[Path]:
    """The pulling model of a part, like spec Figs. 4.2-4.5.

    (a) the part with its centre of mass, stable vertices ``v_i`` and
    unstable contacts (rays from ``c``), the rim coloured by basin, and the
    pull directions from ``v_state`` that meet unstable contacts (the
    breakpoints of its pull function); (b) the distance to ``c`` along the rim;
    (c) every pull function ``varpi_{v_i}(theta)`` as a band coloured by the
    vertex the finger ends at.
    """
    plt = _plt()
    m = model.m
    colors = _colors(m)
    fig, axs = plt.subplots(1, 3, figsize=(15, 4.8),
                            gridspec_kw={"width_ratios": [1.1, 1.0, 1.2]})
    ax = axs[0]
    _draw_part(ax, model, colors)
    f = functions[state]
    i = int(model.stable[state])
    from partfeeder.mechanics.pull import tau

    for b in f.breakpoints:
        t = float(tau(model, state, np.array([b]))[0])
        ax.plot(*np.array([model.vertices[i], model.point_at([t])[0]]).T, color="0.25", lw=0.7,
                ls="--", zorder=3)
    ax.set_title(f"(a) basins of the stable vertices; dashed: pull\ndirections from v{state + 1} "
                 f"that meet unstable contacts", fontsize=9)
    _model_legend(ax)
    # (b) distance along the rim
    ax = axs[1]
    t = np.linspace(0, 1, 1200)  # type: ignore[assignment]
    ax.plot(t, rim_distance(model, t), color="0.2", lw=1.2)
    for s in range(m):
        ts = float(model.stable_t[s])
        ax.plot(ts, rim_distance(model, [ts])[0], "o", color=colors[s], ms=6)
        ax.annotate(f"v{s + 1}", (ts, rim_distance(model, [ts])[0]), textcoords="offset points",
                    xytext=(0, 6), ha="center", fontsize=8)
    ut = np.asarray(model.unstable_t)
    ax.plot(ut, rim_distance(model, ut), "o", mfc="white", mec="0.2", ms=5)
    ax.set_xlabel("rim coordinate (fraction of the perimeter from vertex 0, ccw)")
    ax.set_ylabel(f"distance to centre of mass [{model.part.units}]")
    ax.set_title("(b) distance function along the rim: maxima = stable vertices,\nminima = "
                 "unstable contacts", fontsize=9)
    ax.grid(alpha=0.3)
    # (c) pull functions as bands
    ax = axs[2]
    for s, fs in enumerate(functions):
        for a, b, img in zip(fs.cuts[:-1], fs.cuts[1:], fs.image, strict=True):
            ax.barh(s, math.degrees(b - a), left=math.degrees(a), height=0.8,
                    color=colors[int(img)], edgecolor="white", lw=0.3)
            if math.degrees(b - a) > 14:
                ax.text(math.degrees(0.5 * (a + b)), s, f"v{int(img) + 1}", ha="center",
                        va="center", fontsize=7)
    ax.set_yticks(range(m), [f"from v{s + 1}" for s in range(m)], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlim(0, 360)
    ax.set_xticks(range(0, 361, 45))
    ax.set_xlabel("pull direction θ [°], ccw from the current pull direction (c → v)")
    ax.set_title("(c) pull functions ϖ_v(θ): vertex the finger ends at", fontsize=9)
    fig.suptitle(f"Inside-out pulling model of part '{model.part.name}' (spec 4.1)", fontsize=11)
    fig.tight_layout()
    return _save(fig, stem)


def _rot(a: float) -> NDArray[np.float64]:
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def plot_pull_plan(pp: Any, stem: Path, n_first: int = 12, seed: int = 0) -> list[Path]:
    """The finger's paths and the part's rotation for every step of a pull plan.

    Top row, part frame: for each step, the finger's straight move from every
    possible vertex in the step's pull direction and its slide along the rim
    to the next vertex (the first step: ``n_first`` random initial
    configurations).  Bottom row, world frame (pull direction of each step
    pointing right): the part before (dashed) and after (solid) the pull, for
    the run that starts at the first possible vertex, with the angle it turns.
    """
    from partfeeder.simulation.pull import FingerSimulator, initial_configurations

    plt = _plt()
    model: PullModel = pp.model
    m = model.m
    colors = _colors(m)
    steps = pp.plan.steps
    k = len(steps)
    fig, axs = plt.subplots(2, k, figsize=(3.6 * k + 0.5, 8.4), squeeze=False)
    sim = FingerSimulator(model.part)
    state_of = {int(v): s for s, v in enumerate(model.stable)}
    # step 1: unknown configurations
    ax = axs[0][0]
    _draw_part(ax, model, colors, labels=True)
    P, D = initial_configurations(model.part, n_first, seed)
    P, D = P[-n_first:], D[-n_first:]
    for p, d in zip(P, D, strict=True):
        ki, ui, _ = model.cast(p[None], [d])
        hit = model.point_at(model.edge_t(ki, ui))[0]
        j = sim.first_pull(p, float(d))
        col = colors[state_of.get(j, 0)]
        ax.plot(*np.array([p, hit]).T, color=col, lw=0.8)
        ax.plot(*p, ".", color=col, ms=4)
    ax.set_title("step 1: finger from any\nconfiguration (random samples)", fontsize=9)
    track = steps[0].possible[0]
    for n, st in enumerate(steps[1:], start=1):
        ax = axs[0][n]
        _draw_part(ax, model, colors)
        th = float(st.reorientation)
        for s in steps[n - 1].possible:
            segs, s2 = finger_path(model, int(s), th)
            col = colors[s2]
            for kind, pts in segs:
                ax.plot(*pts.T, color=col, lw=1.0 if kind == "free" else 2.4,
                        ls="-" if kind == "free" else "-", alpha=0.9, zorder=6)
            if not segs:  # the ray leaves the part at once: the finger keeps its vertex
                ax.plot(*model.stable_points[s2], "o", mfc="none", mec=col, ms=11, mew=1.8,
                        zorder=7)
            else:
                a, b = segs[0][1]
                ax.annotate("", xy=a + 0.25 * (b - a), xytext=a,
                            arrowprops={"arrowstyle": "->", "color": col, "lw": 1.2}, zorder=7)
        ax.set_title(f"step {n + 1}: pull at {math.degrees(th):.1f}°\npossible after: "
                     + ", ".join(f"v{i + 1}" for i in st.possible), fontsize=9)
    # bottom row: world frame rotations of one tracked run
    v = np.asarray(model.vertices)
    c = model.center
    R = model.scale
    for n in range(k):
        ax = axs[1][n]
        if n == 0:
            sig = float(model.sigma[track])
            body = (v - c) @ _rot(-sig).T
            ax.fill(*body.T, color="0.88")
            ax.plot(*np.vstack([body, body[:1]]).T, color="0.2", lw=1)
            vt = (model.stable_points[track] - c) @ _rot(-sig).T
            ax.plot(*vt, "o", color=colors[track], ms=6)
            ax.annotate("", xy=(1.45 * R, 0), xytext=(vt[0], vt[1]),
                        arrowprops={"arrowstyle": "->", "color": "k"})
            ax.set_title(f"world frame: run ending step 1\nat v{track + 1}, pulled to the right",
                         fontsize=9)
        else:
            th = float(steps[n].reorientation)
            vi = int(model.stable[track])
            j = sim.pull(vi, th)
            new = state_of[j]
            turn = sim.rotation(vi, th, j)
            before = (v - c) @ _rot(-(float(model.sigma[track]) + th)).T
            after = (v - c) @ _rot(-float(model.sigma[new])).T
            ax.plot(*np.vstack([before, before[:1]]).T, color="0.45", lw=1, ls="--")
            ax.fill(*after.T, color=colors[new], alpha=0.3)
            ax.plot(*np.vstack([after, after[:1]]).T, color="0.1", lw=1.1)
            vb = (model.stable_points[track] - c) @ _rot(-(float(model.sigma[track]) + th)).T
            va = (model.stable_points[new] - c) @ _rot(-float(model.sigma[new])).T
            ax.plot(*vb, "o", color=colors[track], ms=5)
            ax.plot(*va, "o", color=colors[new], ms=6)
            ax.annotate("", xy=(1.45 * R, 0), xytext=(va[0], va[1]),
                        arrowprops={"arrowstyle": "->", "color": "k"})
            ax.set_title(f"v{track + 1} → v{new + 1}: part turns {math.degrees(turn):+.1f}°",
                         fontsize=9)
            track = new
        ax.plot(0, 0, marker="+", color="k", ms=8)
        ax.set_aspect("equal")
        ax.set_xlim(-1.2 * R, 1.55 * R)
        ax.set_ylim(-1.2 * R, 1.2 * R)
        _part_axes(ax, model.part.units, "world frame")
    u = model.part.units
    fig.suptitle(f"Pull plan for part '{model.part.name}': {k} pulls, final vertex "
                 f"v{pp.final_state + 1} ({pp.final_vertex[0]:.4g}, {pp.final_vertex[1]:.4g}) "
                 f"{u}\ntop: the finger's paths on the part; bottom: the part turning in each "
                 "pull (centre of mass at 0)", fontsize=10)
    _plan_legend(fig)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return _save(fig, stem)
