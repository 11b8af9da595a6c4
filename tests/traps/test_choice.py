"""Choosing the trap with the highest yield: every candidate is a verified
design, the chosen one has the largest yield among the physically sound
ones, and it is the design of its kind for that orientation."""

from __future__ import annotations

import math

import pytest
from tests.parts import bracket, triangle

from partfeeder.errors import InvalidInput, NoDesignExists
from partfeeder.geometry import Part
from partfeeder.throughput import orientation_probabilities
from partfeeder.traps.choice import choose_trap
from partfeeder.traps.design import design_trap


def test_yield_choice_on_a_triangle() -> None:
    part = triangle()
    d, cands = choose_trap(part, ("balcony", "reverse-balcony", "gap"), min_margin=0.05)
    probs = dict(orientation_probabilities(part))
    assert all(c.design.verified for c in cands)
    for c in cands:
        assert c.yield_ == pytest.approx(probs[min(probs, key=lambda o: abs(o - c.orientation))])
    sound = [c for c in cands if c.buildable]
    assert len({c.orientation for c in sound}) >= 2 and cands[0].buildable
    assert cands[0].yield_ == max(c.yield_ for c in sound)
    assert d is cands[0].design
    ref = design_trap(part, d.kind, feed=d.fed_orientation)
    assert ref.parameters == d.parameters
    # by margin: the largest margin among the sound ones comes first
    _, by_margin = choose_trap(part, ("balcony", "reverse-balcony", "gap"),
                               criterion="margin", min_margin=0.05)
    assert by_margin[0].margin == max(c.margin for c in by_margin if c.buildable)


def test_feed_restricts_the_orientation() -> None:
    part = bracket()
    _, cands = choose_trap(part, ("slot", "canyon"), feed=math.radians(90))
    assert cands and all(abs(c.orientation - math.pi / 2) < 1e-6 for c in cands)


def test_no_candidate_and_bad_criterion() -> None:
    sq = Part.from_vertices([[0, 0], [2, 0], [2, 2], [0, 2]])
    with pytest.raises(NoDesignExists):
        choose_trap(sq, ("balcony",))
    with pytest.raises(InvalidInput):
        choose_trap(bracket(), ("balcony",), criterion="speed")


def test_jam_screen_takes_the_next_candidate() -> None:
    """The jam rule in the choice: a screen that reports a jam for the
    first-ranked candidate makes the next one the choice, the jamming one
    ranked last with its jam rate; nothing jams -> the ranking is kept."""
    part = triangle()
    kinds = ("balcony", "reverse-balcony", "gap")
    _, plain = choose_trap(part, kinds)
    key = [(c.kind, round(c.orientation, 9)) for c in plain]
    seen: list[tuple[str, float]] = []

    def screen(d):  # type: ignore[no-untyped-def]
        k = (d.kind, round(d.fed_orientation, 9))
        seen.append(k)
        return {"jams": k == key[0], "max_rate": 0.5 if k == key[0] else 0.0}

    d, cands = choose_trap(part, kinds, screen=screen)
    assert (d.kind, round(d.fed_orientation, 9)) == key[1]
    assert seen == key[:2]  # screened in ranked order, stopped at the first that passes
    assert (cands[-1].kind, round(cands[-1].orientation, 9)) == key[0]
    assert cands[-1].to_dict()["jams"] is True and cands[0].to_dict()["jam_rate"] == 0.0
    d2, _ = choose_trap(part, kinds, screen=lambda d: {"jams": False, "max_rate": 0.0})
    assert (d2.kind, round(d2.fed_orientation, 9)) == key[0]
