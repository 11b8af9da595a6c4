"""The fence trade-off plans through the one planner (``find_plan``'s robust
options): the same designs as the trade-off's former dynamic programme, kept
here verbatim as the reference, on the example parts and random parts."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import bracket, pocket, random_convex, random_star

from partfeeder.errors import NoDesignExists
from partfeeder.feeders.fences.model import fence_system
from partfeeder.feeders.fences.tradeoff import DEFAULT_MIN_MARGIN, layered_plan, practical_model
from partfeeder.io.parts import example_part
from partfeeder.planning import Plan, TransferSystem, build_plan, find_plan, most_robust_plan
from partfeeder.planning.robust import interval_edges
from partfeeder.tolerance import DEFAULT_TOLERANCE, Tolerance


def _longest_run(modes: Sequence[str]) -> int:
    best = run = 0
    prev = None
    for m in modes:
        run = run + 1 if m == prev else 1
        best = max(best, run)
        prev = m
    return best


def old_layered_plan(system: TransferSystem, length: int, *, floor: float = 0.0,
                     narrow: bool = False, max_run: int | None = None,
                     tol: Tolerance = DEFAULT_TOLERANCE) -> Plan | None:
    """The trade-off's own dynamic programme before it used ``find_plan``."""
    if length < 1:
        return None
    cache: dict[Any, list[Any]] = {}
    trs = {mode: [t for t in system.transitions if t.source == mode] for mode in system.modes}

    def edges(node: Any) -> list[Any]:
        if node not in cache:
            out = []
            for tr in trs[node[1]]:
                out += [(tr.target, a, mg, (d, tr.target))
                        for a, mg, d in interval_edges(system, tr, node[0], tol)]
            cache[node] = out
        return cache[node]

    def key(lab: Any) -> tuple[Any, ...]:
        return (-lab[0], lab[1]) if narrow else (lab[1], -lab[0])

    layers: list[dict[Any, Any]] = [{}]
    for mode in system.modes:
        starts, lengths = system.initial_cuts(mode)
        for a, b in zip(starts, lengths, strict=True):
            layers[0][((int(a), int(b)), mode)] = ((0, ()), None, (mode, None))
    for _ in range(1, length):
        nxt: dict[Any, Any] = {}
        for node, (lab, _p, _a) in layers[-1].items():
            for target, alpha, mg, child in edges(node):
                if mg < floor:
                    continue
                new = (lab[0] + (target == node[1]), tuple(sorted((*lab[1], mg))))
                if child not in nxt or key(new) > key(nxt[child][0]):
                    nxt[child] = (new, node, (target, alpha))
        if not nxt:
            return None
        layers.append(nxt)
    goals = [n for n in layers[-1] if n[0][1] == 0]
    if not goals:
        return None
    node: Any = max(goals, key=lambda n: key(layers[-1][n][0]))
    actions: list[Any] = []
    path: list[Any] = []
    for layer in reversed(layers):
        _lab, parent, act = layer[node]
        actions.append(act)
        path.append(node[0])
        node = parent
    actions.reverse()
    path.reverse()
    plan = build_plan(system, actions, path, tol)
    if max_run is not None and _longest_run([s.mode for s in plan.steps]) > max_run:
        return None
    return plan


def _same(a: Plan | None, b: Plan | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return ([(s.mode, s.reorientation, s.margin) for s in a.steps]
            == [(s.mode, s.reorientation, s.margin) for s in b.steps]
            and a.final_state == b.final_state)


def _compare(part: Any, mu: float) -> int:
    """Old and new agree on every trade-off query; returns how many plans."""
    sysm = fence_system(part, practical_model(mu))
    k = find_plan(sysm).length
    n_plans = 0
    for n in (k, k + 1, k + 2):
        for narrow, floor, max_run in ((False, 0.0, None), (True, DEFAULT_MIN_MARGIN, None),
                                       (True, DEFAULT_MIN_MARGIN, 2), (False, 0.0, 1)):
            old = old_layered_plan(sysm, n, floor=floor, narrow=narrow, max_run=max_run)
            new = layered_plan(sysm, n, floor=floor, narrow=narrow, max_run=max_run)
            assert _same(old, new), (part.name, mu, n, narrow, floor, max_run)
            n_plans += new is not None
    return n_plans


@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_the_same_designs_on_the_example_parts(mu: float) -> None:
    parts = [example_part(), bracket(), pocket()]
    assert sum(_compare(p, mu) for p in parts) >= 12


@pytest.mark.slow
@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 10_000), convex=st.booleans())
def test_the_same_designs_on_random_parts(seed: int, convex: bool) -> None:
    rng = np.random.default_rng(seed)
    part = (random_convex if convex else random_star)(rng, int(rng.integers(4, 8)))
    try:
        find_plan(fence_system(part, practical_model()))
    except NoDesignExists:  # no fence design for this part: nothing to compare
        return
    _compare(part, 0.0)


def test_the_robust_option_is_the_most_robust_plan() -> None:
    sysm = fence_system(example_part(), practical_model())
    ref = most_robust_plan(sysm)
    got = find_plan(sysm, robust=True)
    assert _same(ref, got)
    assert got.min_margin > math.radians(0.1)
