"""Figure of a ``partfeeder/validation@1`` report.

Three panels: success probabilities with their Wilson intervals (tolerance
analysis of the design, of the most robust shortest design, physics runs);
per-step margins against the angle tolerance; and, per Monte Carlo trial, the
largest action error against the smallest margin, coloured by outcome (an
action error below the smallest margin cannot change the outcome for the
nominal part, spec 3.2).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

__all__ = ["plot_validation"]

_OK = "#2b8a3e"
_BAD = "#c92a2a"
_NOM = "#1c7ed6"
_ROB = "#f08c00"
_PHY = "#7048e8"


#: what a design schema is, for a figure's title
_KIND = {"push-plan": "push plan", "squeeze-plan": "squeeze plan",
         "push-grasp-plan": "push-grasp plan", "grasp-plan": "gripper plan",
         "fence-design": "fence design", "pull-plan": "pull plan",
         "plate-design": "plate design", "jaw3d-plan": "two-plane jaw plan",
         "trap-design": "trap design"}


def plot_validation(rep: dict[str, Any], path: str | Path) -> list[Path]:
    """Draw the report; writes ``path.png`` and ``path.svg`` and returns both.

    Parameters
    ----------
    rep : dict
        A ``partfeeder/validation@1`` object
        (:func:`partfeeder.validation.report.validate_design`).
    path : str or Path
        Output path without suffix.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    base = Path(path)
    base.parent.mkdir(parents=True, exist_ok=True)
    tol = rep.get("tolerance")
    rob = rep.get("robust") or {}
    rtol = rob.get("tolerance")
    phy = rep.get("physics")
    has_scatter = bool(tol and tol.get("max_action_errors") and tol["tolerances"]["angle"] > 0)
    has_causes = bool(phy and (phy.get("causes") or phy.get("failures")))
    ncols = 2 + has_scatter + has_causes
    fig, axes = plt.subplots(1, ncols, figsize=(4.6 * ncols, 4.0), constrained_layout=True)
    schema = str(rep.get("design_schema"))
    what = _KIND.get(schema.split("/")[-1].split("@")[0], schema)
    where = [w for w, on in (("under manufacturing tolerances", tol or rtol),
                             ("in physics", phy)) if on]
    title = (f"Validation of the {what} for part {rep.get('part')!r}"
             + (f": success {' and '.join(where)}" if where else ""))
    fig.suptitle(title, fontsize=11)

    # (a) success probabilities
    ax = axes[0]
    bars = []
    if tol:
        bars.append(("tolerances\n(design)", tol["success_probability"], tol["interval"], _NOM,
                     f"{tol['successes']}/{tol['trials']}"))
    rob_name = ("most robust" if not rob.get("extra_actions")
                else f"most robust, +{rob['extra_actions']} action")
    if rtol:
        bars.append((f"tolerances\n({rob_name})", rtol["success_probability"], rtol["interval"],
                     _ROB, f"{rtol['successes']}/{rtol['trials']}"))
    if phy:
        bars.append((f"physics\n({phy['engine'].split()[0]})", phy["success_rate"],
                     phy["interval"], _PHY, f"{phy['successes']}/{phy['trials']}"))
    if bars:
        x = np.arange(len(bars))
        vals = np.array([b[1] for b in bars]) * 100
        lo = np.array([b[2][0] for b in bars]) * 100
        hi = np.array([b[2][1] for b in bars]) * 100
        ax.bar(x, vals, color=[b[3] for b in bars], alpha=0.85, width=0.6)
        ax.errorbar(x, vals, yerr=[vals - lo, hi - vals], fmt="none", ecolor="black", capsize=6,
                    lw=1.2)
        for xi, b, v in zip(x, bars, vals, strict=True):
            inside = v > 25
            ax.text(xi, v / 2 if inside else v + 8, f"{v:.1f}%\n{b[4]}", ha="center",
                    va="center" if inside else "bottom", fontsize=9,
                    color="white" if inside else "black", fontweight="bold")
        ax.set_xticks(x, [b[0] for b in bars], fontsize=8)
        ax.axhline(95, color="grey", ls=":", lw=1)
        ax.text(1.01, 95, "95%", color="grey", fontsize=7, ha="left", va="center",
                transform=ax.get_yaxis_transform())  # outside the bars
    else:
        ax.text(0.5, 0.5, "no Monte Carlo or physics runs", ha="center", va="center",
                transform=ax.transAxes)
    conf = (tol or rtol or phy or {}).get("confidence", 0.95)
    ax.set_ylim(0, 112)
    ax.set_ylabel("success probability (%)")
    ax.set_title(f"success, {conf:.0%} Wilson intervals", fontsize=10)

    # (b) per-step margins
    ax = axes[1]
    m_nom = [math.degrees(m) for m in rep.get("margins") or []]
    m_rob = [math.degrees(m) for m in rob.get("margins") or []]
    if m_nom or m_rob:
        w = 0.38 if m_rob else 0.6
        if m_nom:
            xs = np.arange(2, 2 + len(m_nom))
            ax.bar(xs - (w / 2 if m_rob else 0), m_nom, width=w, color=_NOM, label="design")
        if m_rob:
            xr = np.arange(2, 2 + len(m_rob))
            ax.bar(xr + w / 2, m_rob, width=w, color=_ROB,
                   label="most robust shortest" if not rob.get("extra_actions") else rob_name)
        t_ang = (tol or rtol or {}).get("tolerances", {}).get("angle", 0.0)
        if t_ang:
            ax.axhline(math.degrees(t_ang), color=_BAD, ls="--", lw=1.2,
                       label=f"angle tolerance ±{math.degrees(t_ang):.2f}°")
        n = max(len(m_nom), len(m_rob))
        allm = [v for v in m_nom + m_rob if v > 0]
        if allm and max(allm) > 20 * min(allm):
            from matplotlib.ticker import FuncFormatter

            ax.set_yscale("log")
            ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}°"))
        ax.set_xticks(np.arange(2, 2 + n))
        ax.set_xlabel("action (the first meets an unknown orientation)")
        ax.set_ylabel("margin (°)")
        ax.legend(fontsize=8, loc="best")
    else:
        ax.text(0.5, 0.5, "the design stores no margins", ha="center", va="center",
                transform=ax.transAxes)
    ax.set_title("per-step margins (half admissible interval)", fontsize=10)

    # (c) action error vs outcome
    if has_scatter:
        ax = axes[2]
        assert tol is not None
        rng = np.random.default_rng(0)
        errs = [e for t in (tol, rtol) if t for e in t["max_action_errors"]]
        xmax = math.degrees(max(errs)) * 1.25 if errs else 1.0
        for t, colour, label, dy in ((tol, _NOM, "design", 0.0), (rtol, _ROB, rob_name, 0.5)):
            if not t:
                continue
            err = np.degrees(np.asarray(t["max_action_errors"], dtype=float))
            ok = np.asarray(t["trial_success"], dtype=bool)
            y = dy + rng.uniform(-0.15, 0.15, len(err))
            ax.scatter(err[ok], y[ok], s=10, color=_OK, alpha=0.7)
            ax.scatter(err[~ok], y[~ok], s=10, color=_BAD, alpha=0.7, marker="x")
            mm = t.get("min_margin")
            if mm is not None and math.degrees(mm) <= xmax:
                ax.plot([math.degrees(mm)] * 2, [dy - 0.25, dy + 0.25], color=colour, lw=2.5,
                        label=f"{label}: smallest margin {math.degrees(mm):.2f}°")
            elif mm is not None:
                ax.annotate(f"smallest margin {math.degrees(mm):.2f}° →", (0.98 * xmax, dy + 0.2),
                            ha="right", va="center", fontsize=8, color=colour)
        ax.scatter([], [], s=10, color=_OK, label="instance works")
        ax.scatter([], [], s=10, color=_BAD, marker="x", label="instance fails")
        ax.set_yticks([0.0, 0.5] if rtol else [0.0], ["design", rob_name][: 2 if rtol else 1])
        ax.set_ylim(-0.4, 1.3 if rtol else 0.9)
        ax.set_xlim(0, xmax)
        ax.set_xlabel("largest action error in the instance (°)")
        ax.set_title("action error vs outcome (all tolerances on)", fontsize=10)
        ax.legend(fontsize=7, loc="upper right")
    # (d) physics: why runs failed
    if has_causes:
        assert phy is not None
        ax = axes[-1]
        labels, counts = [], []
        if phy.get("causes"):
            for cause, per in phy["causes"].items():
                for fence, k in sorted(per.items()):
                    labels.append(f"{cause}\n(fence {fence})")
                    counts.append(k)
        else:
            for cause, k in sorted(phy["failures"].items()):
                labels.append(cause)
                counts.append(k)
        y = np.arange(len(labels))  # type: ignore[assignment]
        ax.barh(y, counts, color=_BAD, alpha=0.8, height=0.5)
        ax.set_yticks(y, labels, fontsize=8)
        ax.set_ylim(len(labels) + 0.6, -0.6)  # room for the notes below the bars
        ax.set_xlabel("failed runs")
        tm = (phy.get("tip_misalignment") or {})
        txt = []
        if tm.get("median") is not None:
            txt.append(f"tip misalignment: median {math.degrees(tm['median']):.2f}°, "
                       f"max {math.degrees(tm['max_abs']):.2f}°")
        if phy.get("dynamics_boundary_distance_max") is not None:
            txt.append("dynamics failures met a fence within "
                       f"{math.degrees(phy['dynamics_boundary_distance_max']):.2f}°\n"
                       "of an unstable equilibrium")
        if phy.get("critical_friction") is not None:
            txt.append(f"critical plate friction {phy['critical_friction']:.3f} "
                       f"(used {phy.get('mu_plate', float('nan')):g})")
        if txt:
            ax.text(0.98, 0.03, "\n".join(txt), transform=ax.transAxes, ha="right",
                    va="bottom", fontsize=7.5, color="#343a40",
                    bbox={"facecolor": "white", "edgecolor": "#ced4da", "boxstyle": "round"})
        ax.set_title(f"physics: why {phy['trials'] - phy['successes']} run(s) failed",
                     fontsize=10)
    paths = [base.with_suffix(".png"), base.with_suffix(".svg")]
    fig.savefig(paths[0], dpi=130)
    fig.savefig(paths[1])
    plt.close(fig)
    return paths
