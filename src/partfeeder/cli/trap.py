"""``partfeeder trap PART``: design or analyse bowl-feeder traps (spec ch. 6)."""

from __future__ import annotations

import functools
import json
import math
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from partfeeder.cli.common import (
    FaceOption,
    PlaneOption,
    SolidOption,
    console,
    deg,
    emit_json,
    guarded,
    length,
)
from partfeeder.errors import InvalidInput
from partfeeder.tolerance import ORIENTATION

__all__ = ["register", "trap_table"]


def trap_table(d: Any) -> Table:
    """Summary: orientation, distance of the centre of mass from the railing,
    fed or rejected, where it falls."""
    t = Table(title=f"{d.kind} trap: every stable orientation (exact analysis, spec 6.2)")
    t.add_column("orientation", justify="right")
    u = d.part.units
    t.add_column(f"centre of mass from railing ({u})", justify="right")
    t.add_column("result", justify="left")
    t.add_column(f"falls at x ({u}, centre of mass)", justify="right")
    t.add_column("analysis", justify="left")
    t.add_column("P(arrives)", justify="right")
    from partfeeder.throughput import orientation_probabilities

    probs = orientation_probabilities(d.part)
    for v, p in zip(d.verdicts, d.placements, strict=True):
        pr = next((q for o, q in probs if abs(math.remainder(o - v.orientation, 2 * math.pi))
                   < ORIENTATION), math.nan)
        t.add_row(deg(v.orientation), _num(p.com[1], d.part.scale),
                  "[green]fed[/]" if v.fed else "[red]rejected[/]",
                  "—" if v.falls_at is None else _num(v.falls_at, d.part.scale), v.method,
                  f"{pr:.1%}")
    return t


def _write(out: Path, d: Any, data: dict[str, Any]) -> list[str]:
    out.mkdir(parents=True, exist_ok=True)
    name = f"trap-{d.kind}"
    (out / f"{name}.json").write_text(json.dumps(data, indent=2))
    files = [f"{name}.json"]
    from partfeeder.io.trap_dxf import write_trap_dxf
    from partfeeder.render.traps import plot_trap_design, plot_trap_region

    files.append(write_trap_dxf(d.trap, out / f"{name}.dxf", units=d.part.units).name)
    from partfeeder.cad.export import write_trap_cad

    files += [p.name for p in write_trap_cad(out, d, units=d.part.units,
                                             model=str(data.get("model", "")))]
    files += [p.name for p in plot_trap_design(d, out / name)]
    if d.kind in ("canyon", "balcony-pair") and d.region.get("polygons"):
        files += [p.name for p in plot_trap_region(d, out / f"{name}-region")]
    return files


def register(app: typer.Typer) -> None:
    @app.command("trap")
    @guarded
    def trap_cmd(
        part_file: Annotated[Path, typer.Argument(help="Part file: .json, .dxf, .svg or .step")],
        kind: Annotated[str | None, typer.Option(
            "--kind",
            help="balcony | reverse-balcony | balcony-pair | gap | canyon | slot | polygon | "
            "any (every kind but polygon; the best by --choose); no default: required unless "
            "--analyse",
        )] = None,
        analyse_file: Annotated[Path | None, typer.Option(
            "--analyse", help="Analyse the trap in this JSON file instead of designing "
            "(default: design one with --kind).")] = None,
        track_width: Annotated[float | None, typer.Option(
            "--track-width",
            help="Track width, in the part's units (default: 1.25 x the tallest stable "
                 "orientation).",
        )] = None,
        feed: Annotated[float | None, typer.Option(
            "--feed", help="Feed this stable orientation (degrees, as printed); default: the "
            "one with the largest margin.")] = None,
        vertices: Annotated[int, typer.Option(
            "--vertices", help="Polygon traps: at most this many vertices.")] = 4,
        seed: Annotated[int, typer.Option("--seed", help="Polygon traps: search seed.")] = 0,
        choose: Annotated[str, typer.Option(
            "--choose", help="margin | yield: which orientation (and, with --kind any, which "
            "kind) to feed; yield = the most probable orientation a trap can feed.")
        ] = "margin",
        speed: Annotated[float | None, typer.Option(
            "--speed", help="Track conveying speed for the feed rate, part units/s (default: "
            "50 mm/s).")] = None,
        spacing: Annotated[float | None, typer.Option(
            "--spacing", help="Part spacing on the track, centre to centre, part units "
            "(default: 2 part diameters).")] = None,
        jam_check: Annotated[int, typer.Option(
            "--jam-check", help="Jam rule: N MuJoCo track runs per orientation; a design "
            "jamming in > 5 % of some orientation's runs is refused (with --choose yield / "
            "--kind any the next candidate is taken). 0: off.")] = 0,
        json_out: Annotated[bool, typer.Option("--json", help="Print the design as JSON.")] = False,
        out: Annotated[Path | None, typer.Option(
            "--out", help="Write JSON, DXF and figures here (default: nothing written).")] = None,
        chord_tolerance: Annotated[float, typer.Option(
            help="Chord tolerance for arcs in DXF/SVG, in the part's units.")] = 0.05,
        solid: SolidOption = None,
        face: FaceOption = None,
        plane: PlaneOption = "xy",
    ) -> None:
        """Trap that feeds exactly one stable orientation on a vibratory-bowl track."""
        from partfeeder.devices import get_device
        from partfeeder.devices.trap import analyse_trap
        from partfeeder.io.parts import load_part
        from partfeeder.traps.model import MODEL

        part = load_part(part_file, chord_tolerance=chord_tolerance, solid=solid,
                         face=face, plane=plane)
        if (kind is None) == (analyse_file is None):
            raise InvalidInput("give exactly one of --kind KIND (design) or --analyse TRAP.json")
        if analyse_file is not None:
            r = analyse_trap(part, analyse_file, track_width=track_width, speed=speed,
                             spacing=spacing)
        else:
            r = get_device("trap").design(part, kind=kind, track_width=track_width, feed=feed,
                                          vertices=vertices, seed=seed, choose=choose,
                                          speed=speed, spacing=spacing, jam_check=jam_check)
        d, data, tt = r.raw, r.to_json(), r.extras["tolerance"]
        cands = r.extras.get("candidates", [])
        files = _write(out, d, data) if out is not None else []
        if json_out:
            emit_json(data)
            return
        console.print(f"[bold]{part.name}[/]: {part.n} vertices, {len(d.placements)} stable "
                      f"orientations up to period {deg(d.period)}; track width "
                      f"{length(d.track_width, part.units)}")
        console.print(f"{d.kind} trap: {parameters_text(d.parameters, part.units, part.scale)}")
        console.print(trap_table(d))
        if d.verified:
            console.print(f"[green]feeds only {deg(d.fed_orientation)}[/] — verified by the "
                          f"exact analysis in the model: {MODEL}")
            if d.region:
                console.print(f"feasible region: {_region_text(d)}")
            if tt is not None:
                L = functools.partial(length, units=part.units, scale=part.scale)
                console.print(f"tolerance: the trap may grow by {L(tt['grow'])}, shrink by "
                              f"{L(tt['shrink'])}" + (
                                  f", shift {L(tt['shift_up'])} away from / "
                                  f"{L(tt['shift_down'])} towards the railing"
                                  if tt["shift_up"] is not None else "") + " and still feed "
                              "only this orientation")
                from partfeeder.fragile import trap_tolerance_warning

                w = trap_tolerance_warning(tt, part.scale, part.units)
                if w:
                    console.print(f"[yellow]warning: {w}[/]")
        else:
            fed = [deg(v.orientation) for v in d.verdicts if v.fed]
            console.print(f"[red]no feeding property[/]: fed orientations: "
                          f"{', '.join(fed) if fed else 'none'}")
        from partfeeder.throughput import FeedRate

        fr = data["feed_rate"]
        console.print(FeedRate(fr["speed"], fr["spacing"], fr["yield"], fr["basis"])
                      .text(part.units))
        for w in data["track_warnings"]:
            console.print(f"[yellow]on a vibrating track: {w}[/] (docs/traps.md)")
        if cands:
            console.print(f"chosen by {choose} among {len(cands)} designs: " + "; ".join(
                f"{c.kind} feeding {deg(c.orientation)} (yield {c.yield_:.1%}, margin "
                f"{length(c.margin, part.units, part.scale)}"
                f"{'' if c.buildable else ', below the physical limit'})"
                for c in cands[:6]))

        if files:
            console.print(f"written to {out}: {', '.join(files)}")


def _num(v: float, scale: float) -> str:
    """A length without its unit (the column header has it)."""
    return length(v, "", scale).strip()


def parameters_text(params: dict[str, Any], units: str, scale: float) -> str:
    """A trap's parameters for people: lengths with units at sensible
    precision, a polygon as its vertex count and extent.

    >>> parameters_text({"lower": 2.1e-15, "upper": 17.980629012452866}, "mm", 60.0)
    'lower 0 mm, upper 17.98 mm'
    >>> parameters_text({"balcony": {"width": 3.0}, "reverse_balcony": {"width": 4.5}}, "mm", 60)
    'balcony width 3 mm, reverse balcony width 4.5 mm'
    """
    out = []
    for k, v in params.items():
        name = k.replace("_", " ")
        if k == "vertices" and isinstance(v, list):
            xs = [float(p[0]) for p in v]
            ys = [float(p[1]) for p in v]
            out.append(f"{len(v)} vertices, {length(max(xs) - min(xs), units, scale)} along x "
                       f"{length(max(ys) - min(ys), units, scale)} across (--json for "
                       f"the coordinates)")
        elif isinstance(v, dict):
            out += [f"{name} {kk.replace('_', ' ')} {length(float(vv), units, scale)}"
                    for kk, vv in v.items()]
        elif isinstance(v, int | float):
            out.append(f"{name} {length(float(v), units, scale)}")
        else:
            out.append(f"{name} {v}")
    return ", ".join(out)


#: the search statistics of a region, for people
_REGION_WORDS = {"k": "vertices", "candidates_feeding_one": "candidate traps feeding one "
                 "orientation", "seeds": "search starts"}


def _region_text(d: Any) -> str:
    L = functools.partial(length, units=d.part.units, scale=d.part.scale)
    r = d.region
    margin = f"margin {L(d.margin)}"
    if "interval" in r:
        lo, hi = r["interval"]
        return (f"[{L(lo)}, {L(hi)})" if r.get("closed") == "left" else
                f"({L(lo)}, {L(hi)}]") + f", {margin}"
    if "polygons" in r:
        return f"{len(r['polygons'])} polygon(s) in ({', '.join(r['axes'])}), {margin}"
    if "slabs" in r:
        return f"{len(r['slabs'])} slab polygons in (lower, upper) by length, {margin}"
    return "searched: " + ", ".join(f"{v} {_REGION_WORDS.get(k, k.replace('_', ' '))}"
                                    for k, v in r.items())


_ = math
