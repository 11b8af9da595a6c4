"""Plumbing shared by every figure module: the headless pyplot, saving a
figure as PNG + SVG, degree axes, and the palette."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["pyplot", "save", "deg_axis", "num", "scale_bar", "PART", "EDGE", "STABLE",
           "UNSTABLE"]

#: palette shared by the figures
PART = "#a5d8ff"
EDGE = "#1864ab"
STABLE = "#2b8a3e"
UNSTABLE = "#c92a2a"


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the headless Agg backend (imported lazily)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig: Any, base: str | Path, dpi: int = 150) -> list[Path]:
    """Write ``base.png`` and ``base.svg`` (a ``.png``/``.svg`` suffix on
    ``base`` is dropped first), close the figure, return both paths."""
    base = Path(base)
    if base.suffix.lower() in (".png", ".svg"):
        base = base.with_suffix("")
    base.parent.mkdir(parents=True, exist_ok=True)
    out = [base.with_name(base.name + ".png"), base.with_name(base.name + ".svg")]
    fig.savefig(out[0], dpi=dpi, bbox_inches="tight")
    fig.savefig(out[1], bbox_inches="tight")
    pyplot().close(fig)
    return out


def deg_axis(ax: Any, axis: str = "x") -> None:
    """Label an axis of angles 0..360 in degrees every 45°."""
    ticks = np.arange(0, 361, 45)
    if axis == "x":
        ax.set_xlim(0, 360)
        ax.set_xticks(ticks)
        ax.set_xticklabels([f"{t}°" for t in ticks])
    else:
        ax.set_ylim(0, 360)
        ax.set_yticks(ticks)
        ax.set_yticklabels([f"{t}°" for t in ticks])


def num(v: float, scale: float = 1.0) -> str:
    """A number for a figure label: three significant figures, one decimal
    from 100 up, and rounding noise (below the length tolerance of
    :data:`~partfeeder.tolerance.DEFAULT_TOLERANCE` relative to ``scale``)
    shown as 0.

    >>> num(8.13e-16, scale=80.0), num(24.4999), num(1957.04), num(0.01234)
    ('0', '24.5', '1957.0', '0.0123')
    """
    from partfeeder.tolerance import DEFAULT_TOLERANCE

    if abs(v) <= DEFAULT_TOLERANCE.length * abs(scale):
        return "0"
    return f"{v:.1f}" if abs(v) >= 100 else f"{v:.3g}"


def scale_bar(ax: Any, size: float, units: str, x: float, y: float) -> float:
    """Draw a scale bar of a round length (1, 2 or 5 times a power of ten,
    about half of ``size``) starting at ``(x, y)`` in data units, labelled
    with its length and ``units``, on a picture without axes; returns the
    length.

    >>> import matplotlib; _ = matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> scale_bar(ax, 66.0, "mm", 0.0, 0.0), ax.texts[0].get_text()
    (20.0, '20 mm')
    >>> plt.close(fig)
    """
    import math

    target = (size if size > 0 else 1.0) / 2
    p = 10 ** math.floor(math.log10(target))
    length = max((m * p for m in (1, 2, 5) if m * p <= target), default=p)
    ax.plot([x, x + length], [y, y], color="black", lw=2, solid_capstyle="butt", zorder=8)
    ax.text(x + length / 2, y, f"{length:g} {units}", ha="center", va="bottom", fontsize=7,
            zorder=8)
    return float(length)
