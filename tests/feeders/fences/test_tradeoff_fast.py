"""The fast trade-off (one layered programme for every length, layouts ranked
by their exact widths and placed on demand) chooses exactly the design of the
former full path, kept here verbatim as the reference: every candidate laid
out, one ``find_plan`` per length and kind, sorted by the whole key."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import bracket, pocket, random_convex, random_star

from partfeeder.errors import InvalidInput, NoDesignExists
from partfeeder.feeders.fences import tradeoff as T
from partfeeder.feeders.fences.design import belt_layout, design_fences
from partfeeder.feeders.fences.layout import part_widths
from partfeeder.feeders.fences.model import FenceModel, fence_system
from partfeeder.geometry import Part
from partfeeder.geometry.random import random_convex_part
from partfeeder.io.parts import example_part
from partfeeder.planning import find_plan
from partfeeder.planning.intervals import build_plan
from partfeeder.planning.layered import RobustLayers
from partfeeder.planning.robust import (
    SAME_MODE,
    _edges_fn,
    _interval_start_nodes,
    _is_goal,
    _start_nodes,
    longest_run,
)
from partfeeder.tolerance import DEFAULT_TOLERANCE


def _reference_robust_plan(system: Any, length: int, tol: Any = DEFAULT_TOLERANCE, *,
                           min_margin: float = 0.0, same_mode: str = "ignore",
                           max_same_mode: int | None = None,
                           max_nodes: int = 200_000) -> Any:
    """The former one-length programme of ``robust_plan``, verbatim: the
    reference RobustLayers (and so robust_plan) is checked against."""
    if same_mode not in SAME_MODE:
        raise ValueError(f"unknown same_mode {same_mode!r}; use one of {', '.join(SAME_MODE)}")
    k = int(length)
    if k < 1:
        raise NoDesignExists("plan length must be at least 1")
    monotone = system.is_monotone
    starts: list[Any] = _interval_start_nodes(system) if monotone else _start_nodes(system)
    edges = _edges_fn(system, tol)
    # label: (same-mode successions, margins sorted ascending); compared by
    # key (leximin: the largest smallest margin, then the largest second
    # smallest, ...)
    Label = tuple[int, tuple[float, ...]]

    def key(lab: Label) -> Any:
        if same_mode == "ignore":
            return lab[1]
        if same_mode == "tie-break":
            return (lab[1], -lab[0])
        return (-lab[0], lab[1])

    layers: list[dict[Any, tuple[Label, Any, tuple[str, float | None]]]] = [
        {n: ((0, ()), None, (n[1], None)) for n in starts}
    ]
    for _ in range(1, k):
        nxt: dict[Any, tuple[Label, Any, tuple[str, float | None]]] = {}
        node: Any
        for node, (lab, _p, _a) in layers[-1].items():
            for tr, alpha, mg, child in edges(node):
                if mg < min_margin:
                    continue
                new = (lab[0] + (tr.target == node[1]), tuple(sorted((*lab[1], mg))))
                if child not in nxt or key(new) > key(nxt[child][0]):
                    nxt[child] = (new, node, (tr.target, alpha))
        if len(nxt) > max_nodes:
            raise NoDesignExists(f"robust plan search exceeded {max_nodes} nodes in one layer")
        layers.append(nxt)
    goals = [n for n in layers[-1] if _is_goal(n, monotone)]
    if not goals:
        raise NoDesignExists(f"no {system.name} plan of {k} actions brings all states together")
    node = max(goals, key=lambda n: key(layers[-1][n][0]))
    actions: list[tuple[str, float | None]] = []
    path: list[Any] = []
    for layer in reversed(layers):
        _v, parent, act = layer[node]
        actions.append(act)
        path.append(node[0])
        node = parent
    actions.reverse()
    path.reverse()
    plan = build_plan(system, actions, path if monotone else None, tol)
    if max_same_mode is not None and longest_run([s.mode for s in plan.steps]) > max_same_mode:
        raise NoDesignExists(f"the best {system.name} plan of {k} actions has more than "
                             f"{max_same_mode} consecutive actions of one mode")
    return plan


@dataclass(frozen=True, eq=False)
class OldCandidate:
    design: Any
    layout: Any
    label: str
    min_margin: float
    diameter: float

    @property
    def n_fences(self) -> int:
        return int(self.design.length)

    @property
    def min_belt_width(self) -> float:
        return math.inf if self.layout is None else float(self.layout.min_belt_width)

    @property
    def belt_length(self) -> float:
        return math.inf if self.layout is None else float(self.layout.belt_length)

    @property
    def width_diameters(self) -> float:
        return self.min_belt_width / self.diameter


def _old_candidate(design: Any, label: str, belt_width: float | None) -> OldCandidate:
    try:
        layout = belt_layout(design, belt_width)
    except InvalidInput:
        layout = None
    mm = design.plan.min_margin if design.length > 1 else math.inf
    return OldCandidate(design, layout, label, float(mm), float(part_widths(design.part)[2]))


def old_candidate_designs(part: Part, model: FenceModel, *, floor: float = T.DEFAULT_MIN_MARGIN,
                          max_extra: int = T.MAX_EXTRA, max_run: int | None = None,
                          belt_width: float | None = None) -> list[OldCandidate]:
    """``tradeoff.candidate_designs`` before the fast path."""
    tol = DEFAULT_TOLERANCE
    system = fence_system(part, model, tol)
    shortest = design_fences(part, model, tol=tol)
    k = shortest.length
    out = [_old_candidate(shortest, "shortest", belt_width)]
    seen = {T._signature(shortest)}
    if max_run is not None:
        try:
            capped = design_fences(part, model, max_same_side=max_run, tol=tol)
        except NoDesignExists:
            capped = None
        if capped is not None and T._signature(capped) not in seen:
            seen.add(T._signature(capped))
            out.append(_old_candidate(capped, f"shortest, at most {max_run} per side",
                                      belt_width))
    if system.m > T.TRADEOFF_MAX_STATES:
        return out
    stop_at: int | None = None
    for n in range(k, k + max_extra + 1):
        if stop_at is not None and n > stop_at:
            break
        for narrow, fl, label in ((False, 0.0, "most robust"), (True, floor, "narrowest")):
            plan = T.layered_plan(system, n, floor=fl, narrow=narrow, max_run=max_run, tol=tol)
            if plan is None:
                continue
            d = T._design(part, model, system, plan, label.replace(" ", "-"))
            sig = T._signature(d)
            if sig in seen:
                continue
            seen.add(sig)
            c = _old_candidate(d, label, belt_width)
            out.append(c)
            if (stop_at is None and c.min_margin >= floor - tol.angle and c.layout is not None
                    and c.width_diameters <= T.COMPACT_WIDTH):
                stop_at = n + 1
    return out


def old_order(cands: list[Any], floor: float, *, alternate: bool = False) -> list[Any]:
    """``tradeoff.order`` before the fast path (the whole key at once)."""
    tol = DEFAULT_TOLERANCE
    fit = [c for c in cands if c.layout is not None]
    ok = [c for c in fit if c.min_margin >= floor - tol.angle] or fit
    wide = [c.width_diameters for c in ok if c.width_diameters > T.COMPACT_WIDTH + tol.length]
    slack = min(T.MAX_WIDTH, min(wide) + T.WIDTH_SLACK) if wide else math.inf

    def key(c: Any) -> tuple[Any, ...]:
        succ = T._successions([f.side for f in c.design.fences])
        w = c.width_diameters
        tier = 0 if w <= T.COMPACT_WIDTH + tol.length else 1 if w <= slack + tol.length else 2
        return (c.min_margin < floor - tol.angle, tier, round(w, 9) if tier == 2 else 0,
                succ if alternate else 0, c.n_fences, round(c.min_belt_width, 9),
                round(c.belt_length, 9), -c.min_margin)

    return sorted(fit, key=key)


def _layout_fields(lay: Any) -> Any:
    if lay is None:
        return None
    return (lay.belt_width, lay.min_belt_width, lay.belt_length, lay.entry_y,
            [(f.side, f.angle, f.position, f.length, f.tip_radius, f.points.tobytes())
             for f in lay.fences])


def _design_fields(d: Any) -> Any:
    return ([(f.side, f.angle) for f in d.fences],
            [(s.mode, s.reorientation, s.margin) for s in d.plan.steps])


def _compare(part: Part, model: FenceModel, *, alternate: bool = False,
             max_run: int | None = None, belt_width: float | None = None) -> int:
    """Fast and old paths agree on every candidate, its layout, the order
    and the chosen design; returns the number of candidates."""
    try:
        old = old_candidate_designs(part, model, max_run=max_run, belt_width=belt_width)
    except NoDesignExists:
        with pytest.raises(NoDesignExists):
            T.candidate_designs(part, model, max_run=max_run, belt_width=belt_width)
        return 0
    new = T.candidate_designs(part, model, max_run=max_run, belt_width=belt_width)
    assert [c.label for c in new] == [c.label for c in old]
    for a, b in zip(old, new, strict=True):
        assert _design_fields(a.design) == _design_fields(b.design)
        assert (b.layout is None) == (a.layout is None)
        assert b.min_belt_width == a.min_belt_width and b.min_margin == a.min_margin
    # the fast order places layouts only for ties of width: the same order
    # (compare before any other layout is placed)
    floor = T.DEFAULT_MIN_MARGIN
    fast = T.order(new, floor, alternate=alternate)
    ref = old_order(old, floor, alternate=alternate)
    assert [new.index(c) for c in fast] == [old.index(c) for c in ref]
    if fast:
        # the chosen design, and its layout placed on demand, are the old ones
        assert _layout_fields(fast[0].layout) == _layout_fields(ref[0].layout)
    for a, b in zip(old, new, strict=True):  # and so is every other layout
        assert _layout_fields(b.layout) == _layout_fields(a.layout)
    if fast:
        rec = T.recommend(part, model, alternate=alternate, max_same_side=max_run,
                          belt_width=belt_width, physics_trials=0, tradeoff_table=False)
        assert _design_fields(rec.chosen.design) == _design_fields(ref[0].design)
        assert _layout_fields(rec.chosen.layout) == _layout_fields(ref[0].layout)
        placed = sum(c.laid_out and c.fits for c in rec.candidates)
        assert 1 <= placed <= len(rec.candidates)
    return len(new)


@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_the_same_choice_on_the_example_parts(mu: float) -> None:
    model = T.practical_model(mu)
    n = 0
    for part in (example_part(), bracket(), pocket()):
        n += _compare(part, model)
        n += _compare(part, model, alternate=True)
    assert n >= 12


def test_the_same_choice_with_side_caps_and_a_belt_width() -> None:
    model = T.practical_model()
    assert _compare(bracket(), model, max_run=2) > 0
    lay = belt_layout(design_fences(bracket(), model))
    # a belt the shortest design fits but some candidates do not
    assert _compare(bracket(), model, belt_width=1.05 * lay.min_belt_width) > 0


def test_the_same_choice_on_random_20_gons() -> None:
    model = T.practical_model()
    n = 0
    for seed in range(20261217, 20261217 + 6):
        n += _compare(random_convex_part(20, seed), model)
    assert n >= 10


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000), convex=st.booleans(), mu=st.sampled_from([0.0, 0.2]))
def test_the_same_choice_on_random_parts(seed: int, convex: bool, mu: float) -> None:
    rng = np.random.default_rng(seed)
    part = (random_convex if convex else random_star)(rng, int(rng.integers(4, 9)))
    _compare(part, T.practical_model(mu))


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000), convex=st.booleans())
def test_robust_layers_are_robust_plan_at_every_length(seed: int, convex: bool) -> None:
    """RobustLayers (one pass, pruned by distances) and find_plan's robust
    plan against the former programme of one length per call."""
    rng = np.random.default_rng(seed)
    part = (random_convex if convex else random_star)(rng, int(rng.integers(4, 9)))
    sysm = fence_system(part, T.practical_model())
    try:
        k = find_plan(sysm).length
    except NoDesignExists:
        return
    for same_mode, floor in (("tie-break", 0.0), ("fewest", T.DEFAULT_MIN_MARGIN),
                             ("ignore", 0.0)):
        for max_length in (None, k + 3):
            layers = RobustLayers(sysm, min_margin=floor, same_mode=same_mode,
                                  max_length=max_length)
            for n in range(k, k + 4):
                for cap in (None, 2):
                    try:
                        ref = _reference_robust_plan(sysm, n, min_margin=floor,
                                                     same_mode=same_mode, max_same_mode=cap)
                    except NoDesignExists:
                        ref = None
                    try:
                        fp = find_plan(sysm, length=n, min_margin=floor, same_mode=same_mode,
                                       max_same_mode=cap)
                    except NoDesignExists:
                        fp = None
                    assert (ref is None) == (fp is None), (n, same_mode, cap)
                    if ref is not None and fp is not None:
                        assert ([(s.mode, s.reorientation, s.margin) for s in fp.steps]
                                == [(s.mode, s.reorientation, s.margin) for s in ref.steps])
                    try:
                        got = layers.plan(n, max_same_mode=cap)
                    except NoDesignExists:
                        got = None
                    assert (ref is None) == (got is None), (n, same_mode, cap)
                    if ref is not None and got is not None:
                        assert ([(s.mode, s.reorientation, s.margin) for s in got.steps]
                                == [(s.mode, s.reorientation, s.margin) for s in ref.steps])
    with pytest.raises(ValueError):
        RobustLayers(sysm, max_length=k).plan(k + 1)


@settings(max_examples=30, deadline=None)
@given(data=st.data())
def test_the_lazy_order_is_the_whole_key_order_on_ties(data: st.DataObject) -> None:
    """Candidates of equal widths (forced ties) and random lengths and
    margins: sorting runs of equal keys by length is sorting by the whole
    key, and only tied candidates are placed."""
    from types import SimpleNamespace

    designs = [c.design for c in T.candidate_designs(bracket(), T.practical_model(), max_extra=2)]
    n = data.draw(st.integers(1, 8))
    new, old = [], []
    placed: list[int] = []
    for i in range(n):
        d = designs[data.draw(st.integers(0, len(designs) - 1))]
        w = data.draw(st.sampled_from([3.0, 3.0, 4.5, 6.0, 9.0]))
        length = data.draw(st.sampled_from([40.0, 40.0, 55.0, 70.0]))
        mm = data.draw(st.sampled_from([0.01, 0.05, 0.1]))
        lay = SimpleNamespace(min_belt_width=w, belt_width=w, belt_length=length)

        def place(i: int = i, lay: Any = lay) -> Any:
            placed.append(i)
            return lay

        # every belt length asked for counts as a placement
        new.append(T.Candidate(d, f"c{i}", mm, None, 1.0, None,
                               SimpleNamespace(min_belt_width=w, belt_width=w, place=place,
                                               placed_belt_length=lambda p=place: p().belt_length)))
        old.append(OldCandidate(d, lay, f"c{i}", mm, 1.0))
    fast = T.order(new, T.DEFAULT_MIN_MARGIN)
    ref = old_order(old, T.DEFAULT_MIN_MARGIN)
    assert [new.index(c) for c in fast] == [old.index(c) for c in ref]
    keys = [(round(c.min_belt_width, 9), c.n_fences) for c in new]
    for i in placed:  # placed only when another candidate shares its width and fences
        assert keys.count(keys[i]) > 1


def test_moved_plate_copies_give_the_layout_of_plates_built_at_every_mount(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The separation checks on moved copies of a plate (``EXACT_BAND``)
    place every fence where building the plate at every checked mount does
    (an infinite band builds it at every mount: the former checks)."""
    import partfeeder.feeders.fences.layout as L

    designs = []
    for part in (bracket(), example_part(), *(random_convex_part(20, s)
                                             for s in range(20261217, 20261217 + 4))):
        try:
            designs += [c.design for c in T.candidate_designs(part, T.practical_model())]
        except NoDesignExists:
            continue
    assert len(designs) >= 10 and max(d.length for d in designs) >= 8
    fast = [_layout_fields(belt_layout(d)) for d in designs]
    monkeypatch.setattr(L, "EXACT_BAND", math.inf)
    assert [_layout_fields(belt_layout(d)) for d in designs] == fast


def test_robust_plan_on_set_nodes_is_the_former_programme() -> None:
    """A system that is not monotonic (set nodes): robust_plan, now the
    layered programme asked for one length, against the former programme."""
    import dataclasses

    from tests.planning.opaque import Opaque

    from partfeeder.feeders.jaw import jaw_system
    from partfeeder.planning.robust import robust_plan

    base = jaw_system(bracket())
    responses = {}
    for mode, r in base.responses.items():
        o = Opaque(r)
        o.monotone = False
        responses[mode] = o
    sysm = dataclasses.replace(base, responses=responses)
    assert not sysm.is_monotone
    for n in (3, 4):
        for same_mode in SAME_MODE:
            got = robust_plan(sysm, n, same_mode=same_mode)
            ref = _reference_robust_plan(sysm, n, same_mode=same_mode)
            assert ([(s.mode, s.reorientation, s.margin) for s in got.steps]
                    == [(s.mode, s.reorientation, s.margin) for s in ref.steps])
    with pytest.raises(NoDesignExists, match="exceeded 1 nodes"):
        robust_plan(sysm, 3, max_nodes=1)


def old_pareto(cands: list[Any]) -> list[Any]:
    """``tradeoff.pareto`` before the belt-length floor, verbatim."""
    ok = [c for c in cands if c.fits]

    def dominated(a: Any) -> bool:
        for b in ok:
            if b is a:
                continue
            le = (b.n_fences <= a.n_fences and b.min_margin >= a.min_margin
                  and b.min_belt_width <= a.min_belt_width and b.belt_length <= a.belt_length)
            lt = (b.n_fences < a.n_fences or b.min_margin > a.min_margin
                  or b.min_belt_width < a.min_belt_width or b.belt_length < a.belt_length)
            if le and lt:
                return True
        return False

    return sorted((c for c in ok if not dominated(c)),
                  key=lambda c: (c.n_fences, c.min_belt_width, -c.min_margin))


def _pareto_both_ways(part: Part, model: FenceModel) -> tuple[int, int]:
    """The front found with the belt-length floors (placing only what it
    needs) is the former front over every layout; every floor is at most its
    placed belt length.  Returns (candidates, layouts the fast front placed)."""
    try:
        cands = T.candidate_designs(part, model)
    except NoDesignExists:
        return 0, 0
    fast = T.pareto(cands)
    placed = sum(c.laid_out for c in cands)
    again = T.candidate_designs(part, model)  # unplaced copies for the reference
    ref = old_pareto(again)
    assert [cands.index(c) for c in fast] == [again.index(c) for c in ref]
    for c, d in zip(cands, again, strict=True):
        assert c.belt_length_floor <= d.belt_length, (c.label, c.n_fences)
        assert c.belt_length == d.belt_length  # placing on demand: the same layout
    return len(cands), placed


def test_the_lazy_pareto_front_is_the_front_of_every_layout() -> None:
    n = placed = 0
    for seed in range(20261217, 20261217 + 8):
        a, b = _pareto_both_ways(random_convex_part(20, seed), T.practical_model())
        n, placed = n + a, placed + b
    for part in (example_part(), bracket(), pocket()):
        for mu in (0.0, 0.3):
            a, b = _pareto_both_ways(part, T.practical_model(mu))
            n, placed = n + a, placed + b
    assert n >= 30
    assert placed < n  # the floors rule some designs out unplaced


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), convex=st.booleans(), mu=st.sampled_from([0.0, 0.2]))
def test_the_lazy_pareto_front_on_random_parts(seed: int, convex: bool, mu: float) -> None:
    rng = np.random.default_rng(seed)
    part = (random_convex if convex else random_star)(rng, int(rng.integers(5, 12)))
    _pareto_both_ways(part, T.practical_model(mu))


def _lengths_are_the_placed_ones(part: Part, model: FenceModel,
                                 belt_width: float | None = None) -> tuple[int, int]:
    """Every belt length the table takes without building the layout
    (``placed_belt_length``) is the placed layout's, to the bit, and at
    least the floor.  Returns (candidates, those that built no plate)."""
    from partfeeder.feeders.fences import layout as LA

    try:
        cands = T.candidate_designs(part, model, belt_width=belt_width)
    except NoDesignExists:
        return 0, 0
    n = bare = 0
    real = LA._outline
    for c in cands:
        if not c.fits:
            continue
        built: list[int] = []

        def counting(*args: Any, built: list[int] = built) -> Any:
            built.append(1)
            return real(*args)

        LA._outline = counting  # type: ignore[assignment]
        try:
            u = c.widths.placed_belt_length()
        finally:
            LA._outline = real  # type: ignore[assignment]
        assert u == c.widths.place().belt_length, (c.label, c.n_fences)
        assert c.belt_length_floor <= u
        bare += not built
        n += 1
    return n, bare


def test_table_belt_lengths_are_the_placed_ones() -> None:
    from partfeeder.feeders.fences.model import MEASURED_EXIT_ANGLES

    n = bare = 0
    models = [T.practical_model(), T.practical_model(0.3),
              T.practical_model(exit_angle=MEASURED_EXIT_ANGLES, tip_exit_angle=0.0)]
    for seed in range(20261217, 20261217 + 6):
        for model in models:
            a, b = _lengths_are_the_placed_ones(random_convex_part(20, seed), model)
            n, bare = n + a, bare + b
    for part in (example_part(), bracket(), pocket()):
        a, b = _lengths_are_the_placed_ones(part, models[0])
        n, bare = n + a, bare + b
        # on a wider belt than the narrowest design needs (spare width shared out)
        wide = 1.3 * belt_layout(design_fences(part, models[0])).min_belt_width
        a, b = _lengths_are_the_placed_ones(part, models[0], belt_width=wide)
        n, bare = n + a, bare + b
    assert n >= 40 and 0 < bare < n  # some without a plate built, some with


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), convex=st.booleans(), mu=st.sampled_from([0.0, 0.2]))
def test_table_belt_lengths_on_random_parts(seed: int, convex: bool, mu: float) -> None:
    rng = np.random.default_rng(seed)
    part = (random_convex if convex else random_star)(rng, int(rng.integers(5, 12)))
    _lengths_are_the_placed_ones(part, T.practical_model(mu))


def _former_fences_from_plan(plan: Any, model: Any) -> tuple[Any, ...]:
    """The former ``fences_from_plan``, verbatim (``fence_angle`` per angle)."""
    from partfeeder.feeders.fences.design import Fence
    from partfeeder.feeders.fences.model import fence_angle

    pos = np.asarray(plan.system.positions, dtype=np.float64).tolist()
    out = []
    prev = None
    for step in plan.steps:
        possible = tuple(pos[i] for i in step.possible)
        if prev is None:
            out.append(Fence(step.mode, model.first_angle(step.mode), None, None, None, possible))
        else:
            angle = fence_angle(prev, step.reorientation, model.exit_angle)
            iv = (fence_angle(prev, step.interval[0], model.exit_angle),
                  fence_angle(prev, step.interval[1], model.exit_angle))
            out.append(Fence(step.mode, angle, step.reorientation, step.margin, iv, possible))
        prev = step.mode
    return tuple(out)


def test_fences_from_plan_is_the_former_one() -> None:
    """The fences of every candidate plan (frictionless, mu = 0.3, measured
    and asymmetric exit angles) are those of the former ``fence_angle`` per
    angle, to the bit."""
    from partfeeder.feeders.fences.design import fences_from_plan
    from partfeeder.feeders.fences.model import MEASURED_EXIT_ANGLES

    n = 0
    for seed in range(24):
        part = random_convex_part(20, 20261217 + seed)
        for mu, ex in ((0.0, 0.0), (0.3, 0.0), (0.0, MEASURED_EXIT_ANGLES), (0.0, (0.01, 0.0))):
            model = T.practical_model(mu, exit_angle=ex)
            try:
                cands = T.candidate_designs(part, model)
            except NoDesignExists:
                continue
            for c in cands:
                a = fences_from_plan(c.design.plan, model)
                b = _former_fences_from_plan(c.design.plan, model)
                assert repr(a) == repr(b) and a == b
                assert [np.float64(f.angle).tobytes() for f in a] == \
                    [np.float64(f.angle).tobytes() for f in b]
                n += 1
    assert n > 50
