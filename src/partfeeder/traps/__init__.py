"""Traps for vibratory bowl feeders (spec chapter 6).

- :mod:`~partfeeder.traps.model`: track, railing, stable orientations against
  the railing, traps, safety (spec 6.1).
- :mod:`~partfeeder.traps.analysis`: exact fed/rejected decision and where a
  part falls, any polygonal part and trap (spec 6.2.1).
- :mod:`~partfeeder.traps.convex`: the fast path for convex part and trap
  (spec 6.2.2).
- :mod:`~partfeeder.traps.design`: balcony, reverse balcony, balcony pair,
  gap, canyon, slot with their feasible regions (spec 6.3.1-6.3.4).
- :mod:`~partfeeder.traps.polygonal`: search for k-vertex traps (spec 6.3.5).
- :mod:`~partfeeder.traps.tolerance`: how much a trap may grow, shrink or
  shift (spec 6.5).

Traps are filters, not transfer functions: a trap keeps or rejects each
orientation and never maps one orientation to another, so they do not plug
into :mod:`partfeeder.planning` (which plans over monotonic transfer
functions); the decision is the exact analysis of spec 6.2.
"""

from __future__ import annotations

import math
from typing import Any

from partfeeder.errors import InvalidDesign, InvalidInput
from partfeeder.geometry.part import Part
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance
from partfeeder.traps.analysis import TrapVerdict, analyse, is_safe
from partfeeder.traps.design import KINDS, TrapDesign, design_trap, evaluate, trap_from_parameters
from partfeeder.traps.model import MODEL, PlacedPart, Trap, default_track_width, stable_placements

__all__ = [
    "SCHEMA",
    "KINDS",
    "MODEL",
    "Trap",
    "PlacedPart",
    "TrapDesign",
    "TrapVerdict",
    "analyse",
    "design_trap",
    "evaluate",
    "stable_placements",
    "default_track_width",
    "trap_json",
    "trap_from_json",
    "resimulate",
]

SCHEMA = "partfeeder/trap-design@1"


def trap_json(d: TrapDesign, tolerance: dict[str, Any] | None = None, *,
              speed: float | None = None, spacing: float | None = None) -> dict[str, Any]:
    """The ``partfeeder/trap-design@1`` object (docs/formats.md): common fields,
    ``kind``, ``parameters``, ``feasible_region``, ``fed_orientation``,
    ``orientations`` (``{orientation, fed, falls_at, probability}``),
    ``verified``, and ``feed_rate`` (:func:`partfeeder.throughput.trap_feed_rate`
    at track ``speed`` and part ``spacing``, defaults stated there) with
    ``physical_margin_limit`` (:func:`partfeeder.physics.track.physical_margin_limit`),
    ``physical_margins`` (one-parameter kinds: ``TrapDesign.physical``, the
    margins kept on the fed and the reject side against the track's needs)
    and ``track_warnings`` (:func:`partfeeder.physics.track.track_warnings`;
    per orientation ``rejection_depth``, ``tips_towards_railing``,
    ``unsafe_length``)."""
    from partfeeder.io.design_json import common_fields
    from partfeeder.mechanics.push import push_function
    from partfeeder.physics.track import physical_margin_limit
    from partfeeder.throughput import trap_feed_rate

    f = push_function(d.part)
    final = d.fed_orientation if d.fed_orientation is not None else math.nan
    data = common_fields(SCHEMA, d.part, f.stable, d.period, final, d.verified, MODEL)
    rate, probs = trap_feed_rate(d.part, d.fed_orientation if d.verified else None,
                                 speed=speed, spacing=spacing)
    from partfeeder.physics.track import track_warnings

    extra, warns = track_warnings(d, speed=rate.speed)
    if d.fed_orientation is None:
        data["final_orientation"] = None  # no orientation is fed alone
    data.update({
        "kind": d.kind,
        "parameters": d.parameters,
        "track_width": d.track_width,
        "feasible_region": d.region,
        "margin": None if math.isnan(d.margin) else d.margin,
        "fed_orientation": d.fed_orientation,
        "orientations": [
            {"orientation": v.orientation, "fed": v.fed, "falls_at": v.falls_at,
             "distance_from_railing": float(p.com[1]), "method": v.method,
             "probability": next((q for o, q in probs if DEFAULT_TOLERANCE.same_angle(
                 o, v.orientation)), None), **x}
            for v, p, x in zip(d.verdicts, d.placements, extra, strict=True)
        ],
        "feed_rate": rate.to_dict(),
        "physical_margin_limit": physical_margin_limit(d.part),
        "physical_margins": d.physical or None,
        "track_warnings": warns,
        "trap": d.trap.to_dict(),
        "frame": ("track frame: railing y = 0, parts move in +x; falls_at is the x of the "
                  "centre of mass at the first unsafe placement over the cut-out 'trap'"),
    })
    if d.critical:
        data["critical"] = d.critical
    if tolerance is not None:
        data["tolerance"] = tolerance
    return data


def trap_from_json(data: dict[str, Any], part: Part, tol: Tolerance = DEFAULT_TOLERANCE
                   ) -> Trap:
    """The trap of a design object or of a trap file ``{"kind", "parameters",
    "track_width"}`` (``track_width`` optional); stored cut-out polygons win."""
    from partfeeder.io.schemas import validate_trap_file

    validate_trap_file(data)  # every field, before any is used
    kind = str(data.get("kind", "polygon"))
    params = data.get("parameters")
    if params is None and "vertices" in data:
        params = {"vertices": data["vertices"]}
    if not isinstance(params, dict):
        raise InvalidDesign("trap file has no 'parameters' object")
    if kind not in KINDS:
        raise InvalidDesign(f"unknown trap kind {kind!r}; use one of {', '.join(KINDS)}")
    try:
        W = float(data["track_width"]) if data.get("track_width") is not None else \
            default_track_width(part, tol)
    except (TypeError, ValueError) as exc:
        raise InvalidDesign(f"bad track_width: {exc}") from exc
    polys = (data.get("trap") or {}).get("polygons") if isinstance(data.get("trap"), dict) \
        else None
    try:
        if polys:
            return Trap.from_polygons(polys, kind=kind, parameters=params, track_width=W,
                                      tol=tol)
        from partfeeder.traps.design import _long

        pl, _ = stable_placements(part, tol)
        return trap_from_parameters(kind, params, W, _long(pl))
    except InvalidInput as exc:
        raise InvalidDesign(f"trap in file: {exc}") from exc


def resimulate(data: dict[str, Any], n_random: int = 1000, seed: int = 0) -> dict[str, Any]:
    """Re-check a saved trap design (``partfeeder simulate``): the exact
    analysis of every orientation, plus ``n_random`` random placements per
    orientation checked by direct construction of the supported area (and the
    reported falling placements just past ``falls_at``)."""
    import numpy as np

    from partfeeder.io.design_json import part_from_design

    part = part_from_design(data)
    trap = trap_from_json(data, part)
    d = evaluate(part, trap, kind=str(data.get("kind", trap.kind)))
    rng = np.random.default_rng(seed)
    rows, agree = [], True
    for p, v in zip(d.placements, d.verdicts, strict=True):
        x0, x1 = p.x_range
        lo = min(float(T[:, 0].min()) for T in trap.polygons) - x1
        hi = max(float(T[:, 0].max()) for T in trap.polygons) - x0
        qs = rng.uniform(lo, hi, n_random)
        unsafe = [float(q) for q in qs if not is_safe(p, trap, float(q))]
        ok = (v.fed and not unsafe) or (not v.fed and (v.witness is None or not is_safe(
            p, trap, v.witness)) and all(any(a <= q <= b for a, b in v.unsafe) for q in unsafe))
        agree &= bool(ok)
        rows.append({"orientation": v.orientation, "fed": v.fed, "falls_at": v.falls_at,
                     "random_unsafe": len(unsafe), "agrees": bool(ok)})
    want = data.get("fed_orientation")
    match = want is not None and d.fed_orientation is not None and \
        DEFAULT_TOLERANCE.same_angle(float(want), d.fed_orientation)
    return {
        "schema": "partfeeder/simulation@1",
        "design_schema": SCHEMA,
        "model": MODEL,
        "orientations": rows,
        "expected_fed_orientation": want,
        "fed_orientation": d.fed_orientation,
        "random_placements": n_random,
        # orientations whose outcome is as designed (the wanted one fed, the others
        # rejected) and confirmed by the random placements
        "success_rate": sum(r["agrees"] and (r["fed"] == (want is not None and  # type: ignore[misc]
                            DEFAULT_TOLERANCE.same_angle(float(want), r["orientation"])))  # type: ignore[arg-type]
                            for r in rows) / max(1, len(rows)),
        "verified": bool(d.verified and match and agree),
    }
