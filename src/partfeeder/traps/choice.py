"""Choosing among traps: the one with the highest yield (spec 6.3).

A trap feeds one stable orientation; a part arrives in each stable
orientation with the quasi-static probability of
:func:`partfeeder.throughput.orientation_probabilities`, so the yield of a
trap (share of arriving parts it delivers) is the probability of the
orientation it feeds.  When traps of several kinds, or one kind for several
orientations, have the feeding property (R.-P. Berretty, *Geometric design
of part feeders*, PhD thesis, Utrecht University, 2000, §6.3: the balcony
pair, canyon and slot can select different orientations), the feeder with
the highest yield delivers the most parts per minute.

:func:`choose_trap` designs every candidate with :func:`design_trap`
(``feed=`` each stable orientation), and ranks them by

1. whether the design's margin is at least the margin the vibrating track
   needs (one-parameter kinds: both sides of the interval keep what
   :func:`partfeeder.physics.track.trap_margin_needs` asks, ``physical``;
   the others: :func:`partfeeder.physics.track.physical_margin_limit`: the static
   margin a track tilted towards its railing leaves undecided, and the
   measured dynamic margin; designs below it are physically marginal,
   docs/traps.md "On a vibrating track"),
2. yield (``criterion="yield"``) or margin (``criterion="margin"``),
3. then the other of the two;

and, with a ``screen`` (the jam rule, ``partfeeder trap --jam-check N``),
the first candidate in that order whose physics jam rate is at most
:data:`partfeeder.physics.track.MAX_JAM_RATE` is chosen.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from partfeeder.errors import InvalidInput, NoDesignExists
from partfeeder.geometry.part import Part
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance
from partfeeder.traps.design import TrapDesign, design_trap
from partfeeder.traps.model import stable_placements

__all__ = ["Candidate", "choose_trap", "jam_screen", "CHOOSABLE_KINDS"]

#: kinds tried by ``choose_trap(kinds=None)`` (polygon searches are slow and
#: seeded; ask for them explicitly)
CHOOSABLE_KINDS = ("balcony", "reverse-balcony", "balcony-pair", "gap", "canyon", "slot")


@dataclass(frozen=True)
class Candidate:
    """One trap design considered by :func:`choose_trap`."""

    kind: str
    orientation: float
    yield_: float
    margin: float
    buildable: bool
    design: TrapDesign
    jam_check: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        out = {"kind": self.kind, "orientation": self.orientation, "yield": self.yield_,
               "margin": self.margin, "margin_above_physical_limit": self.buildable}
        if self.jam_check is not None:
            out["jam_rate"] = self.jam_check["max_rate"]
            out["jams"] = self.jam_check["jams"]
        return out


def choose_trap(part: Part, kinds: tuple[str, ...] | None = None,
                track_width: float | None = None, *, criterion: str = "yield",
                min_margin: float | None = None, feed: float | None = None,
                tol: Tolerance = DEFAULT_TOLERANCE,
                screen: Callable[[TrapDesign], dict[str, Any]] | None = None,
                **design_options: Any) -> tuple[TrapDesign, list[Candidate]]:
    """The best trap among ``kinds`` (default :data:`CHOOSABLE_KINDS`) and
    every orientation each can feed, and all candidates (best first).

    Parameters
    ----------
    min_margin : float, optional
        Margins below this are physically marginal (default: one-parameter
        kinds must meet both needs of
        :func:`partfeeder.physics.track.trap_margin_needs`, ``physical``; the
        others :func:`partfeeder.physics.track.physical_margin_limit` of the
        default track).
    criterion : {"yield", "margin"}
    feed : float, optional
        Only traps feeding this stable orientation (radians).
    screen : callable, optional
        The jam rule: called on the candidates in ranked order (a
        :func:`partfeeder.physics.track.jam_check` of the design, a dict with
        ``jams`` and ``max_rate``) until one does not jam; that one is chosen
        and the screened ones that jam are ranked last (least jamming first).
        Without it nothing is run on the track.

    Raises
    ------
    NoDesignExists
        No kind feeds any orientation alone.

    Examples
    --------
    >>> r = Part.from_vertices([[0, 0], [40, 0], [40, 20], [0, 20]])
    >>> d, cands = choose_trap(r, ("balcony", "reverse-balcony"))
    >>> d.kind, round(d.fed_orientation, 4), round(cands[0].yield_, 3)
    ('balcony', 1.5708, 0.705)
    >>> [(c.kind, round(c.yield_, 3)) for c in cands[1:]]
    [('reverse-balcony', 0.295)]
    """
    from partfeeder.throughput import orientation_probabilities

    if criterion not in ("yield", "margin"):
        raise InvalidInput(f"criterion must be 'yield' or 'margin', not {criterion!r}")
    given = min_margin is not None
    if min_margin is None:
        from partfeeder.physics.track import physical_margin_limit

        min_margin = physical_margin_limit(part)
    probs = orientation_probabilities(part, tol)
    pl, _ = stable_placements(part, tol)
    if feed is not None:
        from partfeeder.traps.design import _orientation_index

        pl = [pl[_orientation_index(pl, float(feed))]]
    cands: list[Candidate] = []
    for kind in kinds or CHOOSABLE_KINDS:
        for p in pl:
            try:
                d = design_trap(part, kind, track_width, tol, feed=p.orientation,
                                **design_options)
            except NoDesignExists:
                continue
            if not d.verified or d.fed_orientation is None:
                continue
            y = next((q for o, q in probs if tol.same_angle(o, d.fed_orientation)), 0.0)
            m = float(d.margin) if math.isfinite(d.margin) else 0.0
            ok = bool(d.physical["satisfied"]) if d.physical and not given else \
                m >= min_margin
            cands.append(Candidate(kind, float(d.fed_orientation), float(y), m, ok, d))
    if not cands:
        raise NoDesignExists("no trap of kind " + ", ".join(kinds or CHOOSABLE_KINDS)
                             + " feeds exactly one stable orientation of this part")
    if criterion == "yield":
        cands.sort(key=lambda c: (not c.buildable, -c.yield_, -c.margin))
    else:
        cands.sort(key=lambda c: (not c.buildable, -c.margin, -c.yield_))
    if screen is not None:
        for k, c in enumerate(cands):
            cands[k] = replace(c, jam_check=screen(c.design))
            if not cands[k].jam_check["jams"]:  # type: ignore[index]
                break
        checked = [c for c in cands if c.jam_check is not None]
        passed = [c for c in checked if not c.jam_check["jams"]]  # type: ignore[index]
        bad = sorted((c for c in checked if c.jam_check["jams"]),  # type: ignore[index]
                     key=lambda c: c.jam_check["max_rate"])  # type: ignore[index]
        cands = passed + [c for c in cands if c.jam_check is None] + bad
    return cands[0].design, cands


def jam_screen(trials: int, seed: int = 0) -> Callable[[TrapDesign], dict[str, Any]]:
    """The jam rule as a ``screen`` for :func:`choose_trap` (or to call on one
    design): :func:`partfeeder.physics.track.jam_check` of the design's trap
    with ``trials`` track runs per stable orientation."""

    def screen(d: TrapDesign) -> dict[str, Any]:
        from partfeeder.physics.track import jam_check

        return jam_check(d.part, d.trap, [v.orientation for v in d.verdicts], trials=trials,
                         seed=seed)

    return screen
