"""Figures for polyhedral parts (spec ch. 5): resting poses on the jaw, a jaw
plan, and a plate-and-fence design with the part's path.

matplotlib (mplot3d) is imported inside the functions, with the Agg backend;
each function writes ``<stem>.png`` and ``<stem>.svg`` and returns both paths.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["plot_resting_poses", "plot_jaw_plan", "plot_plate_design"]


def _plt():  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    return plt, Poly3DCollection


def _save(fig: Any, stem: Path) -> list[Path]:
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    out = [stem.with_suffix(".png"), stem.with_suffix(".svg")]
    fig.savefig(out[0], dpi=130)
    fig.savefig(out[1])
    import matplotlib.pyplot as plt

    plt.close(fig)
    return out


def _draw_part(
    ax: Any,
    P3: Any,
    part: Any,
    R: NDArray[np.float64],
    t: NDArray[np.float64],
    color: str = "#4c8bd6",
    alpha: float = 0.8,
    highlight: int | None = None,
) -> None:
    """The part's mesh (not only its hull), shaded; ``highlight``: a hull facet
    outlined in orange (the resting facet)."""
    import matplotlib.colors as mc

    v = np.asarray(part.vertices) @ R.T + t
    tri = v[np.asarray(part.faces)]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    nn = np.linalg.norm(n, axis=1)
    n = np.divide(n, nn[:, None], out=np.zeros_like(n), where=nn[:, None] > 0)
    light = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    shade = 0.5 + 0.5 * np.clip(n @ light, 0.0, 1.0)
    base = np.array(mc.to_rgb(color))
    fc = np.c_[np.clip(shade[:, None] * base[None, :], 0, 1), np.full(len(tri), alpha)]
    ax.add_collection3d(
        P3(list(tri), facecolors=fc, edgecolors=(0.1, 0.15, 0.2, 0.25), linewidths=0.3)
    )
    if highlight is not None:
        hv = np.asarray(part.hull_vertices) @ R.T + t
        ring = hv[np.asarray(part.facets[highlight].vertices)]
        ring = np.r_[ring, ring[:1]]
        ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], color="#e07b39", lw=2.0)


def _equal(ax: Any, pts: NDArray[np.float64]) -> None:
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c = 0.5 * (lo + hi)
    r = 0.5 * float(np.max(hi - lo)) or 1.0
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    try:
        ax.set_box_aspect((1, 1, 1))
    except AttributeError:  # pragma: no cover - old matplotlib
        pass


def _resting(part: Any, R: NDArray[np.float64]) -> NDArray[np.float64]:
    """Translation that puts the rotated part on z = 0 against x = 0."""
    hv = np.asarray(part.hull_vertices) @ R.T
    return np.array([-hv[:, 0].min(), -0.5 * (hv[:, 1].min() + hv[:, 1].max()), -hv[:, 2].min()])


def plot_resting_poses(model: Any, stem: Path, max_faces: int = 12) -> list[Path]:
    """The part resting on each stable facet (spec 5.1.2), with the centre of
    mass, its projection on the primary plane, and the facet highlighted."""
    plt, P3 = _plt()
    faces = model.faces[:max_faces]
    n = len(faces)
    cols = min(4, n)
    rows = math.ceil(n / cols)
    fig = plt.figure(figsize=(3.3 * cols, 3.9 * rows + 0.8))
    part = model.part
    for k, f in enumerate(faces):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        R = model.frames[f]
        t = _resting(part, R)
        _draw_part(ax, P3, part, R, t, highlight=f)
        c = R @ np.asarray(part.center_of_mass) + t
        ax.scatter([c[0]], [c[1]], [c[2]], color="k", s=14, depthshade=False)
        ax.plot([c[0], c[0]], [c[1], c[1]], [c[2], 0], "k--", lw=0.8)
        hv = np.asarray(part.hull_vertices) @ R.T + t
        span = float(np.ptp(hv, axis=0).max())
        gx = np.array([hv[:, 0].min() - 0.2 * span, hv[:, 0].max() + 0.2 * span])
        gy = np.array([hv[:, 1].min() - 0.2 * span, hv[:, 1].max() + 0.2 * span])
        X, Y = np.meshgrid(gx, gy)
        ax.plot_surface(X, Y, np.zeros_like(X), color="#bbbbbb", alpha=0.35)
        q = model.symmetry[f]
        ax.set_title(
            f"facet {k}: {model.push[f].n_stable} rolls" + ("" if q == 1 else f", {q}-fold proj."),
            fontsize=9,
        )
        ax.view_init(elev=22, azim=-60)
        _equal(ax, np.r_[hv, [[gx[0], gy[0], 0], [gx[1], gy[1], 0]]])
        ax.tick_params(labelsize=6, pad=0)
        for name in "xyz":
            getattr(ax, f"set_{name}label")(f"{name} ({part.units})", fontsize=7, labelpad=-4)
    fig.suptitle(
        f"{part.name}: stable resting facets on the primary plane "
        f"({len(model.faces)} of {part.n_facets} hull facets)",
        fontsize=11,
    )
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig.legend(handles=[
        Patch(fc="#4c8bd6", alpha=0.8, label="part"),
        Line2D([], [], color="#e07b39", lw=2, label="resting facet"),
        Patch(fc="#bbbbbb", alpha=0.35, label="primary plane z = 0"),
        Line2D([], [], color="k", ls="--", lw=0.8, marker="o", ms=4,
               label="centre of mass above the facet"),
    ], loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return _save(fig, stem)


def plot_jaw_plan(plan: Any, stem: Path) -> list[Path]:
    """The final pose on the two-plane jaw and the number of possible poses
    after each application (spec 5.2)."""
    plt, P3 = _plt()
    m = plan.model
    part = m.part
    fig = plt.figure(figsize=(11, 4.6))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    R = plan.final_rotation
    t = _resting(part, R)
    _draw_part(ax, P3, part, R, t, highlight=plan.final_face)
    hv = np.asarray(part.hull_vertices) @ R.T + t
    span = float(np.ptp(hv, axis=0).max())
    e = np.array([-0.1 * span, 1.3 * span])
    ym = np.array([hv[:, 1].min() - 0.3 * span, hv[:, 1].max() + 0.3 * span])
    X, Y = np.meshgrid(e, ym)
    ax.plot_surface(X, Y, np.zeros_like(X), color="#999999", alpha=0.35)
    Yv, Zv = np.meshgrid(ym, np.array([0.0, 1.1 * span]))
    ax.plot_surface(np.zeros_like(Yv), Yv, Zv, color="#c9a15a", alpha=0.3)
    ax.set_title("final pose on the jaw", fontsize=9)
    u = getattr(part, "units", "mm")
    ax.set_xlabel(f"x ({u})")
    ax.set_ylabel(f"y ({u})")
    ax.set_zlabel(f"z ({u})")
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    ax.legend(handles=[Patch(facecolor="#4c8bd6", label="part"),
                       Line2D([], [], color="#e07b39", lw=2, label="resting facet"),
                       Patch(facecolor="#999999", alpha=0.5, label="primary plane z = 0"),
                       Patch(facecolor="#c9a15a", alpha=0.5, label="secondary plane x = 0")],
              loc="upper left", fontsize=7)
    ax.view_init(elev=20, azim=-55)
    _equal(ax, np.r_[hv, [[e[0], ym[0], 0], [e[1], ym[1], 1.1 * span]]])
    ax2 = fig.add_subplot(1, 2, 2)
    counts = [len({int(plan.classes[s]) for s in a.possible}) for a in plan.actions]
    kinds = [a.kind for a in plan.actions]
    col = {"first": "#777777", "roll": "#4c8bd6", "primary": "#e07b39"}
    ax2.bar(range(1, len(counts) + 1), counts, color=[col[k] for k in kinds])
    ax2.set_xlabel("jaw application (step)")
    ax2.set_ylabel("possible poses after the step (log scale)")
    ax2.set_title(f"possible poses after each of the {plan.length} applications "
                  f"({plan.method})", fontsize=9)
    ax2.set_yscale("log")
    ax2.legend(handles=[Patch(facecolor=col["first"], label="first: meets an unknown pose"),
                        Patch(facecolor=col["roll"], label="roll action"),
                        Patch(facecolor=col["primary"], label="primary action")],
               fontsize=8, loc="upper right")
    fig.suptitle(f"{part.name}: push plan for the generic jaw (spec 5.2)", fontsize=11)
    fig.tight_layout()
    return _save(fig, stem)


def plot_plate_design(design: Any, stem: Path, seed: int = 3) -> list[Path]:
    """The plates and fences in the world frame (the layout of the plate
    design JSON) with the part drawn after each fence of one simulated run."""
    plt, P3 = _plt()
    from partfeeder.feeders.plates import actions_from_plates
    from partfeeder.feeders.plates import plate_layout as _layout
    from partfeeder.mechanics.push3d import rot_z
    from partfeeder.simulation.push3d import JawSimulator, random_rotations

    lay = _layout(design)
    part = design.model.part
    sim = JawSimulator(part)
    acts = actions_from_plates(design.plates)
    R = random_rotations(1, seed)[0]
    poses: list[Any] = []
    if getattr(design, "method", "") == "measured-handover":
        # hand-overs are measured, not modelled: draw the first possible
        # state after each fence
        m = design.model
        poses = [m.rotation(fe.possible[0]) for p in design.plates for fe in p.fences]
    else:
        for Q in acts:
            R, _, _ = sim.apply(R, None if not poses else Q)
            poses.append(R.copy())
    n_pl = len(lay)
    ncol = min(n_pl, 4)
    nrow = (n_pl + ncol - 1) // ncol
    fig = plt.figure(figsize=(9, 9 + 3.2 * nrow))
    gs = fig.add_gridspec(1 + nrow, ncol, height_ratios=[9] + [3.2] * nrow)
    ax = fig.add_subplot(gs[0, :], projection="3d")
    u = getattr(part, "units", "mm")
    pts = []
    k = 0
    path = []
    # per plate, in plate coordinates: the part's footprint after each fence
    feet: list[list[NDArray[np.float64]]] = [[] for _ in lay]
    c_rel = np.asarray(part.center_of_mass)
    for ip, p in enumerate(lay):
        F = np.asarray(p["frame_matrix"])
        o = np.asarray(p["origin"])
        W, L = p["width"], p["length"]
        corners = [o, o + W * F[:, 0], o + W * F[:, 0] + L * F[:, 1], o + L * F[:, 1]]
        ax.add_collection3d(P3([corners], facecolors=(0.75, 0.75, 0.78, 0.45), edgecolors="#555"))
        pts += corners
        for fe in p["fences"]:
            x0 = 0.0 if fe["side"] == "left" else W
            th = fe["angle"]
            tdir = (
                np.array([math.cos(th), math.sin(th)])
                if fe["side"] == "left"
                else -np.array([math.cos(th), math.sin(th)])
            )
            a = np.array([x0, fe["position"]])
            b = a + fe["length"] * tdir
            face = np.asarray(fe.get("points") or [a, b], dtype=np.float64)
            # the fence as a wall half a part diameter high (face and tip)
            hgt = 0.5 * float(np.ptp(np.asarray(part.hull_vertices), axis=0).max())
            for q0, q1 in zip(face[:-1], face[1:], strict=True):
                A = o + q0[0] * F[:, 0] + q0[1] * F[:, 1]
                B = o + q1[0] * F[:, 0] + q1[1] * F[:, 1]
                quad = [A, B, B + hgt * F[:, 2], A + hgt * F[:, 2]]
                ax.add_collection3d(P3([quad], facecolors=(0.85, 0.45, 0.2, 0.9),
                                       edgecolors="#8a5a14"))
            b = face[-1] if fe.get("points") else b
            # the part at the fence tip, resting on the plate after this fence
            Rj = poses[k]
            beta = th + 0.5 * math.pi
            Rp = rot_z(beta) @ Rj
            Rw = F @ Rp
            hv = np.asarray(part.hull_vertices) @ Rw.T
            centre = Rw @ c_rel
            nrm = math.cos(beta) * F[:, 0] + math.sin(beta) * F[:, 1]
            reach = float(((hv - centre) @ (-nrm)).max())  # distance from the centre to the fence
            base = o + b[0] * F[:, 0] + b[1] * F[:, 1]
            at = base + reach * nrm
            tvec = at - centre
            tvec = tvec - float(((hv + tvec - o) @ F[:, 2]).min()) * F[:, 2]
            _draw_part(ax, P3, part, Rw, tvec, alpha=0.9)
            feet[ip].append((hv + tvec - o) @ F[:, :2])
            path.append(centre + tvec)
            pts += list(hv + tvec)
            k += 1
    path_a = np.asarray(path)
    ax.plot(path_a[:, 0], path_a[:, 1], path_a[:, 2], color="#d62728", lw=1.2, ls="--")
    _equal(ax, np.asarray(pts))
    ax.set_xlabel(f"x ({u})")
    ax.set_ylabel(f"y ({u})")
    ax.set_zlabel(f"z, up ({u})")
    ax.view_init(elev=25, azim=-50)
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    ax.legend(handles=[Patch(facecolor=(0.75, 0.75, 0.78), edgecolor="#555", label="plate"),
                       Patch(facecolor=(0.85, 0.45, 0.2), label="fence"),
                       Patch(facecolor="#4c8bd6", label="part after each fence"),
                       Line2D([], [], color="#d62728", ls="--", label="path of the part"),
                       Line2D([], [], color="#d62728", ls="", marker="x",
                              label="plan views: where the part lands")],
              loc="upper left", fontsize=8)
    ax.set_title(
        f"{part.name}: {len(lay)} plates, {design.n_fences} fences; part after each "
        "fence of one simulated run",
        fontsize=10,
    )
    _plate_views(fig, gs, lay, feet, part)
    fig.tight_layout()
    return _save(fig, stem)


def _plate_views(fig: Any, gs: Any, lay: list[dict[str, Any]],
                 feet: list[list[NDArray[np.float64]]], part: Any) -> None:
    """One plan view per plate, in its own coordinates (``x`` across from the
    left rail, ``y`` up the plate, the lower edge at ``y = 0``): outline,
    fences (face and tip) and the part's footprint after each fence, to scale,
    so that part and fences stay visible however long the cascade is."""
    from scipy.spatial import ConvexHull

    hv = np.asarray(part.hull_vertices)
    D = float(np.max(np.linalg.norm(hv[:, None, :] - hv[None, :, :], axis=2)))
    ncol = gs.ncols
    for i, p in enumerate(lay):
        a2 = fig.add_subplot(gs[1 + i // ncol, i % ncol])
        W, L = float(p["width"]), float(p["length"])
        a2.fill([0, W, W, 0], [0, 0, L, L], color=(0.75, 0.75, 0.78, 0.45), ec="#555")
        for fe in p["fences"]:
            q = np.asarray(fe.get("points") or [], dtype=np.float64)
            if len(q) >= 2:
                a2.plot(q[:, 0], q[:, 1], color="#d9731f", lw=2.5, solid_capstyle="round")
        for foot in feet[i]:
            try:
                ring = foot[ConvexHull(foot).vertices]
            except Exception:  # noqa: BLE001 - a degenerate footprint: skip it
                continue
            a2.fill(ring[:, 0], ring[:, 1], color="#4c8bd6", alpha=0.8, ec="#1f4e8c", lw=0.6)
        lp = p.get("landing_point")
        if lp is not None and i > 0:
            a2.plot([lp[0]], [lp[1]], marker="x", color="#d62728")
        a2.set_aspect("equal")
        a2.set_title(f"plate {i + 1}: slope {math.degrees(float(p['slope'])):.0f}°, "
                     f"{L / D:.1f} x {W / D:.1f} D", fontsize=8)
        a2.tick_params(labelsize=6)
        a2.set_xlabel(f"x ({part.units})", fontsize=7)
        a2.set_ylabel(f"y, up the plate ({part.units})", fontsize=7)
