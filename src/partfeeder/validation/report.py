"""The ``partfeeder/validation@1`` report, and the validation demo section.

One report per design file.  Fields (angles in radians, docs/formats.md):

- ``schema``: ``"partfeeder/validation@1"``; ``design_schema``; ``part`` (name);
- ``model``: the design's exact idealised model; ``verified``: whether the
  nominal design passes its exact simulation;
- ``final_orientation``, ``period``: what the design predicts;
- ``margins``: per-action margins (spec 3.2 edge intervals, half-widths),
  ``min_margin``: the design's robustness to action errors;
- ``tolerance``: the Monte Carlo result (:class:`ToleranceResult.to_dict`) or
  ``null``;
- ``robust``: the most robust shortest design for the same part and its own
  Monte Carlo result, or ``null``;
- ``physics``: the rigid-body physics result
  (:class:`partfeeder.validation.physics.PhysicsResult.to_dict`) or ``null``;
- ``seed``, ``trials``.
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from partfeeder.errors import InternalCheckFailed, InvalidDesign, InvalidInput
from partfeeder.validation.tolerance import (
    ToleranceSpec,
    design_margins,
    monte_carlo,
)

__all__ = ["SCHEMA", "ROBUST_BUILDERS", "robust_design", "validate_design"]

SCHEMA = "partfeeder/validation@1"


def _robust_push_plan(data: dict[str, Any], extra: int = 0) -> dict[str, Any]:
    """The most robust push plan with ``extra`` more pushes than the shortest,
    for the design's part, verified in the exact model."""
    from partfeeder.feeders.jaw import MODEL, plan_push, push_plan_json
    from partfeeder.io.design_json import part_from_design
    from partfeeder.simulation.push import simulate_push_plan

    part = part_from_design(data)
    pp = plan_push(part, robust=True, robust_extra=extra)
    sim = simulate_push_plan(part, pp.reorientations, pp.period, pp.final_orientation,
                             unstable=pp.function.unstable)
    if not sim.verified:  # pragma: no cover - would be a planner bug
        raise InternalCheckFailed("internal check failed: the most robust push plan did not verify")
    return push_plan_json(pp, True, MODEL)


def _robust_fence_design(data: dict[str, Any], extra: int = 0) -> dict[str, Any]:
    """The most robust fence design with ``extra`` more fences than the
    shortest, under the saved design's model (friction, angle bounds, modular
    angles, exit angles), verified in the exact model and laid out
    (``design_fences(..., robust_extra=extra)``)."""
    from partfeeder.feeders.fences.design import (
        belt_layout,
        design_fences,
        fence_design_json,
        verify_design,
    )
    from partfeeder.feeders.fences.model import FenceModel, exit_angles_of
    from partfeeder.io.design_json import part_from_design

    part = part_from_design(data)
    try:
        bounds = data.get("angle_bounds") or [0.0, math.pi / 2]
        mod = data.get("modular_angles")
        model = FenceModel(friction=float(data.get("friction") or 0.0),
                           min_angle=float(bounds[0]), max_angle=float(bounds[1]),
                           angles=None if mod is None else tuple(float(a) for a in mod),
                           exit_angle=exit_angles_of(data),
                           tip_exit_angle=(exit_angles_of({"exit_angle": data["tip_exit_angle"]})
                                           if data.get("tip_exit_angle") is not None else None))
    except (TypeError, ValueError, IndexError) as exc:
        raise InvalidDesign(f"fence design has a bad model field: {exc}") from exc
    design = design_fences(part, model, robust=True, robust_extra=extra)
    sim = verify_design(design, n_random=1000)
    if not sim.verified:  # pragma: no cover - would be a planner bug
        raise InternalCheckFailed(
            "internal check failed: the most robust fence design did not verify")
    bw = data.get("belt_width")
    layout = belt_layout(design, None)
    if bw is not None and layout is not None and float(bw) >= layout.min_belt_width:
        layout = belt_layout(design, float(bw))
    return fence_design_json(design, True, layout=layout)


#: schema -> function ``(design, extra) -> design`` building the most robust
#: design of the same kind for the design's part with ``extra`` actions more
#: than the shortest (returns its verified ``--json`` object)
ROBUST_BUILDERS: dict[str, Callable[[dict[str, Any], int], dict[str, Any]]] = {
    "partfeeder/push-plan@1": _robust_push_plan,
    "partfeeder/fence-design@1": _robust_fence_design,
}


def robust_design(data: dict[str, Any], extra: int = 0) -> dict[str, Any]:
    """The most robust among the shortest designs of the same kind (see
    :mod:`partfeeder.validation.robust`), as a verified design object; with
    ``extra > 0``, among the designs with that many more actions.

    Raises
    ------
    InvalidDesign
        If this design kind has no robust builder yet.
    """
    fn = ROBUST_BUILDERS.get(str(data.get("schema")))
    if fn is None:
        raise InvalidDesign("--robust is not available for designs of schema "
                            f"{data.get('schema')!r}")
    if extra < 0:
        raise InvalidInput("--robust-extra must be >= 0")
    return fn(data, extra)


def validate_design(
    data: dict[str, Any],
    *,
    trials: int,
    seed: int = 0,
    spec: ToleranceSpec | None = None,
    physics: bool = False,
    physics_tolerance: bool = False,
    robust: bool = False,
    robust_extra: int = 0,
    sensitivity: bool = False,
    progress: Callable[[str, int, int], None] | None = None,
) -> dict[str, Any]:
    """Validate one design; returns the ``partfeeder/validation@1`` object.

    Parameters
    ----------
    data : dict
        A design object (``--json`` output).
    trials : int
        Monte Carlo trials and physics runs each.
    seed : int
    spec : ToleranceSpec, optional
        Tolerances; ``None`` skips the tolerance analysis.
    physics : bool
        Also run the design in its rigid-body physics engine.
    physics_tolerance : bool
        Run the physics with the feeder's manufacturing errors of ``spec``
        (fences: angles, mount positions, friction), each run a new instance.
    robust : bool
        Also build and analyse the most robust shortest design.
    robust_extra : int
        Let the robust design use this many actions more than the shortest.
    sensitivity : bool
        Also run the Monte Carlo with each tolerance of ``spec`` alone
        (``sensitivity``: name -> success probability and interval), to see
        which one the design is most sensitive to.
    progress : callable, optional
        ``progress(task, advance, total)``; called with ``advance = 0`` once
        per task to announce its total.
    """
    from partfeeder.simulation.designs import resimulate

    nominal = resimulate(copy.deepcopy(data), n_random=200, seed=seed)
    part = data.get("part") if isinstance(data.get("part"), dict) else {}
    margins = design_margins(data)
    out: dict[str, Any] = {
        "schema": SCHEMA,
        "design_schema": data.get("schema"),
        "part": part.get("name") if isinstance(part, dict) else None,
        "model": nominal.get("model"),
        "verified": bool(nominal.get("verified")),
        "final_orientation": data.get("final_orientation"),
        "period": data.get("period"),
        "margins": margins,
        "min_margin": min(margins) if margins else None,
        "seed": seed,
        "trials": trials,
        "tolerance": None,
        "robust": None,
        "physics": None,
        "sensitivity": None,
    }

    def tick(task: str) -> Callable[[int], None] | None:
        if progress is None:
            return None
        return lambda k: progress(task, k, trials)

    if spec is not None:
        if progress is not None:
            progress("tolerance", 0, trials)
        tr = monte_carlo(data, spec, trials, seed, progress=tick("tolerance"))
        out["tolerance"] = tr.to_dict()
        if sensitivity:
            sens: dict[str, Any] = {}
            for name in tr.applied:
                alone = ToleranceSpec(**{name: getattr(tr.spec, name)})
                task = f"tolerance: {name} alone"
                if progress is not None:
                    progress(task, 0, trials)
                r1 = monte_carlo(data, alone, trials, seed, progress=tick(task))
                sens[name] = {"tolerance": getattr(tr.spec, name), "successes": r1.successes,
                              "trials": r1.n, "success_probability": r1.success_probability,
                              "interval": list(r1.interval)}
            out["sensitivity"] = sens
    if robust:
        rd = robust_design(data, robust_extra)
        rob: dict[str, Any] = {"design": rd, "extra_actions": robust_extra,
                               "margins": design_margins(rd), "min_margin": None,
                               "tolerance": None}
        rob["min_margin"] = min(rob["margins"]) if rob["margins"] else None
        if spec is not None:
            if progress is not None:
                progress("tolerance (robust design)", 0, trials)
            rr = monte_carlo(rd, spec, trials, seed, progress=tick("tolerance (robust design)"))
            rob["tolerance"] = rr.to_dict()
        out["robust"] = rob
    if physics:
        from partfeeder.validation.physics import run_physics

        if progress is not None:
            progress("physics", 0, trials)
        opts: dict[str, Any] = {}
        if physics_tolerance and spec is not None:
            if data.get("schema") != "partfeeder/fence-design@1":
                raise InvalidInput("--physics-tolerance is available for fence designs")
            opts["spec"] = spec
        out["physics"] = run_physics(data, trials, seed, progress=tick("physics"),
                                     **opts).to_dict()
    return out


def summary_lines(rep: dict[str, Any]) -> list[str]:
    """Lines for people (degrees with a unit sign)."""
    lines = [f"design {rep['design_schema']} for part {rep['part']!r}; nominal design verified "
             f"in its model: {rep['verified']}"]
    if rep.get("min_margin") is not None:
        lines.append("per-step margins: " + ", ".join(f"{math.degrees(m):.2f}°"
                                                      for m in rep["margins"])
                     + f" (smallest {math.degrees(rep['min_margin']):.2f}°)")

    def tol_line(t: dict[str, Any], what: str) -> str:
        lo, hi = t["interval"]
        tl = t["tolerances"]
        return (f"{what}: {t['successes']}/{t['trials']} manufactured instances work from every "
                f"initial orientation, P = {t['success_probability']:.1%} "
                f"({t['confidence']:.0%} Wilson interval {lo:.1%}–{hi:.1%}); tolerances "
                f"vertex ±{tl['vertex']:.3g}, com ±{tl['com']:.3g}, angle "
                f"±{math.degrees(tl['angle']):.2f}°, position ±{tl['position']:.3g}, "
                f"mu ±{tl['mu']:.3g}" + (f" ({'; '.join(t['notes'])})" if t["notes"] else ""))

    if rep.get("tolerance"):
        lines.append(tol_line(rep["tolerance"], "tolerance analysis"))
    for name, r in (rep.get("sensitivity") or {}).items():
        v = r["tolerance"]
        vs = f"±{math.degrees(v):.2f}°" if name == "angle" else f"±{v:.3g}"
        lines.append(f"  {name} {vs} alone: P = {r['success_probability']:.1%} "
                     f"(Wilson {r['interval'][0]:.1%}–{r['interval'][1]:.1%})")
    rob = rep.get("robust")
    if rob:
        d = rob["design"]
        if isinstance(d.get("fences"), list):
            acts = [f"{f['side']} {math.degrees(f['angle']):.2f}°" for f in d["fences"]]
        else:
            acts = [f"{math.degrees(a):.2f}°" for a in d.get("reorientations") or []]
        what = ("most robust shortest design" if not rob.get("extra_actions") else
                f"most robust design with {rob['extra_actions']} more action(s)")
        lines.append(f"{what}: " + ", ".join(acts)
                     + (f", smallest margin {math.degrees(rob['min_margin']):.2f}°"
                        if rob.get("min_margin") is not None else ""))
        if rob.get("tolerance"):
            lines.append(tol_line(rob["tolerance"], "tolerance analysis (robust design)"))
    ph = rep.get("physics")
    if ph:
        lo, hi = ph["interval"]
        lines.append(f"physics ({ph['engine']}): {ph['successes']}/{ph['trials']} runs end in the "
                     f"predicted orientation, {ph['success_rate']:.1%} "
                     f"(Wilson {lo:.1%}–{hi:.1%})")
        if ph.get("per_orientation"):
            from partfeeder.validation.traps import trap_physics_lines

            lines += trap_physics_lines(ph)
        lines += [f"physics note: {n}" for n in ph.get("notes", [])]
    return lines


def jsonable(o: Any) -> Any:
    """``o`` with numpy scalars/arrays turned into lists and non-finite floats
    into ``None`` (JSON has no infinity)."""
    if isinstance(o, float):
        return o if math.isfinite(o) else None
    if isinstance(o, dict):
        return {k: jsonable(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [jsonable(v) for v in o]
    if hasattr(o, "tolist"):
        return jsonable(o.tolist())
    return o


def write_outputs(rep: dict[str, Any], out: Path, stem: str = "validation",
                  design: dict[str, Any] | None = None) -> list[Path]:
    """Write ``<stem>.json`` and the plot (PNG + SVG) into ``out``; with the
    ``design`` and fence physics results also overhead views of some runs and
    an animated GIF of one (failed runs first)."""
    from partfeeder.render.validation import plot_validation

    out.mkdir(parents=True, exist_ok=True)
    p = out / f"{stem}.json"
    p.write_text(json.dumps(jsonable(rep), indent=2))
    files = [p]
    files += plot_validation(rep, out / stem)
    ph = rep.get("physics")
    if ph and rep.get("design_schema") == "partfeeder/fence-design@1" and design is not None:
        from partfeeder.validation.conveyor import draw_runs

        files += [Path(f) for f in draw_runs(design, ph, out, stem)]
    if ph and rep.get("design_schema") == "partfeeder/plate-design@1" and design is not None:
        from partfeeder.physics.plates import plate_scene_xml, render_frame

        scene = plate_scene_xml(design, mu_plate=float(ph.get("mu_plate", 0.1)),
                                apron=float(ph.get("apron", 0.0)))
        pic = render_frame(scene, str(out / f"{stem}-scene.png"))
        if pic is not None:
            files.append(Path(pic))
    if ph and ph.get("per_orientation"):
        from partfeeder.render.traps import plot_trap_physics

        files += plot_trap_physics(ph, out / f"{stem}-track")
    rob = rep.get("robust")
    if rob:
        q = out / f"{stem}-robust-design.json"
        q.write_text(json.dumps(jsonable(rob["design"]), indent=2))
        files.append(q)
    return files
