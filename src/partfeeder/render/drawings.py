"""Dimensioned workshop drawings (PDF and SVG) of fence belts, trap inserts and
plate cascades.

Every dimension written on a drawing is also a text element of the SVG with
the id ``dim:<item>:<quantity>`` (for example ``dim:fence2:angle``), so that a
drawing can be checked against its design JSON by a program; the numbers are
lengths in the part's units with one decimal and angles in degrees with two.
A title block names the part, the design, its parameters, the units and the
model the design was verified in.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from partfeeder.render._common import EDGE, PART, pyplot

if TYPE_CHECKING:  # pragma: no cover
    from partfeeder.feeders.fences.layout import BeltLayout
    from partfeeder.traps.model import Trap

__all__ = [
    "fence_drawing",
    "trap_drawing",
    "plates_drawing",
    "read_drawing_dimensions",
    "length_text",
    "angle_text",
]


def length_text(v: float) -> str:
    """A length as written on drawings: one decimal."""
    return f"{v:.1f}"


def angle_text(rad: float) -> str:
    """An angle (radians) as written on drawings: degrees, two decimals."""
    d = math.degrees(rad)
    return f"{0.0 if abs(d) < 0.005 else d:.2f}°"


def _text(ax: Any, x: float, y: float, s: str, gid: str | None = None, **kw: Any) -> Any:
    kw.setdefault("fontsize", 7)
    t = ax.text(x, y, s, **kw)
    if gid is not None:
        t.set_gid(gid)
    return t


def _dim(ax: Any, p: Sequence[float], q: Sequence[float], label: str, gid: str,
         offset: Sequence[float] = (0.0, 0.0), rotate: bool = True) -> None:
    """A dimension line from ``p`` to ``q`` (offset by ``offset``) with arrows,
    extension lines and its value in the middle."""
    p = np.asarray(p, dtype=float)  # type: ignore[assignment]
    q = np.asarray(q, dtype=float)  # type: ignore[assignment]
    o = np.asarray(offset, dtype=float)
    a, b = p + o, q + o
    for s, e in ((p, a), (q, b)):
        if np.linalg.norm(e - s) > 0:
            ax.plot([s[0], e[0]], [s[1], e[1]], color="0.55", lw=0.4)
    ax.annotate("", xy=tuple(b), xytext=tuple(a),
                arrowprops={"arrowstyle": "<->", "lw": 0.6, "color": "0.2",
                            "shrinkA": 0, "shrinkB": 0})
    m = 0.5 * (a + b)
    ang = math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) if rotate else 0.0
    if ang > 90:
        ang -= 180
    elif ang < -90:
        ang += 180
    _text(ax, float(m[0]), float(m[1]), label, gid, ha="center", va="bottom", rotation=ang,
          rotation_mode="anchor", color="0.1")


def _title_block(fig: Any, title: str, rows: Sequence[tuple[str, str]]) -> None:
    ax = fig.add_axes((0.55, 0.015, 0.44, 0.035 + 0.022 * len(rows)))
    ax.set_axis_off()
    ax.add_patch(__import__("matplotlib").patches.Rectangle((0, 0), 1, 1, fill=False, lw=0.8,
                                                              transform=ax.transAxes))
    n = len(rows) + 1
    ax.text(0.02, 1 - 0.5 / n, title, fontsize=8, weight="bold", va="center",
            transform=ax.transAxes, gid="title")
    for i, (k, v) in enumerate(rows, start=1):
        y = 1 - (i + 0.5) / n
        ax.plot([0, 1], [1 - i / n, 1 - i / n], color="0.6", lw=0.4, transform=ax.transAxes)
        ax.text(0.02, y, k, fontsize=6.5, va="center", transform=ax.transAxes)
        ax.text(0.38, y, v, fontsize=6.5, va="center", transform=ax.transAxes,
                gid=f"title:{k}")


def _save(fig: Any, base: str | Path) -> list[Path]:
    import matplotlib

    base = Path(base)
    base.parent.mkdir(parents=True, exist_ok=True)
    out = []
    with matplotlib.rc_context({"svg.fonttype": "none", "pdf.fonttype": 42}):
        for ext in ("pdf", "svg"):
            p = base.with_suffix(f".{ext}")
            fig.savefig(p, metadata={"Creator": "partfeeder"} if ext == "pdf" else None)
            out.append(p)
    pyplot().close(fig)
    return out


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("partfeeder")
    except Exception:  # noqa: BLE001 - metadata missing in a source checkout
        return "dev"


def fence_drawing(
    layout: BeltLayout,
    base: str | Path,
    *,
    part_name: str,
    units: str,
    hardware: Any,
    parameters: Sequence[tuple[str, str]] = (),
    model: str = "",
) -> list[Path]:
    """Top view of the belt section with every fence dimensioned (``hardware``
    a :class:`partfeeder.cad.solids.FenceHardware`): its mount
    position along the rail (from the belt's downstream end), fence angle,
    straight length and tip radius; belt width and length; a title block.

    Returns the PDF and SVG paths.
    """
    plt = pyplot()
    import matplotlib.patches as mpatches

    W, L = float(layout.belt_width), float(layout.belt_length)
    fig = plt.figure(figsize=(8.27, 11.69))  # A4 portrait
    ax = fig.add_axes((0.08, 0.31, 0.84, 0.64))
    ax.set_aspect("equal")
    rw = hardware.rail_width
    ax.add_patch(mpatches.Rectangle((0, 0), W, L, fc="#f1f3f5", ec="0.3", lw=0.8))
    for x0 in (-rw, W):
        ax.add_patch(mpatches.Rectangle((x0, 0), rw, L, fc="0.8", ec="0.4", lw=0.5))
    first = layout.fences[0]
    ex0 = 0.0 if first.side == "left" else W - layout.entry_width
    ax.add_patch(mpatches.Rectangle((ex0, layout.entry_y), layout.entry_width,
                                    L - layout.entry_y, fc="none", ec="#2b8a3e", lw=0.6,
                                    ls="--"))
    _text(ax, ex0 + 0.5 * layout.entry_width, L - 0.02 * L, "entry zone", ha="center",
          va="top", color="#2b8a3e")
    gap = 0.06 * max(W, 0.25 * L)
    for k, f in enumerate(layout.fences, start=1):
        out = f.outline(thickness=float(layout.thickness), belt_width=W)
        ax.add_patch(mpatches.Polygon(out, closed=True, fc=PART, ec=EDGE, lw=0.6))
        pts = np.asarray(f.points)
        ax.plot(pts[:, 0], pts[:, 1], color=EDGE, lw=1.0)
        mx, my = f.mount
        left = f.side == "left"
        xd = -rw - gap * (0.6 + 0.5 * (k % 2)) if left else W + rw + gap * (0.6 + 0.5 * (k % 2))
        _dim(ax, (mx, 0.0), (mx, my), length_text(f.position), f"dim:fence{k}:position",
             offset=(xd - mx, 0.0))
        d = np.asarray(f.direction)
        ts = np.asarray(f.tip_start)
        nrm = np.array([-d[1], d[0]]) * (1 if left else -1)
        _dim(ax, (mx, my), tuple(ts), length_text(f.length), f"dim:fence{k}:length",
             offset=tuple(-0.35 * gap * nrm))
        # angle: between the upstream direction and the fence normal
        _text(ax, mx + (0.15 * gap if left else -0.15 * gap), my + 0.25 * gap,
              angle_text(f.angle), f"dim:fence{k}:angle", ha="left" if left else "right",
              color="#c92a2a")
        ex, ey = f.exit_point
        _text(ax, float(ts[0]), float(ts[1]) - 0.2 * gap, "R " + length_text(f.tip_radius),
              f"dim:fence{k}:tip_radius", ha="center", va="top", color="#862e9c")
        _text(ax, float(ex), float(ey) - 0.45 * gap, f"fence {k} ({f.side})", ha="center",
              va="top", weight="bold")
    _dim(ax, (0.0, 0.0), (W, 0.0), length_text(W), "dim:belt:width", offset=(0.0, -gap))
    _dim(ax, (W + rw, 0.0), (W + rw, L), length_text(L), "dim:belt:length",
         offset=(2.2 * gap, 0.0))
    ax.annotate("belt motion", xy=(0.5 * W, 0.02 * L), xytext=(0.5 * W, 0.12 * L),
                ha="center", fontsize=7,
                arrowprops={"arrowstyle": "-|>", "color": "0.3", "lw": 0.8})
    ax.set_xlim(-rw - 2.5 * gap, W + rw + 3.5 * gap)
    ax.set_ylim(-2.0 * gap, L + gap)
    ax.set_xlabel(f"x across the belt from the left rail ({units})")
    ax.set_ylabel(f"y along the belt, upstream positive ({units})")
    ax.set_title(f"Fence belt for {part_name}: top view, all dimensions in {units}", fontsize=9)
    rows = [("part", part_name), ("units", units), ("fences", str(len(layout.fences))),
            ("belt", f"{length_text(W)} x {length_text(L)}"),
            ("fence plate", f"thickness {length_text(layout.thickness)}, height "
             f"{length_text(hardware.height)}, clearance {length_text(hardware.clearance)}"),
            ("mounting holes", f"2 x dia {length_text(hardware.hole_diameter)} per fence"),
            *parameters]
    if model:
        rows.append(("verified in", model[:70]))
    rows.append(("drawn by", f"partfeeder {_version()}"))
    _title_block(fig, "Fence design: belt section", rows)
    return _save(fig, base)


def trap_drawing(
    trap: Trap,
    base: str | Path,
    *,
    part_name: str,
    units: str,
    kind: str,
    parameters: dict[str, float],
    track_thickness: float,
    extra: Sequence[tuple[str, str]] = (),
    model: str = "",
) -> list[Path]:
    """Top view of the track insert with the cut-out: the trap parameters
    (``dim:trap:<name>``), the track width, every cut-out vertex in a table,
    and a title block.  Returns the PDF and SVG paths."""
    plt = pyplot()
    import matplotlib.patches as mpatches
    import shapely

    W = float(trap.track_width)
    xs = np.concatenate([T[:, 0] for T in trap.polygons])
    m = 0.5 * W
    x0, x1 = float(xs.min()) - m, float(xs.max()) + m
    fig = plt.figure(figsize=(11.69, 8.27))  # A4 landscape
    ax = fig.add_axes((0.07, 0.35, 0.86, 0.58))
    ax.set_aspect("equal")
    ax.add_patch(mpatches.Rectangle((x0, 0), x1 - x0, W, fc="#f1f3f5", ec="0.3", lw=0.8))
    ax.add_patch(mpatches.Rectangle((x0, -0.1 * W), x1 - x0, 0.1 * W, fc="0.75", ec="0.4",
                                    lw=0.5))
    _text(ax, x0 + 0.01 * (x1 - x0), -0.05 * W, "railing", va="center")
    strip = shapely.box(x0, 0, x1, W)
    verts: list[tuple[float, float]] = []
    for T in trap.polygons:
        g = shapely.Polygon(T).intersection(strip)
        for piece in getattr(g, "geoms", [g]):
            if piece.geom_type != "Polygon" or piece.is_empty:
                continue
            c = np.asarray(piece.exterior.coords)[:-1]
            ax.add_patch(mpatches.Polygon(c, closed=True, fc="white", ec="#c92a2a", lw=1.0,
                                          hatch="//"))
            verts.extend((float(a), float(b)) for a, b in c)
    gap = 0.12 * W
    _dim(ax, (x1, 0.0), (x1, W), length_text(W), "dim:track:width", offset=(gap, 0.0))
    bx0, by0 = float(min(v[0] for v in verts)), float(min(v[1] for v in verts))
    bx1, by1 = float(max(v[0] for v in verts)), float(max(v[1] for v in verts))
    for i, (name, val) in enumerate(sorted(parameters.items())):
        # a dimension along the track for lengths, across it for widths
        if name in ("length",):
            _dim(ax, (bx0, W), (bx0 + val, W), length_text(val), f"dim:trap:{name}",
                 offset=(0.0, (1.2 + i) * gap))
        else:
            _dim(ax, (x0 + 0.5 * gap * (i + 1), 0.0), (x0 + 0.5 * gap * (i + 1), val),
                 length_text(val), f"dim:trap:{name}", offset=(0.0, 0.0))
    del by0, bx1, by1
    ax.set_xlim(x0 - gap, x1 + 2.5 * gap)
    ax.set_ylim(-0.3 * W, W + (2 + len(parameters)) * gap)
    ax.set_xlabel(f"x along the track, direction of motion positive ({units})")
    ax.set_ylabel(f"y across the track from the railing ({units})")
    ax.set_title(f"{kind} trap for {part_name}: track insert, top view, dimensions in {units}",
                 fontsize=9)
    tab = fig.add_axes((0.07, 0.02, 0.42, 0.26))
    tab.set_axis_off()
    shown = verts[:16]
    cells = [[str(i + 1), length_text(a), length_text(b)] for i, (a, b) in enumerate(shown)]
    if cells:
        t = tab.table(cellText=cells, colLabels=["vertex", f"x ({units})", f"y ({units})"],
                      loc="upper left", cellLoc="right")
        t.auto_set_font_size(False)
        t.set_fontsize(6.5)
    rows = [("part", part_name), ("units", units), ("trap", kind),
            *((k, length_text(v)) for k, v in sorted(parameters.items())),
            ("track width", length_text(W)), ("insert depth", length_text(track_thickness)),
            *extra]
    if model:
        rows.append(("verified in", model[:70]))
    rows.append(("drawn by", f"partfeeder {_version()}"))
    _title_block(fig, "Bowl-feeder trap insert", rows)
    return _save(fig, base)


def plates_drawing(
    plates: Sequence[dict[str, Any]],
    base: str | Path,
    *,
    part_name: str,
    units: str,
    thickness: float,
    fence_height: float,
    model: str = "",
) -> list[Path]:
    """Each plate in its own frame (top view onto the plate) with its fences
    dimensioned as on a belt, and a table of every plate's slope, heading,
    length, width and drop from the previous plate (``dim:plate<i>:<q>``)."""
    plt = pyplot()
    import matplotlib.patches as mpatches

    from partfeeder.feeders.fences.layout import PlacedFence

    n = len(plates)
    cols = min(n, 3)
    rws = math.ceil(n / cols)
    fig = plt.figure(figsize=(11.69, 8.27))
    top = np.array([float(np.asarray(p["origin"])[2]) for p in plates])
    for i, p in enumerate(plates, start=1):
        ax = fig.add_axes((0.05 + (i - 1) % cols * 0.32, 0.42 + (rws - 1 - (i - 1) // cols)
                           * 0.5 / rws, 0.27, 0.46 / rws))
        ax.set_aspect("equal")
        W, L = float(p["width"]), float(p["length"])
        ax.add_patch(mpatches.Rectangle((0, 0), W, L, fc="#f1f3f5", ec="0.3", lw=0.6))
        for k, fd in enumerate(p["fences"], start=1):
            pf = PlacedFence(fd["side"], float(fd["angle"]), float(fd["position"]),
                             float(fd["length"]), float(fd["tip_radius"]),
                             float(fd["exit_angle"]), str(fd["tip"]), float(fd["tip_scale"]),
                             np.asarray(fd["points"], dtype=np.float64))
            ax.add_patch(mpatches.Polygon(pf.outline(thickness=thickness, belt_width=W),
                                          closed=True, fc=PART, ec=EDGE, lw=0.5))
            mx, my = pf.mount
            _text(ax, mx, my, f"{k}: {angle_text(pf.angle)} @ {length_text(pf.position)}",
                  f"dim:plate{i}fence{k}:angle_position", fontsize=5.5,
                  ha="left" if pf.side == "left" else "right")
        ax.set_xlim(-0.1 * W, 1.1 * W)
        ax.set_ylim(-0.1 * L, 1.05 * L)
        ax.tick_params(labelsize=5)
        ax.set_title(f"plate {i} ({units})", fontsize=7)
    tab = fig.add_axes((0.05, 0.03, 0.48, 0.3))
    tab.set_axis_off()
    cells = []
    for i, p in enumerate(plates, start=1):
        drop = 0.0 if i == 1 else float(top[i - 2] - top[i - 1])
        vals = {"slope": angle_text(float(p["slope"])), "heading": angle_text(float(p["heading"])),
                "length": length_text(float(p["length"])), "width": length_text(float(p["width"])),
                "drop": length_text(drop), "fences": str(len(p["fences"]))}
        cells.append([str(i), *vals.values()])
        # machine-readable copies of the table cells
        for q, v in vals.items():
            _text(fig.axes[i - 1], 0.0, 0.0, v, f"dim:plate{i}:{q}", alpha=0.0, fontsize=1)
    t = tab.table(cellText=cells, colLabels=["plate", "slope", "heading", f"length ({units})",
                                             f"width ({units})", f"drop ({units})", "fences"],
                  loc="upper left", cellLoc="right")
    t.auto_set_font_size(False)
    t.set_fontsize(6.5)
    rows = [("part", part_name), ("units", units), ("plates", str(n)),
            ("plate thickness", length_text(thickness)),
            ("fence height", length_text(fence_height))]
    if model:
        rows.append(("verified in", model[:70]))
    rows.append(("drawn by", f"partfeeder {_version()}"))
    _title_block(fig, "Plates with fences", rows)
    return _save(fig, base)


def read_drawing_dimensions(svg: str | Path) -> dict[str, str]:
    """The dimension texts of a drawing's SVG by id (``dim:...`` and
    ``title:...``), for checking a drawing against its design."""
    import xml.etree.ElementTree as ET

    root = ET.parse(str(svg)).getroot()
    out: dict[str, str] = {}
    for g in root.iter():
        gid = g.get("id", "")
        if gid.startswith(("dim:", "title:")):
            txt = "".join(t for el in g.iter() if el.tag.endswith("text")
                          for t in el.itertext()).strip()
            out[gid] = txt
    return out
