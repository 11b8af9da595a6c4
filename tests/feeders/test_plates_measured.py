"""The measured plate design's rules that need no MuJoCo run: the choice of
a hand-over by its measured plate exits, the plate-length limit of the fence
choice, and the caches of measured landings and plate runs (docs/plates.md,
"Physics before printing")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from partfeeder.errors import NoDesignExists
from partfeeder.feeders import plates as fp
from partfeeder.geometry.polyhedron import box, prism
from partfeeder.mechanics.push3d import JawModel
from partfeeder.physics.plates import _rot
from partfeeder.tolerance import DEFAULT_TOLERANCE


def _candidate(screened_poses: int, slope_deg: float, name: str) -> tuple:
    key = (screened_poses, False, False, round(math.radians(slope_deg), 9), 1, -0.1)
    return (key, math.radians(slope_deg), 0.0, {"name": name}, ())


def test_a_hand_over_is_judged_by_its_measured_exits_not_its_screening() -> None:
    classes = np.arange(6)
    cur = (0, 1, 2, 3, 4, 5)
    # A: screened 2 poses, MuJoCo leaves 4; B: screened 3, MuJoCo 2; C never run
    # per pose of ``cur``, one run (n_pert=1): deterministic
    measured = {"A": [0, 1, 2, 3, 0, 1], "B": [1, 2, 1, 2, 1, 2], "C": [0] * 6}
    ran: list[str] = []

    def run(x: tuple) -> list[int] | None:
        ran.append(x[3]["name"])
        return measured[x[3]["name"]]

    cands = [_candidate(2, 20, "A"), _candidate(3, 25, "B"), _candidate(3, 30, "C")]
    best = fp.choose_measured(cands, run, classes, cur, n_pert=1)
    assert ran == ["A", "B"]
    assert best[1]["name"] == "B" and best[2] == (1, 2) and best[0][0] == 2
    # without B the fewest measured poses win, even where screening said more
    ran.clear()
    best = fp.choose_measured([cands[0], cands[2]], run, classes, cur, n_pert=1)
    assert best[1]["name"] == "C" and best[0][0] == 1


def test_a_deterministic_transfer_is_preferred_to_a_set_valued_one() -> None:
    classes = np.arange(4)
    cur = (0, 1, 2, 3)
    # two perturbed runs per pose; A: pose 1's runs disagree (2 poses in all),
    # B: every pose's runs agree (3 poses in all)
    measured = {"A": [0, 0, 0, 1, 1, 1, 0, 0], "B": [0, 0, 2, 2, 3, 3, 0, 0]}
    cands = [_candidate(2, 20, "A"), _candidate(2, 25, "B")]
    best = fp.choose_measured(cands, lambda x: measured[x[3]["name"]], classes, cur, n_pert=2)
    # neither is taken at once (A is set-valued, B leaves more than screened):
    # the fewest poses win, set-valued or not
    assert best[1]["name"] == "A" and best[0][:3] == (2, 0, True)
    measured["B"] = [0, 0, 2, 2, 0, 0, 0, 0]
    best = fp.choose_measured(cands, lambda x: measured[x[3]["name"]], classes, cur, n_pert=2)
    assert best[1]["name"] == "B" and best[0][:3] == (2, 0, False)
    # a deterministic candidate leaving as few poses as screened stops the search
    ran: list[str] = []

    def run(x: tuple) -> list[int]:
        ran.append(x[3]["name"])
        return measured[x[3]["name"]]

    fp.choose_measured(cands[::-1] + cands, run, classes, cur, n_pert=2)
    assert ran == ["B"]


def test_a_set_valued_transfer_counts_by_the_union_of_its_outcomes() -> None:
    # classes pair states: (0, 1) one pose, (2, 3) another, ...
    classes = np.array([0, 0, 1, 1, 2, 2])
    cur = (0, 2, 4)
    runs = iter([[0, 2, 1], None, [2, 4, 0]])
    cands = [_candidate(1, 20, "A"), _candidate(1, 25, "B"), _candidate(1, 30, "C")]
    best = fp.choose_measured(cands, lambda x: next(runs), classes, cur, n_pert=1)
    # A leaves states 0, 1, 2 (two poses); B stuck (None); C changes nothing
    assert best[1]["name"] == "A" and best[0][0] == 2 and best[2] == (0, 1, 2)
    # every run stuck: no candidate
    assert fp.choose_measured(cands, lambda x: None, classes, cur, n_pert=1) is None
    # nothing reduces: the best is returned, marked as not reducing
    best = fp.choose_measured(cands[2:], lambda x: [0, 2, 4], classes, cur, n_pert=1)
    assert best[0][0] == 3 and best[0][3]


def test_a_population_candidate_is_ranked_by_the_drops_outside_its_main_pose() -> None:
    """A population design runs one drop per run: of two candidates leaving
    two poses, the one whose drops end mostly in one pose is taken; a drop
    whose pose is not within the success tolerance of its nearest state
    counts as outside."""
    classes = np.array([0, 0, 1, 2])  # states 0 and 1 are one pose
    cur = (0, 1, 2, 3)
    measured = {"A": [2] * 15 + [3] * 15, "B": [0] * 14 + [1] * 15 + [3],
                "C": [2] * 20 + [3] * 10}

    def mino(x: tuple, exits: list[int]) -> int:
        return fp._minority(exits, classes)

    cands = [_candidate(1, 20, n) for n in "ABC"]
    best = fp.choose_measured(cands, lambda x: measured[x[3]["name"]], classes, cur, n_pert=1,
                              minority=mino)
    assert best[1]["name"] == "B" and best[0][:2] == (2, 1) and best[2] == (0, 1, 3)
    # without ``minority`` the three are equal: the first is kept
    best = fp.choose_measured(cands, lambda x: measured[x[3]["name"]], classes, cur, n_pert=1)
    assert best[1]["name"] == "A"
    # the states of the most frequent pose come first; the minority counts drops
    assert fp._by_count(measured["B"], classes) == (1, 0, 3)
    assert fp._by_count([3, 2, 2], classes) == (2, 3)
    assert fp._minority(measured["B"], classes) == 1
    assert fp._minority(measured["A"], classes) == 15
    assert fp._minority([], classes) == 0
    # 20 drops nearest state 2, 10 nearest state 3; the main physical pose
    # holds 5 of the first and all 10 of the others
    runs = fp.PopulationRuns(measured["C"], [1.0] * 15 + [0.0] * 15, [None] * 30,
                             main=list(range(15, 30)))
    assert runs.in_pose() == [2] * 5 + [3] * 10
    assert fp._minority(runs.exits, classes, runs.in_pose()) == 20
    assert fp._by_count(runs.exits, classes, runs.in_pose()) == (3, 2)


def test_a_stalled_hand_over_looks_one_plate_ahead() -> None:
    classes = np.arange(8)
    # every candidate leaves two poses; only B's exits (4, 5) are reduced by
    # some next plate's screening; C is set-valued and never looked at; A's
    # exits are screened once although A is run twice
    cands = [_candidate(2, 20, n) for n in "AACBD"]
    measured = {"A": [2, 2, 3, 3], "B": [4, 4, 5, 5], "C": [6, 6, 6, 7], "D": [6, 6, 7, 7]}
    ran = [(x, measured[x[3]["name"]]) for x in cands]
    looked: list[tuple] = []

    def screen_all(plate: dict, states: tuple) -> list:
        looked.append((plate["name"], states))
        n = 1 if states == (4, 5) else 2
        return [((n, False, False, 0.3, 1, -0.1), 0.3, 0.0, {"name": "next"}, ())]

    best = fp._lookahead(ran, classes, 2, screen_all, n_pert=2)
    assert looked == [("A", (2, 3)), ("B", (4, 5))]
    assert best[1]["name"] == "B" and best[2] == (4, 5) and best[0][0] == 2
    # no exits that a next plate reduces, or over the limit: no lookahead
    looked.clear()
    assert fp._lookahead(ran, classes, 2, screen_all, n_pert=2, limit=1) is None
    assert looked == [("A", (2, 3))]
    assert fp._lookahead(ran[:3], classes, 2, screen_all, n_pert=2) is None
    # exits the design has been in before are not gone back to (a cycle)
    assert fp._lookahead(ran, classes, 2, screen_all, n_pert=2,
                         visited=frozenset({(4, 5)})) is None


def _l_prism():
    return prism([(0, 0), (50, 0), (50, 12), (12, 12), (12, 30), (0, 30)], 15.0,
                 name="L-prism-50x30x15")


@pytest.mark.parametrize("part", [box(40.0, 20.0, 10.0), _l_prism()], ids=["box", "L-prism"])
def test_the_length_limit_is_a_hard_limit_of_the_fence_choice(part) -> None:
    from partfeeder.planning.polyhedral import pose_classes

    tol = DEFAULT_TOLERANCE
    limits = fp.PlateLimits(friction=0.1, max_fence=fp.MAX_FENCE_MEASURED)
    model = JawModel(part, tol)
    classes = pose_classes(model)
    fplans, cands = fp.facet_fence_plans(model, limits.fence_model(), tol)

    def plate(cap: float) -> tuple[float, int]:
        b = fp._PlateBuilder(model, limits, tol)
        b.plates[0]["slope"] = math.radians(fp.FIRST_SLOPE)
        b.plates[0]["travel"] = 0.0
        fp._greedy_fences(model, b, classes, cands, fplans, 4, cap)
        fences = b.plates[0]["fences"]
        return fp.plate_length(model, fences), len(fences)

    free, n_free = plate(math.inf)
    assert n_free >= 2
    capped, n_capped = plate(free - 0.1)
    assert capped <= free - 0.1 and n_capped < n_free
    default, _ = plate(fp.MAX_PLATE_LENGTH)
    assert default <= fp.MAX_PLATE_LENGTH


def test_plate_length_is_the_laid_out_length() -> None:
    part = box(40.0, 20.0, 10.0)
    d = fp.design_plates(part, fp.PlateLimits())
    data = fp.plate_design_json(d, False, 0)
    D = data["part_diameter"]
    for p, lay in zip(d.plates, data["plates"], strict=True):
        assert fp.plate_length(d.model, p.fences, p.travel) == pytest.approx(lay["length"] / D)


def test_cut_off_landings_are_measured_again_and_plate_runs_are_cached(monkeypatch) -> None:
    import partfeeder.physics.plates as pp

    model = JawModel(box(40.0, 20.0, 10.0))
    ho = fp.HandoverModel(model, 0.1)
    calls: list[int] = []

    def fake(part, poses, prev, nxt, geo, **kw):
        calls.append(len(poses))
        return [[pp.Landing(np.eye(3), 3.0)] for _ in poses]

    monkeypatch.setattr(pp, "measure_handovers", fake)
    s0, s1 = 0, 1
    sl = math.radians(25.0)
    k0 = f"{ho._k(s0, sl, 'left', sl, 0.0)}|0"
    k1 = f"{ho._k(s1, sl, 'left', sl, 0.0)}|0"
    ho.landings[k0], ho.travel[k0] = None, math.nan  # cut off by a fixed time limit
    ho.landings[k1], ho.travel[k1] = None, -1.0  # ran for the scaled time limit
    out = ho.measure([s0, s1], sl, "left", sl, 0.0, 1)
    assert calls == [1]
    assert out[s0][0] is not None and out[s1][0] is None
    assert ho.max_travel([s0, s1], sl, "left", sl, 0.0) == 3.0

    # a plate run is looked up, not re-run, once measured
    tol = DEFAULT_TOLERANCE
    limits = fp.PlateLimits(friction=0.1)
    b = fp._PlateBuilder(model, limits, tol)
    b.new_plate(sl, 0.5, "right", math.radians(40.0), (s0,), 0.1)
    key = fp._segment_key(b, [s0], 0.1, 0.3)
    ho.segments[key] = {"exits": [3, 5, 3]}

    def no_run(*a, **k):
        raise AssertionError("re-ran a cached plate run")

    monkeypatch.setattr(fp, "_run_segment", no_run)
    assert fp._measure_segment(model, b, limits, [s0], 0.1, 0.3, ho) == [3, 5, 3]
    # another fence is another plate
    b.plates[-1]["fences"][0] = b.plates[-1]["fences"][0].__class__(
        "right", math.radians(41.0), None, (s0,), math.inf)
    assert fp._segment_key(b, [s0], 0.1, 0.3) != key


def test_the_hand_over_time_limit_grows_on_slow_plates() -> None:
    from partfeeder.physics.plates import HandoverGeometry, damping_constant, handover_time

    D = 0.045
    geo = HandoverGeometry(D, 0.6 * D, fp.TIP_RADIUS * D, fp.APRON * D)
    c = damping_constant(1.0, 0.3)

    def v(s: float) -> float:
        return 9.81 * (math.sin(s) - 0.1 * math.cos(s)) / c

    slow, fast = math.radians(20.0), math.radians(40.0)
    # the slide over a 20° plate's tip alone takes longer than the former 3 s
    path = 1.5 * D + geo.tip_radius * (0.5 * math.pi - slow)
    assert path / v(slow) > 1.5
    assert handover_time(geo, slow, v(slow)) > 3.0 + path / v(slow)
    assert handover_time(geo, slow, v(slow)) > handover_time(geo, fast, v(fast))


class _Design:
    """A stand-in for a measured design: its plates and predicted state."""

    def __init__(self, plates: tuple[str, ...], final_state: int) -> None:
        self.plates = plates
        self.final_state = final_state


def _phys(successes: int, drops: int = 50) -> dict:
    return {"successes": successes, "drops": drops,
            "recommended": successes / drops >= 0.9}


def test_the_loop_continues_from_the_drops_final_poses_while_the_rate_improves() -> None:
    classes = np.array([0, 1, 2, 3, 3])  # states 3 and 4: one pose up to symmetry
    # the design's drops (state 0 predicted) end in states 0 and 2; continued
    # from {0, 2} one plate merges them (41 -> 44), continued from what that
    # one's drops end in, the next is worse (44 -> 40): the 44 design is kept
    results = {("p1",): (_phys(41), (0, 2)), ("p1", "p2"): (_phys(44), (1, 3, 4)),
               ("p1", "p2", "p3"): (_phys(40), (1, 3))}
    checked: list[tuple[str, ...]] = []
    extended: list[tuple[tuple[str, ...], tuple[int, ...]]] = []

    def check(d: _Design) -> tuple[dict, dict, tuple[int, ...]]:
        checked.append(d.plates)
        ph, st = results[d.plates]
        return {"plates": list(d.plates), "physics": ph}, ph, st

    def extend(d: _Design, states: tuple[int, ...]) -> _Design:
        extended.append((d.plates, states))
        n = len(d.plates) + 1
        return _Design((*d.plates, f"p{n}"), {2: 1, 3: 3}[n])

    best, data, notes = fp.close_loop(_Design(("p1",), 0), check, extend, classes)
    assert best.plates == ("p1", "p2") and data["physics"]["successes"] == 44
    assert extended == [(("p1",), (0, 2)), (("p1", "p2"), (1, 3, 4))]
    assert checked == [("p1",), ("p1", "p2"), ("p1", "p2", "p3")]
    assert len(notes) == 2 and "41 -> 44/50" in notes[0] and "44 -> 40/50" in notes[1]


def test_the_loop_never_runs_for_a_recommended_design_or_without_a_way_on() -> None:
    classes = np.arange(8)

    def never(d: _Design, states: tuple[int, ...]) -> _Design:
        raise AssertionError("extended")

    def check_with(ph: dict, st: tuple[int, ...]):  # type: ignore[no-untyped-def]
        return lambda d: ({"physics": ph}, ph, st)

    # recommended at the first check (box, wedge): kept as it is
    d0 = _Design(("p1", "p2"), 0)
    best, data, notes = fp.close_loop(d0, check_with(_phys(47), (0, 1)), never, classes)
    assert best is d0 and notes == []
    # too many final poses, no plate left, or only failures that never reached the end
    for st, plates in [((0, 1, 2, 3, 4, 5, 6), ("p1",)), ((0, 1), ("p",) * fp.MAX_PLATES),
                       ((0,), ("p1",)), ((), ("p1",))]:
        d = _Design(plates, 0)
        best, _, notes = fp.close_loop(d, check_with(_phys(30), st), never, classes)
        assert best is d and notes == []

    # the search finds no way on: the design is kept, the reason noted
    def stuck(d: _Design, states: tuple[int, ...]) -> _Design:
        raise NoDesignExists("no measured hand-over reduces them")

    best, _, notes = fp.close_loop(d0, check_with(_phys(30), (0, 1)), stuck, classes)
    assert best is d0 and len(notes) == 1 and "reduces them" in notes[0]
    # one wrong final pose needs no plate: the loop may re-predict it
    relabelled = _Design(("p1",), 5)
    results = {0: (_phys(10), (5,)), 5: (_phys(48), (5,))}
    best, data, _ = fp.close_loop(
        _Design(("p1",), 0), lambda d: ({"physics": results[d.final_state][0]},
                                        *results[d.final_state]),
        lambda d, st: relabelled, classes)
    assert best is relabelled and data["physics"]["successes"] == 48


def test_population_runs_are_labelled_by_the_nearest_pose() -> None:
    """A drop at a plate's edge is labelled by the state whose pose is
    nearest its own (up to the part's symmetry), with that pose error; a
    roll the last fence did not finish stays visibly off its state."""
    from partfeeder.physics.plates import MAX_POSE_ERROR

    model = JawModel(box(40.0, 20.0, 10.0), DEFAULT_TOLERANCE)
    classes = fp.pose_classes(model)
    F = fp.plate_frame(math.radians(30.0), math.radians(45.0))
    side = "right"
    T = F @ fp.rot_z(fp._beta_exit(side))
    for t in range(len(model.states)):
        R = T @ model.rotation(t)
        runs = fp._population_runs(model, [R], [object()], F, side)
        assert runs is not None
        assert classes[runs.exits[0]] == classes[t] and runs.errors[0] < 1e-6
        assert runs.in_pose() == runs.exits
        # turned 30° about the plate normal: labelled, but far from its state
        off = fp._population_runs(model, [_rot(F[:, 2], math.radians(30.0)) @ R],
                                  [object()], F, side)
        assert off is not None and off.errors[0] > MAX_POSE_ERROR
    # a run that did not get to the edge is lost: one in 30 may be
    R0 = T @ model.rotation(0)
    assert fp._population_runs(model, [None], [object()], F, side) is None
    got = fp._population_runs(model, [None] + [R0] * 29, [object()] * 30, F, side)
    assert got is not None and got.lost == 1 and len(got.exits) == 29
    assert fp._population_runs(model, [None] + [R0] * 29, [object()] * 30, F, side,
                               lost=1, size=31) is None  # two of 31
    assert fp._population_runs(model, [None, None] + [R0] * 58, [object()] * 60, F,
                               side).lost == 2
    # the main pose is the physical one most drops share, state or not: two
    # drops 1° apart and 30° off state 0, one drop in state 0
    tilt = [_rot(F[:, 2], math.radians(a)) @ R0 for a in (30.0, 31.0, 0.0)]
    runs = fp._population_runs(model, tilt, [object()] * 3, F, side)
    assert runs is not None and runs.main == [0, 1]
    hull = np.asarray(model.part.hull_vertices) - model.part.center_of_mass
    from partfeeder.physics.plates import pose_error

    assert pose_error(runs.pose, runs.rotations[0], hull) < math.radians(1.5)
    import dataclasses

    from partfeeder.physics.plates import Checkpoint

    ck = Checkpoint(np.eye(3), np.ones(3), np.zeros(3), np.zeros(3))
    back = fp.PopulationRuns.from_json(dataclasses.replace(runs, checkpoints=[ck] * 3).to_json())
    assert back.main == [0, 1] and np.allclose(back.pose, runs.pose)
    assert back.checkpoints[2].to_list() == ck.to_list()
