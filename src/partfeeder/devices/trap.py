"""Traps in the track of a vibratory bowl feeder (R.-P. Berretty, *Geometric
design of part feeders*, PhD thesis, Utrecht University, 2000, ch. 6): a trap
that feeds exactly one stable orientation, verified by the exact analysis."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pydantic import Field, field_validator

from partfeeder.devices.record import Design, Device, FeedRateOptions, Verification
from partfeeder.errors import InternalCheckFailed, InvalidInput

__all__ = ["TrapOptions", "design_trap", "analyse_trap", "DEVICE"]

class TrapOptions(FeedRateOptions):
    """Options of ``partfeeder trap --kind KIND`` (lengths in part units)."""

    kind: str = Field(description="balcony | reverse-balcony | balcony-pair | gap | canyon | "
                      "slot | polygon | any (every kind but polygon; the best by choose)")
    choose: str = Field("margin", description="margin | yield: which orientation (and, with "
                        "kind any, which kind) to feed; yield = the most probable orientation "
                        "a trap can feed.")
    track_width: float | None = Field(None, description="Track width, part units; default "
                                      "1.25 x the tallest stable orientation.")
    feed: float | None = Field(None, description="Feed this stable orientation (degrees, as "
                               "printed); default: the one with the largest margin.")
    vertices: int = Field(4, description="Polygon traps: at most this many vertices.")
    seed: int = Field(0, description="Polygon traps: search seed.")
    jam_check: int = Field(0, ge=0, description="The jam rule: run the design this many times "
                           "per orientation on the MuJoCo track and refuse it (with --choose "
                           "yield or --kind any: take the next candidate) when some "
                           "orientation jams in more than 5 % of the runs; 0: off.")

    @field_validator("kind")
    @classmethod
    def _kind(cls, v: str) -> str:
        from partfeeder.traps import KINDS as kinds

        if v not in (*kinds, "any"):
            raise InvalidInput(f"unknown trap kind {v!r}; use one of {', '.join(kinds)} or any")
        return v

    @field_validator("choose")
    @classmethod
    def _choose(cls, v: str) -> str:
        if v not in ("margin", "yield"):
            raise InvalidInput(f"--choose must be margin or yield, not {v!r}")
        return v


def _finish(part: Any, d: Any, opts: Any, device: str = "trap",
            candidates: list[Any] | None = None,
            jams: dict[str, Any] | None = None) -> Design:
    """The JSON (with the tolerance of a verified trap) and the record."""
    from partfeeder.io.jsonable import jsonable
    from partfeeder.traps import trap_json
    from partfeeder.traps.model import MODEL
    from partfeeder.traps.tolerance import trap_tolerance

    tt: dict[str, Any] | None = None
    if d.verified:
        i = [v.fed for v in d.verdicts].index(True)
        tt = dict(trap_tolerance(d.trap, d.placements, i).to_dict())
        if d.kind == "gap":
            tt["shift_up"] = tt["shift_down"] = None  # a gap spans the track
    data = trap_json(d, tt, speed=opts.speed, spacing=opts.spacing)
    if candidates:
        data["candidates"] = [c.to_dict() for c in candidates]
    if jams is not None:
        data["jam_check"] = jams
        if jams["jams"]:
            data["track_warnings"] = [*data["track_warnings"], (
                f"jams: in {jams['max_rate']:.0%} of {jams['trials']} track runs of some "
                "orientation the part wedged in the cut-out (neither fed nor rejected)")]
    data = jsonable(data)
    ver = Verification(len(d.placements), 1.0 if d.verified else 0.0, MODEL)
    return Design(device, part, opts, ver, d, data,
                  {"tolerance": tt, "candidates": candidates or []})


def _build(part: Any, opts: Any, source: str | None) -> Design:
    from partfeeder.traps.design import design_trap as plan_trap

    rad = None if opts.feed is None else math.radians(opts.feed)
    cands: list[Any] = []
    screen = None
    if opts.jam_check > 0:
        from partfeeder.traps.choice import jam_screen

        screen = jam_screen(opts.jam_check, opts.seed)
    jams = None
    if opts.choose == "yield" or opts.kind == "any":
        from partfeeder.traps.choice import choose_trap

        d, cands = choose_trap(part, None if opts.kind == "any" else (opts.kind,),
                               opts.track_width, criterion=opts.choose, feed=rad,
                               seed=opts.seed, vertices=opts.vertices, screen=screen)
        jams = cands[0].jam_check
    else:
        d = plan_trap(part, opts.kind, opts.track_width, seed=opts.seed,
                      vertices=opts.vertices, feed=rad)
        jams = screen(d) if screen is not None else None
    if not d.verified:
        raise InternalCheckFailed("internal check failed: design did not verify")
    return _finish(part, d, opts, candidates=cands, jams=jams)


def design_trap(part: Any, kind: str, **options: Any) -> Design:
    """A trap of ``kind`` that feeds exactly one stable orientation of
    ``part``, verified by the exact analysis of every stable orientation
    (spec §6.2-6.3); ``options`` are those of :class:`TrapOptions`.

    (:func:`partfeeder.traps.design.design_trap` is the search alone.)

    Examples
    --------
    >>> from partfeeder.geometry import Part
    >>> L = Part.from_vertices([[0, 0], [60, 0], [60, 12], [24, 12], [24, 40], [8, 40], [0, 28]])
    >>> d = design_trap(L, "balcony")
    >>> d.to_json()["schema"], d.verification.verified
    ('partfeeder/trap-design@1', True)
    """
    return DEVICE.design(part, kind=kind, **options)


def analyse_trap(part: Any, trap: Mapping[str, Any] | str | Path, *,
                 track_width: float | None = None, speed: float | None = None,
                 spacing: float | None = None) -> Design:
    """The exact analysis of a given trap (``partfeeder trap --analyse``):
    ``trap`` is a trap object (docs/formats.md) or the path of a JSON file
    holding one (or a saved trap design).  The result need not feed one
    orientation: its ``verification.verified`` says whether it does.

    Raises
    ------
    InvalidInput
        If the file cannot be read or the trap is malformed.
    """
    from partfeeder.io.design_json import load_design
    from partfeeder.io.kinds import json_kind, require_kind
    from partfeeder.traps import evaluate, trap_from_json

    raw: Any = trap
    if isinstance(trap, str | Path):
        if Path(trap).exists():
            require_kind(trap, "trap")  # a mesh, a drawing, a folder, binary data, empty
        try:
            raw = json.loads(Path(trap).read_text(encoding="utf-8"))
        except FileNotFoundError as exc:
            raise InvalidInput(f"cannot read trap file {str(trap)!r}: no such file") from exc
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise InvalidInput(f"cannot read trap file {str(trap)!r}: {exc}") from exc
        require_kind(trap, "trap", json_kind(raw))  # a part, another device's design
        if isinstance(raw, dict) and "schema" in raw:
            raw = load_design(trap)
    if track_width is not None and isinstance(raw, dict):
        raw = {**raw, "track_width": track_width, "trap": None}
    t = trap_from_json(raw, part)
    d = evaluate(part, t, kind=t.kind)
    opts = TrapOptions(kind=t.kind, track_width=track_width, speed=speed, spacing=spacing)
    return _finish(part, d, opts)


DEVICE = Device(
    name="trap",
    part_kind="planar",
    summary="Trap that feeds exactly one stable orientation on a vibratory-bowl track.",
    schema="partfeeder/trap-design@1",
    options=TrapOptions,
    build=_build,
    resimulate="partfeeder.traps:resimulate",
    section="ch. 6",
)
