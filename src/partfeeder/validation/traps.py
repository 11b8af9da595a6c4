"""Trap designs on a physical vibratory track (MuJoCo), against the exact model.

``partfeeder validate TRAP_DESIGN.json --physics --trials N`` runs, for a
``partfeeder/trap-design@1`` design, the MuJoCo track of
:mod:`partfeeder.physics.track`:

- per stable orientation (spec §6.1, R.-P. Berretty, *Geometric design of
  part feeders*, PhD thesis, Utrecht University, 2000): ``N`` runs with the
  part in that orientation at a random position before the trap (front
  ``0.05-0.5`` diameters before the first cut-out after a one-diameter
  run-up, ``0-5 %`` of the track width off the railing, random drive
  phase); the share fed, fallen, jammed (wedged at the trap, neither fed
  nor rejected) and stuck, with Wilson intervals, against
  the exact analysis's prediction (§6.2);
- ``N`` runs with the part dropped in a uniformly random in-plane
  orientation up to 10 % of the track width off the railing, two diameters
  before the trap: the measured probability of each stable orientation
  when it reaches the trap (against the quasi-static push-function
  estimate, :func:`partfeeder.throughput.orientation_probabilities`) and
  the measured yield (share of all runs fed in the fed orientation).

A run *agrees* when the part is fed (still in its orientation, not flipped)
where the analysis says fed, and falls where it says rejected; a jammed
part (no progress at the trap within
:data:`partfeeder.physics.track.JAM_TIME`) agrees with neither and is
counted separately (``jammed`` per orientation, ``jams`` per design).  Each disagreement is
attributed to the physical limits of the quasi-static model
(:func:`partfeeder.physics.track.physical_limits`): the static margin ``delta`` lost to the track's
tilt and the railing's friction, and the fall time the part needs over the
cut-out at its conveying speed.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from partfeeder.physics.track import rejection_depths, track_warnings, unsafe_lengths
from partfeeder.validation.physics import PhysicsResult
from partfeeder.validation.tolerance import wilson_interval

__all__ = ["run_trap_physics", "unsafe_lengths", "rejection_depths", "trap_physics_lines",
           "disagreement_cause", "track_warnings"]

#: a fed run must end within this angle of its orientation (radians)
ORIENTATION_SLACK = math.radians(10.0)

def disagreement_cause(row: dict[str, Any], margin: float, delta: float, need: float,
                       hold: float = 0.0) -> str:
    """Why the runs of one orientation (a ``per_orientation`` row) disagree
    with the exact analysis: the largest group of disagreeing runs, with the
    physical limit that explains it (module docstring).  ``margin`` is the
    design's margin, ``delta`` the static margin limit and ``need`` the
    shortest unsafe length a part at the conveying speed falls over, ``hold``
    :func:`partfeeder.physics.track.railing_hold_depth`."""
    pred_fed = row["predicted"] == "fed"
    unsafe = float(row.get("unsafe_length") or 0.0)
    bad = {k: int(row.get(k, 0)) for k in ("fed", "fell", "jammed", "stuck", "turned")}
    if pred_fed:
        bad["fed"] = 0
        top = max(bad, key=lambda k: bad[k])
        if top == "jammed":
            return "jammed: tips into the cut-out and wedges"
        if top == "stuck":
            return "stuck before the trap (no progress)"
        if top == "turned":
            return ("turned in the plane: over the cut-out the conveying friction acts on "
                    "the supported area only, off the centre of mass, and yaws the part "
                    "(the model keeps its orientation)")
        if margin < delta:
            return (f"falls: static margin {margin:.3g} below the tilt/railing limit "
                    f"{delta:.3g}")
        return "falls: bounces off the supported area while hopping (dynamic)"
    bad["fell"] = 0
    top = max(bad, key=lambda k: bad[k])
    if top == "jammed":
        return "jams: tips into the cut-out and wedges against its far edge"
    if top == "stuck":
        return "stuck before the trap (no progress)"
    if top == "turned":
        return ("turns in the plane over the cut-out (friction on the supported area only) "
                "and passes in another orientation")
    depth = float(row.get("rejection_depth") or 0.0)
    if row.get("tips_towards_railing") and depth <= hold:
        return (f"held by the railing: it would tip towards the railing with its centre of "
                f"mass only {depth:.3g} beyond the support's edge, within the railing-hold "
                f"depth t (mu + tan(tilt)/2) = {hold:.3g}")
    if unsafe < need:
        return (f"passes: unsafe over only {unsafe:.3g} of track, less than speed x fall "
                f"time {need:.3g}: crosses the cut-out before it falls")
    if margin < delta:
        return (f"passes: unsafe by less than the tilt/railing limit {delta:.3g}; the "
                "railing's reaction and friction hold it")
    return "passes while hopping over the cut-out (dynamic)"


def run_trap_physics(data: dict[str, Any], trials: int, seed: int = 0, *,
                     progress: Callable[[int], None] | None = None,
                     settings: Any = None, random_trials: int | None = None,
                     run_random: bool = True) -> PhysicsResult:
    """Validate a trap design on the MuJoCo track (module docstring).

    ``trials`` runs per stable orientation, plus ``random_trials`` (default
    ``trials``) runs from random orientations.  ``PhysicsResult.success``
    holds one entry per per-orientation run (agrees with the analysis);
    ``extra`` has ``per_orientation``, ``random``, ``track`` and
    ``conveying_speed``.
    """
    import mujoco

    from partfeeder.io.design_json import part_from_design
    from partfeeder.physics.track import (
        TrackSettings,
        physical_limits,
        railing_hold_depth,
        run_trial,
        track_scene,
    )
    from partfeeder.throughput import feed_rate, orientation_probabilities
    from partfeeder.traps import evaluate, trap_from_json

    part = part_from_design(data)
    trap = trap_from_json(data, part)
    d = evaluate(part, trap, kind=str(data.get("kind", trap.kind)))
    s = settings or TrackSettings()
    scene = track_scene(part, trap, s, units=part.units)
    model = mujoco.MjModel.from_xml_string(scene.xml)
    rng = np.random.default_rng(seed)
    D, W = scene.diameter, scene.track_width
    unsafe = unsafe_lengths(d.verdicts)
    depths = rejection_depths(d.placements, d.verdicts, trap)
    want = d.fed_orientation
    margin = float(data.get("margin") or d.margin or math.nan)
    success: list[bool] = []
    finals: list[float | None] = []
    rows: list[dict[str, Any]] = []
    speeds: list[float] = []
    notes: list[str] = []
    period = d.period
    for v, p in zip(d.verdicts, d.placements, strict=True):
        counts = {"fed": 0, "fell": 0, "jammed": 0, "stuck": 0, "flipped": 0, "turned": 0}
        offs = []
        for _ in range(trials):
            tr = run_trial(scene, v.orientation, model=model,
                           x_gap=float(rng.uniform(0.05, 0.5)) * D, settle=1.0 * D,
                           y_offset=float(rng.uniform(0.0, 0.05)) * W,
                           phase=float(rng.uniform(0, 2 * math.pi)))
            turned = abs(math.remainder(tr.orientation - v.orientation, period)) > \
                ORIENTATION_SLACK
            fed = tr.outcome == "fed" and not tr.flipped and not turned
            counts["fed" if fed else tr.outcome if tr.outcome in ("jammed", "stuck", "fell")
                   else "turned"] += 1
            counts["flipped"] += int(tr.flipped and tr.outcome == "fed")
            if math.isfinite(tr.speed):
                speeds.append(tr.speed)
            if math.isfinite(tr.entry_offset):
                offs.append(tr.entry_offset)
            success.append(fed == v.fed and tr.outcome not in ("jammed", "stuck"))
            finals.append(tr.orientation if tr.outcome == "fed" else None)
            if progress is not None:
                progress(1)
        n = trials
        lo, hi = wilson_interval(counts["fed"], n)
        jlo, jhi = wilson_interval(counts["jammed"], n)
        agree = (counts["fed"] == n) if v.fed else (counts["fell"] == n)
        rows.append({"orientation": v.orientation, "predicted": "fed" if v.fed else "rejected",
                     "trials": n, "fed": counts["fed"], "fell": counts["fell"],
                     "jammed": counts["jammed"], "stuck": counts["stuck"],
                     "turned": counts["turned"],
                     "fed_rate": counts["fed"] / n, "fed_interval": [lo, hi],
                     "jam_rate": counts["jammed"] / n, "jam_interval": [jlo, jhi],
                     "agrees": bool(agree), "unsafe_length": unsafe[len(rows)],
                     "rejection_depth": depths[len(rows)][0],
                     "tips_towards_railing": depths[len(rows)][1],
                     "max_railing_offset": float(max(offs)) if offs else None,
                     "distance_from_railing": float(p.com[1])})
    v_mean = float(np.median(speeds)) if speeds else math.nan
    cy = max(float(p.com[1]) for p in d.placements)
    lim = physical_limits(scene.thickness, cy, s, scene.scale)
    delta = lim["static_margin"]
    need = v_mean * lim["fall_time"] if math.isfinite(v_mean) else math.nan
    hold = railing_hold_depth(scene.thickness, s)
    for r in rows:
        if not r["agrees"]:
            r["cause"] = disagreement_cause(r, margin, delta, need, hold)
            notes.append(f"orientation {math.degrees(r['orientation']):.1f}°: predicted "
                         f"{r['predicted']}, fed {r['fed']}/{r['trials']}, fell {r['fell']}, "
                         f"jammed {r['jammed']}, stuck {r['stuck']}: {r['cause']}")
    n_runs = sum(r["trials"] for r in rows)
    n_jam = sum(r["jammed"] for r in rows)
    extra: dict[str, Any] = {
        "per_orientation": rows,
        "jams": {"jammed": n_jam, "runs": n_runs,
                 "rate": n_jam / n_runs if n_runs else math.nan,
                 "interval": list(wilson_interval(n_jam, n_runs)) if n_runs else
                 [math.nan, math.nan]},
        "conveying_speed": v_mean,
        "track": {**s.to_dict(), "thickness": scene.thickness, "track_width": W,
                  "units": part.units},
        "limits": {"static_margin": delta, "fall_time": lim["fall_time"],
                   "min_unsafe_length": need, "design_margin": margin,
                   "railing_hold_depth": hold},
    }
    if run_random:
        nr = trials if random_trials is None else int(random_trials)
        probs = orientation_probabilities(part)
        seen = [0] * len(probs)
        unsettled = fed_want = fed_other = 0
        for _ in range(nr):
            tr = run_trial(scene, float(rng.uniform(0, 2 * math.pi)), model=model,
                           x_gap=0.05 * D, settle=2.0 * D,
                           y_offset=float(rng.uniform(0.0, 0.1)) * W,
                           phase=float(rng.uniform(0, 2 * math.pi)))
            k = min(range(len(probs)), key=lambda j: abs(math.remainder(
                tr.entry_orientation - probs[j][0], period)))
            settled = abs(math.remainder(tr.entry_orientation - probs[k][0], period)) <= \
                ORIENTATION_SLACK
            if settled:
                seen[k] += 1
            else:
                unsettled += 1
            fed = tr.outcome == "fed" and not tr.flipped
            if fed:
                ok = want is not None and abs(math.remainder(tr.orientation - want, period)) \
                    <= ORIENTATION_SLACK
                fed_want += int(ok)
                fed_other += int(not ok)
            if progress is not None:
                progress(1)
        y_lo, y_hi = wilson_interval(fed_want, nr)
        extra["random"] = {
            "trials": nr,
            "orientation_probability": [
                {"orientation": o, "quasi_static": p, "measured": seen[j] / nr,
                 "interval": list(wilson_interval(seen[j], nr)),
                 "measured_settled": seen[j] / max(1, nr - unsettled),
                 "interval_settled": list(wilson_interval(seen[j], nr - unsettled))}
                for j, (o, p) in enumerate(probs)],
            "unsettled": unsettled / nr,
            "yield": fed_want / nr, "yield_interval": [y_lo, y_hi],
            "fed_wrong_orientation": fed_other / nr,
        }
        if math.isfinite(v_mean) and v_mean > 0:
            fr = feed_rate(v_mean, float(data.get("feed_rate", {}).get("spacing") or 2 * D),
                           fed_want / nr, "MuJoCo track (random arrivals)")
            extra["feed_rate"] = fr.to_dict()
    return PhysicsResult(
        engine=f"mujoco {mujoco.__version__}",
        model=("vibratory track section (MuJoCo): railing, surface tilted "
               f"{math.degrees(s.tilt):.1f}° towards it, the design's cut-out; part extruded to "
               f"{scene.thickness:.3g} {part.units}, conveyed by a {s.drive.frequency:g} Hz, "
               f"{s.drive.amplitude * 1e3:g} mm, {math.degrees(s.drive.angle):g}° drive "
               f"(throw number {s.drive.throw_number:.2f}); fed = past the cut-out in its "
               "orientation, rejected = fell"),
        success=tuple(success), finals=tuple(finals), notes=tuple(notes), extra=extra)


def trap_physics_lines(ph: dict[str, Any]) -> list[str]:
    """Lines for people: per orientation prediction against the track, the
    measured orientation probabilities and yield."""
    u = ph.get("track", {}).get("units", "")
    lines = [f"track: conveying speed {ph['conveying_speed']:.3g} {u}/s; static margin lost "
             f"to tilt and railing {ph['limits']['static_margin']:.3g} {u} (design margin "
             f"{ph['limits']['design_margin']:.3g}); fall time {ph['limits']['fall_time']:.3g} s"]
    for r in ph["per_orientation"]:
        lo, hi = r["fed_interval"]
        lines.append(f"  {math.degrees(r['orientation']):7.2f}°: predicted {r['predicted']:8s} "
                     f"fed {r['fed']}/{r['trials']} ({lo:.0%}–{hi:.0%}), fell {r['fell']}, "
                     f"jammed {r.get('jammed', 0)}, stuck {r['stuck']}, turned {r['turned']}"
                     + ("" if r["agrees"] else "  <- disagrees"))
    rnd = ph.get("random")
    if rnd:
        lines.append(f"random arrivals ({rnd['trials']} runs): " + ", ".join(
            f"{math.degrees(o['orientation']):.1f}° {o['measured']:.0%} (of the settled "
            f"{o['measured_settled']:.0%}; quasi-static {o['quasi_static']:.0%})"
            for o in rnd["orientation_probability"])
            + f", unsettled {rnd['unsettled']:.0%}; yield {rnd['yield']:.1%} (Wilson "
            f"{rnd['yield_interval'][0]:.1%}–{rnd['yield_interval'][1]:.1%}), fed in a wrong "
            f"orientation {rnd['fed_wrong_orientation']:.1%}")
        fr = ph.get("feed_rate")
        if fr:
            lines.append(f"measured feed rate: {fr['parts_per_minute']:.1f} parts/min at "
                         f"{fr['speed']:.3g} {u}/s, spacing {fr['spacing']:.3g} {u}")
    return lines
