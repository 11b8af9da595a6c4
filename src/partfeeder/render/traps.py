"""Figures of bowl-feeder traps (spec Figs. 6.2, 6.6, 6.11).

matplotlib is imported inside the functions (Agg backend); each function
writes ``base.png`` and ``base.svg`` and returns both paths.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from partfeeder.render._common import EDGE as _EDGE
from partfeeder.render._common import PART as _PART
from partfeeder.render._common import num as _num
from partfeeder.render._common import pyplot as _pyplot
from partfeeder.render._common import save as _save_common

if TYPE_CHECKING:  # pragma: no cover
    from partfeeder.traps.design import TrapDesign

__all__ = ["plot_trap_design", "plot_trap_region", "plot_trap_physics"]

_TRACK = "#dee2e6"
_CUT = "#ffffff"
_CUT_EDGE = "#495057"
_HULL = "#ffd43b"
_FED = "#2b8a3e"
_REJ = "#c92a2a"


def _save(fig: Any, base: Path) -> list[Path]:
    return _save_common(fig, base, dpi=130)


def plot_trap_design(d: TrapDesign, base: Path) -> list[Path]:
    """One panel per stable orientation: the track, the cut-out, and the part
    over it -- fed parts at the placement with the centre of mass over the
    middle of the cut-out, rejected parts just past the placement where they
    fall, with the convex hull of the supported area and the centre of mass
    outside it (spec Fig. 6.2)."""
    import shapely

    plt = _pyplot()
    from matplotlib.patches import Polygon as MPoly

    k = len(d.verdicts)
    W = d.track_width
    xs = np.concatenate([T[:, 0] for T in d.trap.polygons])
    span = max(p.x_range[1] - p.x_range[0] for p in d.placements)
    x_lo, x_hi = float(xs.min()) - 0.6 * span, float(xs.max()) + 0.6 * span
    if x_hi - x_lo > 8 * span + 4 * W:  # very long cut-outs: show their start
        x_hi = x_lo + 4 * span + 2 * W
    aspect = (x_hi - x_lo) / (1.16 * W)  # width / height of one panel
    ncol = min(k, 3 if aspect < 1.8 else 2 if aspect < 3.5 else 1)
    nrow = math.ceil(k / ncol)
    pw = 4.6 if ncol > 1 else 9.0
    fig, axes = plt.subplots(nrow, ncol, figsize=(pw * ncol, 0.8 + nrow * (0.9 + pw / aspect)),
                             squeeze=False)
    trap_g = d.trap.shapely()
    for ax in axes.ravel()[k:]:
        ax.axis("off")
    for ax, v, p in zip(axes.ravel(), d.verdicts, d.placements, strict=False):
        ax.add_patch(MPoly([[x_lo, 0], [x_hi, 0], [x_hi, W], [x_lo, W]], closed=True,
                           fc=_TRACK, ec="none", zorder=0))
        for T in d.trap.polygons:
            clip = shapely.Polygon(T).intersection(shapely.box(x_lo, 0, x_hi, W))
            for g in getattr(clip, "geoms", [clip]):
                if g.geom_type == "Polygon" and not g.is_empty:
                    ax.add_patch(MPoly(np.asarray(g.exterior.coords), closed=True, fc=_CUT,
                                       ec=_CUT_EDGE, lw=1.0, ls="--", zorder=1))
        ax.plot([x_lo, x_hi], [0, 0], color="black", lw=3, zorder=2)  # railing
        if v.fed:
            q = float(np.mean(d.trap.polygons[0][:, 0]))
            q = min(max(q, x_lo + span / 2), x_hi - span / 2)
            title = f"orientation {math.degrees(v.orientation):.1f}°: fed"
            col = _FED
        else:
            q = float(v.witness if v.witness is not None else v.falls_at or 0.0)
            title = (f"orientation {math.degrees(v.orientation):.1f}°: rejected, falls at x = "
                     f"{_num(v.falls_at or 0.0, W)} {d.part.units}")
            col = _REJ
        P = p.at(q)
        S = shapely.Polygon(P).difference(trap_g)
        if not S.is_empty:
            H = S.convex_hull
            if H.geom_type == "Polygon":
                ax.add_patch(MPoly(np.asarray(H.exterior.coords), closed=True, fc=_HULL,
                                   alpha=0.35, ec="none", zorder=3))
            for g in getattr(S, "geoms", [S]):
                if g.geom_type == "Polygon":
                    ax.add_patch(MPoly(np.asarray(g.exterior.coords), closed=True, fc=_PART,
                                       ec="none", alpha=0.9, zorder=4))
        ax.add_patch(MPoly(P, closed=True, fc="none", ec=_EDGE, lw=1.4, zorder=5))
        ax.plot([q], [p.com[1]], marker="o", ms=6, color=col, zorder=6)
        ax.set_title(title, color=col, fontsize=10)
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(-0.08 * W, 1.08 * W)
        ax.set_aspect("equal")
        ax.set_xlabel(f"x along track ({d.part.units}), part moves →", fontsize=8)
        ax.set_ylabel(f"y from the railing ({d.part.units})", fontsize=8)
        ax.tick_params(labelsize=7)
    flat: dict[str, float] = {}
    for kk, vv in d.parameters.items():
        if isinstance(vv, int | float):
            flat[kk] = float(vv)
        elif isinstance(vv, dict):
            flat.update({f"{kk}.{k2}": float(v2) for k2, v2 in vv.items()
                         if isinstance(v2, int | float)})
    u = d.part.units
    par = ", ".join(f"{kk.replace('_', ' ')} {_num(vv, W)} {u}" for kk, vv in flat.items())
    fig.suptitle(f"{d.part.name}: {d.kind} trap ({par}; track width {_num(W)} {u}), each "
                 "stable orientation of the part arriving at the cut-out", fontsize=10)
    _trap_legend(fig)
    fig.tight_layout(rect=(0, 0.06 if nrow < 3 else 0.04, 1, 1))
    return _save(fig, base)


def _trap_legend(fig: Any) -> None:
    """The legend of :func:`plot_trap_design`: what each kind of mark is."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [
        Patch(fc=_TRACK, ec="none", label="track"),
        Patch(fc=_CUT, ec=_CUT_EDGE, ls="--", label="cut-out of the trap"),
        Line2D([], [], color="black", lw=3, label="railing"),
        Patch(fc="none", ec=_EDGE, lw=1.4, label="part"),
        Patch(fc=_PART, ec="none", label="part supported by the track"),
        Patch(fc=_HULL, alpha=0.35, ec="none", label="convex hull of the support"),
        Line2D([], [], ls="", marker="o", color=_FED, label="centre of mass: fed"),
        Line2D([], [], ls="", marker="o", color=_REJ,
               label="centre of mass: rejected (outside the hull)"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)


def plot_trap_region(d: TrapDesign, base: Path) -> list[Path]:
    """The feasible parameter region of a canyon or balcony pair (spec Fig. 6.11)
    with the chosen parameters."""
    plt = _pyplot()
    from matplotlib.patches import Polygon as MPoly

    polys = d.region.get("polygons", [])
    axes = d.region.get("axes", ["mu", "nu"])
    fig, ax = plt.subplots(figsize=(4.8, 4.4))
    W = d.track_width
    for poly in polys:
        ax.add_patch(MPoly(np.asarray(poly), closed=True, fc="#b2f2bb", ec=_FED, lw=1))
    if d.kind == "canyon":
        a, b = d.parameters["lower"], d.parameters["upper"]
    else:
        a, b = d.parameters["balcony"]["width"], d.parameters["reverse_balcony"]["width"]
    ax.plot([a], [b], "o", color=_REJ, label=f"chosen ({a:.3g}, {b:.3g}), margin {d.margin:.3g}")
    ax.set_xlim(0, W)
    ax.set_ylim(0, W)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{axes[0]} ({d.part.units})")
    ax.set_ylabel(f"{axes[1]} ({d.part.units})")
    ax.set_title(f"{d.kind}: parameters feeding only "
                 f"{math.degrees(d.fed_orientation or 0):.1f}°", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, base)


def plot_trap_physics(ph: dict[str, Any], base: Path) -> list[Path]:
    """The track physics of a trap design (``validation.traps``): per stable
    orientation the share of runs fed on the MuJoCo track (Wilson 95 %
    interval) against the exact prediction (0 or 1); and, when random
    arrivals were run, the measured probability of each stable orientation
    against the quasi-static push-function estimate."""
    plt = _pyplot()
    rows = ph["per_orientation"]
    rnd = ph.get("random")
    fig, axes = plt.subplots(1, 2 if rnd else 1, figsize=(11 if rnd else 6, 3.6),
                             squeeze=False)
    ax = axes[0][0]
    x = np.arange(len(rows))
    lab = [f"{math.degrees(r['orientation']):.1f}°" for r in rows]
    pred = [1.0 if r["predicted"] == "fed" else 0.0 for r in rows]
    got = np.array([r["fed_rate"] for r in rows])
    lo = np.array([r["fed_interval"][0] for r in rows])
    hi = np.array([r["fed_interval"][1] for r in rows])
    ax.bar(x - 0.2, pred, 0.4, color=_PART, label="exact analysis")
    ax.bar(x + 0.2, got, 0.4, color=[_FED if r["agrees"] else _REJ for r in rows],
           yerr=[got - lo, hi - got], capsize=3, label="MuJoCo track")
    ax.set_xticks(x, lab)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("share fed")
    ax.set_title(f"fed per orientation ({rows[0]['trials']} runs each; red: disagrees)")
    ax.legend(loc="upper right", fontsize=8)
    if rnd:
        ax2 = axes[0][1]
        op = rnd["orientation_probability"]
        x2 = np.arange(len(op))
        ax2.bar(x2 - 0.2, [o["quasi_static"] for o in op], 0.4, color=_PART,
                label="quasi-static (push function)")
        ax2.bar(x2 + 0.2, [o["measured_settled"] for o in op], 0.4, color=_EDGE,
                label="measured (settled arrivals)")
        ax2.set_xticks(x2, [f"{math.degrees(o['orientation']):.1f}°" for o in op])
        ax2.set_ylabel("probability")
        ax2.set_title(f"arriving orientation ({rnd['trials']} drops, "
                      f"{100 * rnd['unsettled']:.0f} % unsettled); yield "
                      f"{100 * rnd['yield']:.0f} %")
        ax2.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    out = _save(fig, base)
    plt.close(fig)
    return out
