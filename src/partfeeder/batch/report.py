"""The report of a batch: ``report.md`` with figures (PNG and SVG).

Sections: the share of the catalogue each device feeds (with a bar chart),
plan lengths per device (histograms), the hardest parts (fed by the fewest
devices; the smallest margins; the longest feeders in part diameters) and
every error.  Angles for people are in degrees; the tables keep radians.
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from partfeeder.batch.tasks import ERROR, FEASIBLE, INFEASIBLE, NOT_APPLICABLE

__all__ = ["device_summary", "write_report", "hardest_parts"]

_TOP = 10


def device_summary(rows: Sequence[dict[str, Any]], devices: Sequence[str]) -> list[dict[str, Any]]:
    """Per device: parts it applies to, feasible, infeasible, errors, share
    fed (of the parts it applies to that could be read), plan lengths.

    Examples
    --------
    >>> rows = [{"device": "push", "status": "feasible", "plan_length": 3, "min_margin": 0.1},
    ...         {"device": "push", "status": "infeasible"}]
    >>> s = device_summary(rows, ["push"])[0]
    >>> s["feasible"], s["share"], s["median_length"]
    (1, 0.5, 3)
    """
    out = []
    for d in devices:
        rs = [r for r in rows if r["device"] == d]
        n = {k: sum(r["status"] == k for r in rs) for k in (FEASIBLE, INFEASIBLE, ERROR,
                                                            NOT_APPLICABLE)}
        judged = n[FEASIBLE] + n[INFEASIBLE]
        lengths = [int(r["plan_length"]) for r in rs
                   if r["status"] == FEASIBLE and r.get("plan_length") is not None]
        margins = [float(r["min_margin"]) for r in rs
                   if r["status"] == FEASIBLE and r.get("min_margin") is not None]
        secs = [float(r["seconds"]) for r in rs if r.get("seconds") is not None
                and r["status"] in (FEASIBLE, INFEASIBLE)]
        out.append({
            "device": d, "applies": len(rs) - n[NOT_APPLICABLE], "feasible": n[FEASIBLE],
            "infeasible": n[INFEASIBLE], "errors": n[ERROR],
            "share": n[FEASIBLE] / judged if judged else math.nan,
            "lengths": lengths,
            "median_length": statistics.median(lengths) if lengths else None,
            "max_length": max(lengths) if lengths else None,
            "median_margin": statistics.median(margins) if margins else None,
            "median_seconds": statistics.median(secs) if secs else None,
        })
    return out


def hardest_parts(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Readable parts, hardest first: by the share of the devices that apply
    to them that feed them, then by how few feed them, then by id."""
    by: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        by[r["part_id"]].append(r)
    out = []
    for pid, rs in by.items():
        judged = [r for r in rs if r["status"] in (FEASIBLE, INFEASIBLE)]
        if not judged:
            continue
        out.append({"part_id": pid, "fed": [r["device"] for r in judged if r["feasible"]],
                    "not_fed": [(r["device"], r.get("reason") or "") for r in judged
                                if not r["feasible"]]})
    out.sort(key=lambda p: (len(p["fed"]) / (len(p["fed"]) + len(p["not_fed"])),
                            len(p["fed"]), p["part_id"]))
    return out


def _fmt(x: Any, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, float):
        return f"{x:.{digits}g}"
    return str(x)


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _figures(summary: list[dict[str, Any]], out: Path) -> list[Path]:
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
        from matplotlib.ticker import MaxNLocator
    except ImportError:  # pragma: no cover - matplotlib is a core dependency
        return []
    figs = out / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    names = [s["device"] for s in summary]
    fig, ax = plt.subplots(figsize=(max(4.0, 0.9 * len(names) + 2), 3.2))
    shares = [0.0 if not math.isfinite(s["share"]) else 100 * s["share"] for s in summary]
    bars = ax.bar(names, shares, color="#4c78a8")
    for b, s in zip(bars, summary, strict=True):
        ax.annotate(f"{s['feasible']}/{s['feasible'] + s['infeasible']}",
                    (b.get_x() + b.get_width() / 2, b.get_height()), ha="center",
                    va="bottom", fontsize=8)
    ax.set_ylim(0, 110)
    ax.set_ylabel("parts fed (%)")
    ax.set_title("share of the catalogue each device feeds")
    ax.tick_params(axis="x", rotation=30)
    fig.tight_layout()
    for ext in ("png", "svg"):
        p = figs / f"share-fed.{ext}"
        fig.savefig(p, dpi=120)
        written.append(p)
    plt.close(fig)
    with_len = [s for s in summary if s["lengths"]]
    if with_len:
        cols = min(4, len(with_len))
        rws = math.ceil(len(with_len) / cols)
        fig, axes = plt.subplots(rws, cols, figsize=(3.0 * cols, 2.4 * rws), squeeze=False)
        for ax, s in zip(axes.flat, with_len, strict=False):
            lo, hi = min(s["lengths"]), max(s["lengths"])
            ax.hist(s["lengths"], bins=[x - 0.5 for x in range(lo, hi + 2)], color="#f58518")
            ax.set_title(s["device"], fontsize=9)
            ax.set_xlabel("plan length (actions)", fontsize=8)
            ax.set_ylabel("parts", fontsize=8)
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        for ax in list(axes.flat)[len(with_len):]:
            ax.axis("off")
        fig.suptitle("plan lengths of the feasible designs", fontsize=10)
        fig.tight_layout()
        for ext in ("png", "svg"):
            p = figs / f"plan-lengths.{ext}"
            fig.savefig(p, dpi=120)
            written.append(p)
        plt.close(fig)
    return written


def write_report(result: Any) -> list[Path]:
    """Write ``report.md`` and ``figures/`` into the results folder of a
    :class:`partfeeder.batch.run.BatchResult`; returns the files."""
    rows: list[dict[str, Any]] = result.rows
    out: Path = result.out
    summary = device_summary(rows, result.devices)
    figs = _figures(summary, out)
    parts = sorted({r["part_id"] for r in rows})
    kinds = {r["part_id"]: r.get("part_kind") for r in rows if r.get("part_kind")}
    unreadable = [p for p in parts if all(r["status"] == ERROR for r in rows
                                          if r["part_id"] == p)]
    md = ["# partfeeder batch report", ""]
    md.append(f"- catalogue: {len(parts)} parts ({sum(k == 'planar' for k in kinds.values())} "
              f"planar, {sum(k == 'polyhedral' for k in kinds.values())} polyhedral, "
              f"{len(unreadable)} with errors on every device)")
    md.append(f"- devices: {', '.join(result.devices)}")
    md.append(f"- rows: {len(rows)} ({result.computed} computed in this run, {result.reused} "
              f"kept from earlier runs); executor: {result.executor}")
    if result.computed:
        md.append(f"- wall time {result.seconds:.1f} s: {result.rate:.3g} rows per second")
    md.append("- every feasible design was verified in its exact model before it was "
              "written (designs/)")
    md += ["", "## Which devices feed the catalogue", ""]
    md.append("| device | parts | feasible | infeasible | errors | share fed | median / max "
              "plan length | median smallest margin | median s |")
    md.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for s in summary:
        margin = s["median_margin"]
        unit = next((r.get("margin_units") for r in rows if r["device"] == s["device"]
                     and r.get("margin_units")), "rad")
        mtext = "—" if margin is None else (f"{math.degrees(margin):.3g}°" if unit == "rad"
                                            else f"{margin:.3g} {unit}")
        md.append(f"| {s['device']} | {s['applies']} | {s['feasible']} | {s['infeasible']} | "
                  f"{s['errors']} | {_fmt(100 * s['share'] if math.isfinite(s['share']) else None)}"
                  f"% | {_fmt(s['median_length'])} / {_fmt(s['max_length'])} | {mtext} | "
                  f"{_fmt(s['median_seconds'])} |")
    md.append("")
    md.append("Share fed: of the parts a device applies to (planar or polyhedral) that could "
              "be read and designed or proven infeasible.")
    for p in figs:
        if p.suffix == ".png":
            md += ["", f"![{p.stem}](figures/{p.name})"]
    md += ["", "## Hardest parts", "",
           "Fed by the smallest share of the devices that apply to them:", "",
           "| part | fed by | not fed by (reason) |", "|---|---|---|"]
    for h in hardest_parts(rows)[:_TOP]:
        nf = "; ".join(f"{d}: {_cell(why[:90])}" for d, why in h["not_fed"]) or "—"
        md.append(f"| {_cell(h['part_id'])} | {', '.join(h['fed']) or 'none'} | {nf} |")
    feas = [r for r in rows if r["status"] == FEASIBLE and r.get("min_margin") is not None
            and r.get("margin_units") == "rad"]
    if feas:
        md += ["", "Smallest margins (the designs least tolerant of angle errors):", "",
               "| part | device | plan length | smallest margin |", "|---|---|---:|---:|"]
        for r in sorted(feas, key=lambda r: (r["min_margin"], r["part_id"], r["device"]))[:_TOP]:
            md.append(f"| {_cell(r['part_id'])} | {r['device']} | {_fmt(r['plan_length'])} | "
                      f"{math.degrees(r['min_margin']):.3g}° |")
    long = [r for r in rows if r.get("feeder_length_diameters") is not None]
    if long:
        md += ["", "Longest feeders, in part diameters:", "",
               "| part | device | length | part diameter | length / diameter |",
               "|---|---|---:|---:|---:|"]
        for r in sorted(long, key=lambda r: (-r["feeder_length_diameters"], r["part_id"]))[:_TOP]:
            md.append(f"| {_cell(r['part_id'])} | {r['device']} | {_fmt(r['feeder_length'], 4)} "
                      f"{r.get('units') or ''} | {_fmt(r['part_diameter'], 4)} | "
                      f"{r['feeder_length_diameters']:.3g} |")
    phys = [r for r in rows if r.get("physics_success_rate") is not None]
    if phys:
        md += ["", "## Physics", "", "| part | device | runs | success | engine |",
               "|---|---|---:|---:|---|"]
        for r in sorted(phys, key=lambda r: (r["physics_success_rate"], r["part_id"])):
            md.append(f"| {_cell(r['part_id'])} | {r['device']} | {r['physics_trials']} | "
                      f"{100 * r['physics_success_rate']:.0f}% | {r.get('physics_engine')} |")
    errs = [r for r in rows if r["status"] == ERROR]
    grouped: dict[tuple[str, str], list[str]] = defaultdict(list)
    for r in errs:
        grouped[(r["part_id"], r.get("error") or "")].append(r["device"])
    md += ["", f"## Errors ({len(errs)} rows, {len({r['part_id'] for r in errs})} parts)", ""]
    if grouped:
        md += ["| part | devices | error |", "|---|---|---|"]
        for k, ((pid, err), devs) in enumerate(grouped.items()):
            if k == 200:
                md.append(f"| … | | {len(grouped) - 200} more in results.csv |")
                break
            md.append(f"| {_cell(pid)} | {', '.join(devs)} | {_cell(err)} |")
    else:
        md.append("none")
    md.append("")
    (out / "report.md").write_text("\n".join(md), encoding="utf-8")
    return [out / "report.md", *figs]
