"""Mechanics of one action on a part: the push function (spec §2.2), the
squeeze function (§2.3), a push by a fence (§3.1), the pull (§4.1), the
resting placements against a railing (§6.1) and the 3D push (§5.1), after
R.-P. Berretty, *Geometric design of part feeders*, PhD thesis, Utrecht
University, 2000."""
