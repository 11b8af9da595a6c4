"""``partfeeder jaw3d PART`` and ``partfeeder plates PART``: polyhedral parts
(spec ch. 5): push plans for the generic two-plane jaw and plate-and-fence
designs.  Every plan is verified by the exact simulation of its model from
1000 (``--trials``) uniform random initial orientations plus every stable
orientation before it is printed."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from partfeeder.cli.common import SolidOption, console, deg, emit_json, guarded

__all__ = ["register"]


def _load(part_file: Path, units: str, solid: str | None = None,  # type: ignore[no-untyped-def]
          chord_tolerance: float | None = None):
    from partfeeder.io.mesh import load_polyhedron

    return load_polyhedron(part_file, units=units, solid=solid, chord_tolerance=chord_tolerance)


def _write_outputs(out: Path, stem: str, data: dict[str, Any], model: Any,
                   plot: Callable[[Path], object]) -> None:
    """What ``--out`` writes for a 3D design: ``<stem>.json``, the resting
    poses figure of ``model`` and the design's figure ``plot(out / stem)``."""
    from partfeeder.render.push3d import plot_resting_poses

    out.mkdir(parents=True, exist_ok=True)
    (out / f"{stem}.json").write_text(json.dumps(data, indent=2))
    plot_resting_poses(model, out / "resting-poses")
    plot(out / stem)


def _faces_table(model: Any) -> Table:
    t = Table(title="stable resting facets")
    t.add_column("facet", justify="right")
    t.add_column("outward normal (part frame)")
    t.add_column("stable rolls", justify="right")
    t.add_column("projection symmetry", justify="right")
    for k, f in enumerate(model.faces):
        n = model.part.facets[f].normal
        q = model.symmetry[f]
        t.add_row(
            str(k),
            "(" + ", ".join(f"{x:+.3f}" for x in n) + ")",
            str(model.push[f].n_stable),
            "none" if q == 1 else f"{q}-fold ({deg(2 * math.pi / q)})",
        )
    return t


def _have_mujoco() -> bool:
    try:
        import mujoco  # noqa: F401
    except ImportError:  # pragma: no cover - MuJoCo is optional
        return False
    return True


def _deprecated(old: str, new: str, old_value: float | None, value: float) -> float:
    """The value of an option given under its old name (with a note on
    stderr), else the value under the new name."""
    if old_value is None:
        return value
    from partfeeder.cli.common import err_console

    err_console.print(f"partfeeder: {old} is deprecated; use {new} (same meaning, degrees)")
    return old_value


def _quat(q: list[float]) -> str:
    return " ".join(f"{x:+.3f}" for x in q)


def register(app: typer.Typer) -> None:
    @app.command("jaw3d")
    @guarded
    def jaw3d_cmd(
        part_file: Annotated[
            Path, typer.Argument(help="Polyhedral part: .stl, .obj, .ply, .json or .step")
        ],
        json_out: Annotated[
            bool, typer.Option("--json", help="Print the plan as JSON.")
        ] = False,
        out: Annotated[
            Path | None, typer.Option("--out", help="Also write figures and the JSON here "
                                      "(default: nothing "
            "written).")
        ] = None,
        units: Annotated[str, typer.Option(
            help="Length units of the mesh file: mm, cm, dm, m, um, in, ft, yd, mil or "
            "microinch.")] = "mm",
        solid: SolidOption = None,
        chord_tolerance: Annotated[float | None, typer.Option(
            help="STEP files: largest distance between the surface and its triangles, in "
            "the file's units (default: 0.2% of the solid's size).")] = None,
        trials: Annotated[
            int, typer.Option(help="Random initial orientations for verification.")
        ] = 1000,
        seed: Annotated[int, typer.Option(help="Random seed of the verification.")] = 0,
    ) -> None:
        """Push plan for the generic two-plane jaw (spec 5.2-5.3)."""
        from partfeeder.devices import get_device

        dev = get_device("jaw3d")
        opts = dev.parse_options(trials=trials, seed=seed)
        part = _load(part_file, units, solid, chord_tolerance)
        d = dev.design(part, opts, source=str(part_file))
        plan, data, ver = d.raw, d.to_json(), d.verification
        if out is not None:
            from partfeeder.render.push3d import plot_jaw_plan

            _write_outputs(out, "jaw3d-plan", data, plan.model, lambda f: plot_jaw_plan(plan, f))
        if json_out:
            emit_json(data)
            return
        m = plan.model
        console.print(
            f"[bold]{part.name}[/]: {len(part.hull_vertices)} hull vertices, "
            f"{part.n_facets} hull facets, {len(m.faces)} stable facets, "
            f"{len(m.states)} stable orientations on the jaw"
        )
        console.print(_faces_table(m))
        t = Table(title=f"jaw plan ({plan.method}): {plan.length} applications")
        t.add_column("step", justify="right")
        t.add_column("kind")
        t.add_column("action (w, x, y, z)")
        t.add_column("reorientation a / contact dir. u")
        t.add_column("margin", justify="right")
        t.add_column("poses after", justify="right")
        for k, a in enumerate(plan.actions):
            from partfeeder.geometry.polyhedron import quaternion_from_matrix

            if a.kind == "roll":
                detail = f"a = {deg(a.reorientation)}"
            elif a.kind == "primary":
                u = a.rotation.T[:, 2]
                detail = "u = " + " ".join(f"{x:+.2f}" for x in u)
            else:
                detail = "unknown start"
            t.add_row(
                str(k + 1),
                a.kind,
                _quat(quaternion_from_matrix(a.rotation)),
                detail,
                "—" if a.kind == "first" else deg(a.margin),
                str(len(a.possible)),
            )
        console.print(t)
        console.print(
            f"final orientation {_quat(data['final_orientation'])} on stable facet "
            f"{data['final_face']}, oriented up to {data['oriented_up_to']}"
        )
        console.print(
            f"verified: {ver.starts} initial orientations ({trials} uniform random + every "
            f"stable orientation) in the model: {ver.model}"
        )
        if out is not None:
            console.print(f"figures and JSON written to {out}")

    @app.command("plates")
    @guarded
    def plates_cmd(
        part_file: Annotated[
            Path, typer.Argument(help="Polyhedral part: .stl, .obj, .ply, .json or .step")
        ],
        json_out: Annotated[bool, typer.Option("--json", help="Print the design as JSON.")] = False,
        out: Annotated[
            Path | None, typer.Option("--out", help="Also write figures and the JSON here "
                                      "(default: nothing "
            "written).")
        ] = None,
        units: Annotated[str, typer.Option(
            help="Length units of the mesh file: mm, cm, dm, m, um, in, ft, yd, mil or "
            "microinch.")] = "mm",
        solid: SolidOption = None,
        chord_tolerance: Annotated[float | None, typer.Option(
            help="STEP files: largest distance between the surface and its triangles, in "
            "the file's units (default: 0.2% of the solid's size).")] = None,
        min_slope: Annotated[float, typer.Option(help="Smallest plate slope, degrees.")] = 15.0,
        max_slope: Annotated[float, typer.Option(help="Largest plate slope, degrees.")] = 75.0,
        min_angle: Annotated[float, typer.Option(
            "--min-angle", help="Smallest |fence angle| to the plate's fall line, degrees.")] = 5.0,
        max_angle: Annotated[float, typer.Option(
            "--max-angle", help="Largest |fence angle| to the plate's fall line, degrees.")] = 85.0,
        min_fence: Annotated[float | None, typer.Option(
            "--min-fence", hidden=True, help="Deprecated name of --min-angle.")] = None,
        max_fence: Annotated[float | None, typer.Option(
            "--max-fence", hidden=True, help="Deprecated name of --max-angle.")] = None,
        friction: Annotated[
            float,
            typer.Option(
                help="Part-plate friction coefficient the design must slide with: every "
                "fence keeps 1.5 mu < tan(slope) sin|angle| (docs/plates.md, Friction)."
            ),
        ] = 0.0,
        trials: Annotated[
            int, typer.Option(help="Random initial orientations for verification.")
        ] = 1000,
        seed: Annotated[int, typer.Option(help="Random seed of the verification.")] = 0,
        speed: Annotated[float | None, typer.Option(
            "--speed", help="Feed speed for the feed rate, part units/s (default: 150 mm/s).")
        ] = None,
        spacing: Annotated[float | None, typer.Option(
            "--spacing", help="Part spacing, centre to centre, part units (default: 2 part "
            "diameters).")] = None,
        physics: Annotated[
            bool,
            typer.Option(
                help="With MuJoCo installed: measure the hand-overs in MuJoCo, drop the part "
                "--drops times through the design and print it only if >= 90% end in the "
                "predicted orientation (docs/plates.md). --no-physics: spec 5.4's model only."
            ),
        ] = True,
        drops: Annotated[int, typer.Option(
            help="Seeded MuJoCo drops of the check (at least 10).")] = 30,
        population: Annotated[int | None, typer.Option(
            help="Seeded MuJoCo drops that choose the plates: every candidate plate is run "
            "from the states they reach (at least 10; default 60). 0: from every pose under "
            "three perturbations.")] = None,
    ) -> None:
        """Plate-and-fence design for a polyhedral part (spec 5.4)."""
        from partfeeder.devices import get_device

        dev = get_device("plates")
        min_angle = _deprecated("--min-fence", "--min-angle", min_fence, min_angle)
        max_angle = _deprecated("--max-fence", "--max-angle", max_fence, max_angle)
        opts = dev.parse_options(min_slope=min_slope, max_slope=max_slope, min_fence=min_angle,
                                 max_fence=max_angle, friction=friction, trials=trials,
                                 seed=seed, speed=speed,
                                 spacing=spacing, physics=physics, drops=drops,
                                 population=population)
        part = _load(part_file, units, solid, chord_tolerance)
        d = dev.design(part, opts, source=str(part_file))
        design, data, ver = d.raw, d.to_json(), d.verification
        if out is not None:
            from partfeeder.render.push3d import plot_plate_design

            _write_outputs(out, "plate-design", data, design.model,
                           lambda f: plot_plate_design(design, f))
            from partfeeder.cad.export import write_plates_cad

            write_plates_cad(out, data, part_diameter=part.scale, model=str(data.get("model", "")))
        if json_out:
            emit_json(data)
            return
        m = design.model
        console.print(
            f"[bold]{part.name}[/]: {len(m.faces)} stable facets, "
            f"{len(m.states)} stable orientations"
        )
        console.print(_faces_table(m))
        t = Table(title=f"plate design: {len(design.plates)} plates, {design.n_fences} fences")
        t.add_column("plate", justify="right")
        t.add_column("slope", justify="right")
        t.add_column("heading", justify="right")
        t.add_column(f"length ({part.units})", justify="right")
        t.add_column(f"width ({part.units})", justify="right")
        t.add_column(f"drop ({part.units})", justify="right")
        t.add_column(f"rise ({part.units})", justify="right")
        t.add_column("fences (side angle)")
        t.add_column("poses after", justify="right")
        for i, (p, lay) in enumerate(zip(design.plates, data["plates"], strict=True)):
            t.add_row(
                str(i + 1),
                deg(p.slope),
                deg(p.heading),
                f"{lay['length']:.4g}",
                f"{lay['width']:.4g}",
                f"{lay['drop']:.4g}",
                f"{lay['rise']:.4g}",
                ", ".join(f"{fe.side[0].upper()} {deg(fe.angle)}" for fe in p.fences),
                str(len(p.fences[-1].possible)),
            )
        console.print(t)
        dmax = max(lay["length"] for lay in data["plates"]) / data["part_diameter"]
        from partfeeder.cli.common import length

        console.print(f"part diameter {length(data['part_diameter'], part.units)}; longest "
                      f"plate {length(dmax * data['part_diameter'], part.units)} "
                      f"({dmax:.1f} diameters)")
        if dmax > 30:
            console.print(f"[yellow]warning: the longest plate is {dmax:.0f} part diameters "
                          "long; check the space the cascade needs (docs/plates.md)[/]")
        console.print(
            f"final orientation {_quat(data['final_orientation'])} (last fence's frame) "
            f"on stable facet {data['final_face']}, oriented up to {data['oriented_up_to']}"
        )
        if "physics" in data:
            ph = data["physics"]
            lo, hi = ph["interval"]
            console.print(
                f"MuJoCo: {ph['successes']}/{ph['drops']} seeded drops from random orientations "
                f"end in the predicted orientation ({ph['rate']:.0%}, 95% Wilson {lo:.0%}-"
                f"{hi:.0%}; plate friction {ph['mu_plate']:g}); model: {data['model']}")
        else:
            console.print(f"verified: {ver.starts} initial orientations in the model: "
                          f"{ver.model}; not checked in MuJoCo (--no-physics or MuJoCo missing)")
        from partfeeder.throughput import FeedRate

        fr = data["feed_rate"]
        console.print(FeedRate(fr["speed"], fr["spacing"], fr["yield"], fr["basis"])
                      .text(units))
        if out is not None:
            console.print(f"figures and JSON written to {out}")
