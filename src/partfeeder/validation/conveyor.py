"""Fence designs on a physical conveyor belt (pymunk), and why they fail.

Runs a ``partfeeder/fence-design@1`` design through the layout engineer's
belt layout (:func:`partfeeder.feeders.fences.layout.layout_fences`) and
pymunk conveyor (:func:`partfeeder.physics.conveyor.run_trials`, support
friction spread over the footprint, fences as static segments with tractrix
tips) from random initial poses, and reports the fraction of runs that leave
in the predicted orientation.

Where physics and the quasi-static model of spec 3.1/3.6 disagree, every
failed run is re-run (deterministically) and diagnosed fence by fence
(:func:`diagnose_run`): from the orientation the part actually had when it
left fence ``i`` (``ConveyorRun.exit_orientations``), the exact model predicts
the edge it should settle on at fence ``i + 1``.  The disagreement is

- ``tip misalignment`` when the model, fed with the *measured* exit direction
  (the stable edge not quite parallel to the belt, spec 3.1's assumption
  violated), predicts what physics did, but not with the ideal one;
- ``dynamics`` when neither prediction matches: the part did not settle as
  quasi-static pushing predicts (inertia, belt friction, a fence too short to
  finish the rotation);
- ``skipped fence`` / ``jammed`` when the part missed a fence or never left.

Calibration: the measured tip misalignments give the
effective exit angle of the fence model (``FenceModel.exit_angle``; spec 3.1
assumes 0), and a grid search over the model's ``(friction, exit_angle)``
finds the pair under which the exact model best reproduces the physics runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from partfeeder.angles import TWO_PI
from partfeeder.errors import InvalidDesign
from partfeeder.feeders.fences.model import exit_angle_json, exit_angles_of
from partfeeder.geometry.part import Part
from partfeeder.tolerance import ORIENTATION
from partfeeder.validation.physics import PhysicsResult

__all__ = ["run_fence_physics", "diagnose_run", "calibrate", "draw_runs", "CAUSES"]


#: causes of a disagreement between physics and the model, in report order
CAUSES = ("tip misalignment", "dynamics", "skipped fence", "jammed")


def _edge(part: Part, phi: float) -> float:
    from partfeeder.mechanics.push import edge_contact_directions

    th = edge_contact_directions(part)
    d = np.abs((th - phi + math.pi) % TWO_PI - math.pi)
    return float(th[int(np.argmin(d))])


def _same(a: float, b: float, period: float = TWO_PI) -> bool:
    return abs((a - b + period / 2) % period - period / 2) <= ORIENTATION


def _predict(part: Part, fences: list[tuple[str, float]], i: int, phi_exit: float,
             friction: float, exit_angle: float) -> float:
    """Model prediction of the edge after fence ``i + 1`` when the part left
    fence ``i`` with the fence's exit normal at contact direction ``phi_exit``.

    ``reorientation`` (spec 3.1) maps the exit normal's contact direction to
    the next fence normal's; the model's exit angle is the angle between the
    stable edge's normal and the exit normal, so the ideal model starts from
    the stable edge itself (``exit_angle = 0``, :func:`diagnose_run`)."""
    from partfeeder.feeders.fences.model import reorientation, side_offset
    from partfeeder.simulation.push import simulate_push

    side, angle = fences[i + 1]
    o = phi_exit + reorientation(fences[i][0], angle, exit_angle)
    return float(simulate_push(part, o, offset=side_offset(side, friction)) % TWO_PI)


def entry_boundary_distance(part: Part, fences: list[tuple[str, float]], i: int,
                            phi_exit: float, friction: float) -> float:
    """Angular distance (radians) from the contact direction with which the
    part meets fence ``i + 1`` (estimated from its measured exit of fence
    ``i``) to the nearest unstable equilibrium of that fence's push function
    (spec 2.2.1): where quasi-static pushing switches between two outcomes."""
    from partfeeder.feeders.fences.model import reorientation, side_offset
    from partfeeder.mechanics.push import push_function

    side, angle = fences[i + 1]
    o = phi_exit + reorientation(fences[i][0], angle, 0.0)
    u = np.asarray(push_function(part, offset=side_offset(side, friction)).unstable)
    return float(np.min(np.abs((u - o + math.pi) % TWO_PI - math.pi)))


def diagnose_run(part: Part, fences: list[tuple[str, float]], run: Any, *,
                 friction: float) -> dict[str, Any]:
    """Fence-by-fence comparison of one pymunk run with the exact model.

    Returns ``{"cause": str or None, "fence": int or None, "edges": [...],
    "misalignments": [...]}``: the first fence (index into the design) where
    physics left the model's prediction, and why (:data:`CAUSES`).
    """
    k = len(fences)
    exits = list(run.exit_orientations)
    edges = [_edge(part, float(p)) for p in exits]
    mis = [float(math.remainder(p - e, TWO_PI)) for p, e in zip(exits, edges, strict=True)]
    out: dict[str, Any] = {"cause": None, "fence": None, "edges": edges, "misalignments": mis,
                           "boundary_distance": None, "steps": []}
    if tuple(run.touched) != tuple(range(k)):
        out["cause"] = "skipped fence"
        missing = [i for i in range(k) if i not in run.touched]
        out["fence"] = missing[0] if missing else 0
        return out
    for i in range(k - 1):
        ideal = _predict(part, fences, i, edges[i], friction, 0.0)
        dist = entry_boundary_distance(part, fences, i, float(exits[i]), friction)
        out["steps"].append((dist, _same(ideal, edges[i + 1])))
        if _same(ideal, edges[i + 1]):
            continue
        measured = _predict(part, fences, i, float(exits[i]), friction, 0.0)
        out["fence"] = i + 1
        out["cause"] = "tip misalignment" if _same(measured, edges[i + 1]) else "dynamics"
        out["boundary_distance"] = entry_boundary_distance(part, fences, i, float(exits[i]),
                                                           friction)
        return out
    if not run.exited:
        out["cause"] = "jammed"
        out["fence"] = k - 1
    return out


def calibrate(
    part: Part,
    fences: list[tuple[str, float]],
    runs: list[dict[str, Any]],
    *,
    frictions: np.ndarray | None = None,
    exit_angles: np.ndarray | None = None,
    design_friction: float = 0.0,
    design_exit_angle: float | tuple[float, float] = 0.0,
) -> dict[str, Any]:
    """Fit the fence model's ``(friction, exit_angle)`` to physics runs.

    For every diagnosed run (its physics edge after each fence), the exact
    model is run from the edge after the first fence through the remaining
    fences with each candidate pair; the score is the fraction of
    fence-to-fence steps it predicts correctly.  Returns the best pair, its
    score, the score of the design's own model (``design_friction``,
    ``design_exit_angle``, one value or ``(left, right)``: the exit angle of
    the side the part leaves applies) and that of the frictionless ideal of
    spec 3.1.  ``fitted_exit_angle`` is one value for both sides;
    ``fitted_per_side`` fits the left and right exit angles separately
    (``FenceModel(exit_angle=(left, right))``), and ``effective_exit_angles``
    are minus the median tip misalignments per side.
    """
    fr = (np.unique(np.r_[np.linspace(0.0, 0.6, 13), design_friction]) if frictions is None
          else np.asarray(frictions))
    mis = [m for r in runs for m in r["misalignments"]]
    med = float(np.median(mis)) if mis else 0.0
    # per belt side: the misalignment after fence i is that of fences[i]'s side
    side_mis: dict[str, list[float]] = {"left": [], "right": []}
    for r in runs:
        for i, m in enumerate(r["misalignments"][: len(fences)]):
            side_mis[fences[i][0]].append(float(m))
    side_med = {s: (float(np.median(v)) if v else None) for s, v in side_mis.items()}
    ea = (np.unique(np.r_[0.0, -med, np.linspace(-0.02, 0.02, 9),
                          [-v for v in side_med.values() if v is not None]])
          if exit_angles is None else np.asarray(exit_angles))
    steps = [(i, r["edges"][i], r["edges"][i + 1]) for r in runs
             for i in range(min(len(r["edges"]), len(fences)) - 1)]
    if not steps:
        return {"steps": 0}

    def hits(mu: float, e: float | tuple[float, float]) -> dict[str, int]:
        """Correctly predicted steps, by the side of the fence the part leaves."""
        from partfeeder.feeders.fences.model import reorientation, side_offset
        from partfeeder.simulation.push import simulate_push

        good = {"left": 0, "right": 0}
        for i, a, b in steps:
            side, angle = fences[i + 1]
            o = a + reorientation(fences[i][0], angle, e)
            good[fences[i][0]] += _same(float(simulate_push(part, o, offset=side_offset(side, mu))),
                                        b)
        return good

    def score(mu: float, e: float | tuple[float, float]) -> float:
        return sum(hits(mu, e).values()) / len(steps)

    table = [(hits(float(mu), float(e)), float(mu), float(e)) for mu in fr for e in ea]
    best = max(((sum(h.values()) / len(steps), mu, e) for h, mu, e in table),
               key=lambda t: (t[0], -abs(t[2]), -t[1]))
    # per side: the exit angle after left fences only affects steps leaving a
    # left fence, so for each friction the two sides are fitted independently
    per_side = []
    for mu in {t[1] for t in table}:
        rows = [(h, e) for h, m, e in table if m == mu]
        el = max(rows, key=lambda r: (r[0]["left"], -abs(r[1])))
        er = max(rows, key=lambda r: (r[0]["right"], -abs(r[1])))
        per_side.append(((el[0]["left"] + er[0]["right"]) / len(steps), mu, el[1], er[1]))
    ps = max(per_side, key=lambda t: (t[0], -abs(t[2]) - abs(t[3]), -t[1]))
    return {
        "steps": len(steps),
        "median_tip_misalignment": med,
        "effective_exit_angle": -med,
        "effective_exit_angles": {s: (None if v is None else -v) for s, v in side_med.items()},
        "fitted_friction": best[1],
        "fitted_exit_angle": best[2],
        "fitted_score": best[0],
        "fitted_per_side": {"friction": ps[1], "exit_angle": {"left": ps[2], "right": ps[3]},
                            "score": ps[0]},
        "design_score": score(design_friction, design_exit_angle),
        "ideal_score": score(0.0, 0.0),
    }


def _side_note(cal: dict[str, Any]) -> str:
    """The per-side calibration in words (exit angles of the fitted model and
    minus the median tip misalignment per side)."""
    ps = cal["fitted_per_side"]
    eff = cal["effective_exit_angles"]

    def d(v: float | None) -> str:
        return "—" if v is None else f"{math.degrees(v):.2f}°"

    return (f"{ps['score']:.1%} with exit angles {d(ps['exit_angle']['left'])} (left) and "
            f"{d(ps['exit_angle']['right'])} (right); measured tips: {d(eff['left'])} (left), "
            f"{d(eff['right'])} (right)")


def perturbed_layout(layout: Any, rng: np.random.Generator, angle: float,
                     position: float) -> tuple[Any, float]:
    """The belt layout as mounted with errors: every fence rotated about its
    mount point by a uniform error in ``[-angle, angle]`` and moved along its
    rail by one in ``[-position, position]``.  Returns the layout and the
    largest angle error."""
    import dataclasses

    fences = []
    worst = 0.0
    for f in layout.fences:
        da = float(rng.uniform(-angle, angle)) if angle > 0 else 0.0
        dp = float(rng.uniform(-position, position)) if position > 0 else 0.0
        worst = max(worst, abs(da))
        pts = np.asarray(f.points, dtype=np.float64)
        m0 = pts[0]
        c, s_ = math.cos(da), math.sin(da)
        rot = (pts - m0) @ np.array([[c, s_], [-s_, c]]) + m0 + np.array([0.0, dp])
        rot.setflags(write=False)
        fences.append(dataclasses.replace(f, angle=f.angle + da, position=f.position + dp,
                                          points=rot))
    return dataclasses.replace(layout, fences=tuple(fences)), worst


def run_fence_physics(
    data: dict[str, Any],
    trials: int,
    seed: int = 0,
    *,
    progress: Callable[[int], None] | None = None,
    mu_belt: float = 0.5,
    belt_speed: float | None = None,
    diagnose: bool = True,
    spec: Any = None,
    **kwargs: Any,
) -> PhysicsResult:
    """Run a fence design ``trials`` times in pymunk from random initial poses.

    Parameters
    ----------
    data : dict
        A ``partfeeder/fence-design@1`` object.  Part-fence friction is the
        design's ``friction``; the layout is recomputed with the design's
        belt width (or the smallest that works) and tip exit direction
        ``exit_angle`` (docs/formats.md; default 0, the spec's ideal tip).
    trials, seed : int
    progress : callable, optional
        Called with 1 after each run.
    mu_belt, belt_speed : float
        Part-belt friction and belt speed (part units per second; default
        :func:`~partfeeder.physics.conveyor.scaled_speed` of the part's
        diameter, with its time step).
    diagnose : bool
        Diagnose failed runs and calibrate the model (:func:`diagnose_run`,
        :func:`calibrate`).
    spec : ToleranceSpec, optional
        Manufacturing errors of the *feeder* for every run: fence angles and
        mount positions (:func:`perturbed_layout`) and the part-fence friction
        coefficient (``angle``, ``position``, ``mu``; lengths relative to the
        part's diameter are resolved).  The part's own shape errors are the
        exact-model Monte Carlo's business.  Diagnosis is then skipped.

    Returns
    -------
    PhysicsResult
        ``extra`` holds ``tip_misalignment`` statistics, ``causes`` (counts per
        cause and per fence) and ``calibration``.
    """
    import pymunk

    from partfeeder.feeders.fences.design import saved_layout
    from partfeeder.io.design_json import part_from_design
    from partfeeder.physics.conveyor import run_trials, simulate_layout

    part = part_from_design(data)
    from partfeeder.feeders.fences.layout import part_widths
    from partfeeder.physics.conveyor import scaled_speed

    v_ref, dt_ref = scaled_speed(part_widths(part)[2])
    if belt_speed is None:
        belt_speed = v_ref
        kwargs.setdefault("dt", dt_ref)
    try:
        fences = [(str(f["side"]), float(f["angle"])) for f in data["fences"]]
        expected = float(data["final_orientation"])
        period = float(data["period"])
        friction = float(data.get("friction") or 0.0)
        # docs/formats.md: a fence's tip ends pointing along the design's exit_angle
        tip_exit = exit_angles_of({"exit_angle": data.get("tip_exit_angle",
                                                          data.get("exit_angle"))})
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidDesign(f"fence design is missing or has a bad field: {exc}") from exc
    layout = saved_layout(data, part)
    rng = np.random.default_rng(seed)
    seeds = rng.integers(0, 2**31, trials)
    rs = None
    if spec is not None:
        from partfeeder.validation.tolerance import _diameter

        rs = spec.resolve(_diameter(np.asarray(part.hull)))
        diagnose = False
        prng = np.random.default_rng(None if seed is None else seed + 1)
    ok: list[bool] = []
    errors: list[float] = []
    finals: list[float | None] = []
    mis: list[float] = []
    poses = []
    for s in seeds:
        lay, mu_f = layout, friction
        if rs is not None:
            lay, worst = perturbed_layout(layout, prng, rs.angle, rs.position)
            errors.append(worst)
            if rs.mu > 0:
                mu_f = max(0.0, friction + float(prng.uniform(-rs.mu, rs.mu)))
        r = run_trials(part, lay, 1, int(s), expected=expected, period=period,
                       mu_fence=mu_f, mu_belt=mu_belt, belt_speed=belt_speed, **kwargs)
        good = bool(r.ok[0])
        ok.append(good)
        e = float(r.edges[0])
        finals.append(e if r.all_touched[0] and math.isfinite(e) else None)
        if math.isfinite(float(r.misalignments[0])):
            mis.append(float(r.misalignments[0]))
        poses.append([float(x) for x in r.initial_poses[0]])
        if progress is not None:
            progress(1)
    extra: dict[str, Any] = {
        "initial_poses": poses,
        "feeder_tolerances": None if rs is None else {"angle": rs.angle,
                                                       "position": rs.position, "mu": rs.mu},
        "max_angle_errors": errors if rs is not None else None,
        "mu_belt": mu_belt,
        "mu_fence": friction,
        "belt_speed": belt_speed,
        "dt": float(kwargs.get("dt", 0.004)),
        "tip_exit_angle": exit_angle_json(tip_exit),
        "tip_misalignment": {
            "median": float(np.median(mis)) if mis else None,
            "max_abs": float(np.max(np.abs(mis))) if mis else None,
        },
    }
    notes: list[str] = []
    margins = [float(f["margin"]) for f in data["fences"][1:]
               if isinstance(f.get("margin"), int | float)]
    if diagnose:
        diag: list[dict[str, Any]] = []
        causes: dict[str, dict[str, int]] = {}
        fails = [i for i, g in enumerate(ok) if not g]
        # every failure, plus up to 20 successes for the calibration
        chosen = fails + [i for i, g in enumerate(ok) if g][:20]
        for i in chosen:
            run = simulate_layout(part, layout, mu_fence=friction, mu_belt=mu_belt,
                                  initial_pose=tuple(poses[i]), belt_speed=belt_speed,  # type: ignore[arg-type]
                                  dt=float(kwargs.get("dt", 0.004)))  # type: ignore[arg-type]
            d = diagnose_run(part, fences, run, friction=friction)
            diag.append(d)
            if not ok[i]:
                c = d["cause"] or "dynamics"
                causes.setdefault(c, {})
                key = str(d["fence"] + 1) if d["fence"] is not None else "?"
                causes[c][key] = causes[c].get(key, 0) + 1
        extra["causes"] = causes
        cal = calibrate(part, fences, [d for d in diag if d["cause"] != "skipped fence"],
                        design_friction=friction,
                        design_exit_angle=exit_angles_of(data))
        extra["calibration"] = cal
        all_mis = [m for d in diag for m in d["misalignments"]]
        if all_mis:
            extra["tip_misalignment"]["per_fence_median"] = float(np.median(all_mis))
        bd = [d["boundary_distance"] for d in diag if d["cause"] == "dynamics"
              and d["boundary_distance"] is not None]
        if bd:
            extra["dynamics_boundary_distance_max"] = float(max(bd))
        steps = [st for d in diag for st in d["steps"]]
        if steps:
            bad = [dist for dist, agree in steps if not agree]
            good = [dist for dist, agree in steps if agree]  # type: ignore[assignment]
            extra["steps_agreeing"] = len(good)  # type: ignore[arg-type]
            extra["steps_disagreeing"] = len(bad)
            if bad:
                thr = max(bad)
                below = sum(1 for g in good if g <= thr)  # type: ignore[attr-defined,misc]
                extra["physical_margin"] = thr
                notes.append(
                    f"fence-to-fence steps: the model and physics disagree on {len(bad)} of "
                    f"{len(steps)}, all with the part meeting the fence within "
                    f"{math.degrees(thr):.2f}° of an unstable equilibrium ({below} steps that "
                    f"close agreed); every step farther away agreed: designs need margins "
                    f"above about {math.degrees(thr):.1f}° plus the tip misalignment")
        for c in CAUSES:
            if c in causes:
                where = ", ".join(f"fence {k}: {v}" for k, v in sorted(causes[c].items()))
                notes.append(f"{sum(causes[c].values())} run(s) failed by {c} ({where})")
                if c == "dynamics" and bd:
                    notes.append(
                        f"every run that left the model met the fence within "
                        f"{math.degrees(max(bd)):.2f}° of an unstable equilibrium of its push "
                        "function: there the outcome depends on inertia and on how the part "
                        "first touches the fence, which the quasi-static model ignores")
        if all_mis and margins:
            mm = min(margins)
            big = float(np.max(np.abs(all_mis)))
            notes.append(
                f"tips leave the stable edge up to {math.degrees(big):.2f}° off the belt "
                f"direction (median {math.degrees(float(np.median(all_mis))):.2f}°); the "
                f"design's smallest margin is {math.degrees(mm):.2f}°"
                + (" — " + ("smaller than" if big >= mm else "comparable to")
                   + " the misalignment: choose a design with larger margins "
                   "(validate --robust-extra 1)"
                   if big >= 0.5 * mm else ""))
        if cal.get("steps"):
            notes.append(
                f"calibration: the exact model reproduces {cal['design_score']:.1%} of "
                f"{cal['steps']} fence-to-fence steps with the design's own friction "
                f"({friction:g}), {cal['ideal_score']:.1%} frictionless, and at best "
                f"{cal['fitted_score']:.1%} with friction {cal['fitted_friction']:.2f} and exit "
                f"angle {math.degrees(cal['fitted_exit_angle']):.2f}°; per side "
                f"{_side_note(cal)}")
    model = (f"pymunk {pymunk.version} rigid body on a belt at {belt_speed:g} units/s, Coulomb "
             f"support friction mu_belt={mu_belt:g} over the footprint, part-fence friction "
             f"mu={friction:g}, fences from layout_fences (tractrix tips)")
    return PhysicsResult(f"pymunk {pymunk.version}", model, tuple(ok), tuple(finals),
                         tuple(notes), extra)


def draw_runs(data: dict[str, Any], physics: dict[str, Any], out: Any, stem: str,
              *, n: int = 3) -> list[Any]:
    """Overhead views (PNG, SVG) of up to ``n`` physics runs, failed ones
    first, and an animated GIF of the first (``render.fences`` of the layout
    engineer); returns the files written.  The runs are re-simulated from
    their recorded initial poses (deterministic)."""
    from pathlib import Path

    from partfeeder.feeders.fences.design import saved_layout
    from partfeeder.io.design_json import part_from_design
    from partfeeder.physics.conveyor import simulate_layout

    try:
        from partfeeder.render.fences import animate_traversal, plot_layout
    except ImportError:
        return []
    part = part_from_design(data)
    layout = saved_layout(data, part)
    ok = physics["run_success"]
    order = [i for i, g in enumerate(ok) if not g] + [i for i, g in enumerate(ok) if g]
    runs = []
    for i in order[:n]:
        runs.append(simulate_layout(part, layout, mu_fence=float(physics["mu_fence"]),
                                    mu_belt=float(physics["mu_belt"]),
                                    initial_pose=tuple(physics["initial_poses"][i]),
                                    belt_speed=float(physics["belt_speed"]),
                                    dt=float(physics.get("dt", 0.004))))
    if not runs:
        return []
    out = Path(out)
    labels = ", ".join(f"run {i + 1} {'ok' if ok[i] else 'FAILED'}" for i in order[:n])
    files = list(plot_layout(part, layout, [r.poses for r in runs], out / f"{stem}-runs",
                             title=f"{part.name}: pymunk runs ({labels})"))
    files.append(animate_traversal(part, layout, runs[0].poses, out / f"{stem}-run.gif"))
    return files
