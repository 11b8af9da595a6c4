"""The interval graph in arrays and the layered programme's array layers are
the per-node scalar code and the edge-by-edge loop, value for value: every
edge of every interval node (the same floats, bit for bit, in the same order)
and every layer of :class:`~partfeeder.planning.layered.RobustLayers` (the same
nodes in the same order, labels, parents and reorientations), on random parts
with and without friction, jaws (whose transition spans the whole circle)
and near-symmetric parts; and the plans keep the brute force's margins."""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.parts import random_convex, random_star

from partfeeder.errors import NoDesignExists
from partfeeder.feeders.fences import tradeoff as T
from partfeeder.feeders.fences.model import FenceModel, fence_system
from partfeeder.feeders.jaw import jaw_system
from partfeeder.geometry.random import near_regular_part, random_convex_part
from partfeeder.planning import find_plan, layered
from partfeeder.planning.interval_arrays import interval_graph
from partfeeder.planning.layered import RobustLayers
from partfeeder.planning.robust import brute_force_max_min_margin, layer_edges_fn
from partfeeder.tolerance import DEFAULT_TOLERANCE


def _bits(x: Any) -> Any:
    """Floats by their bits (``-0.0`` differs from ``0.0``), recursively."""
    if isinstance(x, float):
        return x.hex()
    if isinstance(x, tuple | list):
        return tuple(_bits(v) for v in x)
    return x


def _systems(seed: int) -> list[Any]:
    rng = np.random.default_rng(seed)
    parts = [random_convex_part(10 + seed % 11, 500 + seed), near_regular_part(5 + seed % 6, seed),
             random_star(rng, int(rng.integers(5, 9)))]
    models = [T.practical_model(), T.practical_model(0.3), FenceModel(friction=0.1)]
    out = []
    for part in parts:
        for model in models:
            try:
                out.append(fence_system(part, model))
            except Exception:  # noqa: BLE001 - no stable edge with this friction
                continue
        out.append(jaw_system(part))
    return out


@pytest.mark.parametrize("seed", range(4))
def test_every_nodes_edges_are_the_scalar_ones(seed: int) -> None:
    compared = 0
    for system in _systems(seed):
        graph = interval_graph(system, DEFAULT_TOLERANCE, {})
        if system.m > 40:
            continue
        assert graph is not None
        edges = layer_edges_fn(system, DEFAULT_TOLERANCE)
        for u in range(graph.n_nodes):
            node = graph.node(u)
            assert graph.node_id(node) == u
            want = edges(node)
            got = [(graph.node(c), mg, same, *graph.action(e)) for c, mg, same, e in
                   graph.edges(u)]
            assert _bits(got) == _bits(want), (system.name, node)
            compared += len(want)
    assert compared > 1000


def test_modular_transitions_keep_the_per_node_path() -> None:
    model = FenceModel(angles=(-math.radians(40), math.radians(25), math.radians(60)))
    assert interval_graph(fence_system(random_convex_part(12, 7), model), DEFAULT_TOLERANCE,
                          {}) is None


def _layers(rl: RobustLayers, n: int) -> list[Any]:
    """Every entry of the first ``n`` layers, in order, nodes and actions
    spelt out."""
    try:
        rl.plan(n)
    except NoDesignExists:
        pass
    out = []
    for layer in rl._layers[:n]:
        rows = []
        for u, (kv, s, nm, parent, act) in layer.items():
            assert layer[u] == (kv, s, nm, parent, act)
            rows.append((rl._node(u), kv, s, nm,
                         None if parent is None else rl._node(parent), rl._action(u, act)))
        out.append(_bits(rows))
    return out


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10_000), kind=st.sampled_from(["convex", "star", "20-gon"]),
       mu=st.sampled_from([0.0, 0.2]))
def test_array_layers_are_the_loops_layers(seed: int, kind: str, mu: float) -> None:
    """The same layers with the arrays on (every layer screened in arrays,
    ties left to arrays or compared one by one) and off (per-node edges, the
    loop), for the three label orders, with and without a margin floor and
    distance pruning."""
    rng = np.random.default_rng(seed)
    part = (random_convex_part(20, seed) if kind == "20-gon" else
            (random_convex if kind == "convex" else random_star)(rng, int(rng.integers(5, 10))))
    try:
        sysm = fence_system(part, T.practical_model(mu))
        k = find_plan(sysm).length
    except NoDesignExists:
        return
    if sysm.m <= 12:  # bigger ones below
        _compare_layers(sysm, k + 2)


@pytest.mark.parametrize("seed", [3, 11, 25])
def test_array_layers_of_big_systems(seed: int) -> None:
    """As above on random 20-gons of 11 to 15 states (layers of thousands
    of candidates, many tied on their first margins)."""
    sysm = fence_system(random_convex_part(20, seed), T.practical_model())
    assert sysm.m >= 11
    assert _compare_layers(sysm, find_plan(sysm).length + 2) > 1000


def _compare_layers(sysm: Any, n: int) -> int:
    """The entries compared."""
    compared = 0
    for same_mode, floor in (("tie-break", 0.0), ("fewest", T.DEFAULT_MIN_MARGIN),
                             ("ignore", 0.0), ("fewest", 0.0)):
        for max_length in (None, n):
            def run(states: int, edges: int, ties: int, mode: str = same_mode,
                    fl: float = floor, ml: int | None = max_length) -> list[Any]:
                with _thresholds(states, edges, ties):
                    return _layers(RobustLayers(sysm, min_margin=fl, same_mode=mode,
                                                max_length=ml), n)

            loop = run(10**9, 10**9, 0)
            compared += sum(map(len, loop))
            assert run(1, 0, 0) == loop
            assert run(1, 0, 10**9) == loop
            assert run(1, 10**9, 0) == loop  # the graph's edges, the loop
            assert run(1, 40, 8) == loop  # mixed
    return compared


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 100_000), convex=st.booleans(), jaw=st.booleans())
def test_array_plans_keep_the_brute_force_margins(seed: int, convex: bool, jaw: bool) -> None:
    """Plans of the arrays alone (every node's edges and every layer) against
    the enumeration of every sequence of candidate actions, on small parts
    (the brute force is exponential)."""
    rng = np.random.default_rng(seed)
    part = (random_convex if convex else random_star)(rng, int(rng.integers(3, 8)))
    try:
        sysm = jaw_system(part) if jaw else fence_system(part, T.practical_model())
        k = find_plan(sysm).length
    except NoDesignExists:
        return
    if k > 4 or sysm.m > 8:
        return
    with _thresholds(1, 0, 0):
        rl = RobustLayers(sysm)
        assert rl._graph is not None
        for n in (k, k + 1):
            want = brute_force_max_min_margin(sysm, n)
            try:
                got = rl.plan(n)
            except NoDesignExists:
                assert want == ()
                continue
            assert tuple(sorted(s.margin for s in got.steps[1:])) == pytest.approx(
                want, abs=1e-12)


@contextmanager
def _thresholds(states: int, edges: int, ties: int) -> Iterator[None]:
    """The arrays' thresholds of :mod:`partfeeder.planning.layered`, for a while."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(layered, "ARRAY_MIN_STATES", states)
        mp.setattr(layered, "ARRAY_MIN_EDGES", edges)
        mp.setattr(layered, "ARRAY_TIES", ties)
        yield
