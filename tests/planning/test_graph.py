"""Graph planners (spec 3.2, 3.7.2, 3.8) on fences and on the jaw: agreement
with the interval BFS and the exhaustive search, the explicit reduced graph,
Dijkstra with costs and run limits, modular transitions in every planner."""

import dataclasses
import math

import networkx as nx
import numpy as np
import pytest
from tests.parts import bracket, random_convex, random_star, rectangle, square

from partfeeder.errors import InvalidInput, NoDesignExists
from partfeeder.feeders.fences import FenceModel, fence_system
from partfeeder.feeders.jaw import jaw_system
from partfeeder.planning import Transition, exhaustive_plan, shortest_plan
from partfeeder.planning.graph import SINK, SOURCE, cheapest_plan, graph_plan, reduced_graph
from partfeeder.planning.output_sensitive import output_sensitive_plan

PLANNERS = [shortest_plan, graph_plan, output_sensitive_plan, cheapest_plan, exhaustive_plan]


def _all_lengths(system):  # type: ignore[no-untyped-def]
    out = []
    for f in PLANNERS:
        try:
            p = f(system)
        except NoDesignExists:
            out.append(None)
            continue
        assert np.all(p.run() == p.final_state)  # the plan works in the discrete model
        out.append(p.length)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("device", ["jaw", "fences", "fences-mu"])
def test_every_planner_agrees_on_random_small_parts(device: str) -> None:
    rng = np.random.default_rng({"jaw": 1, "fences": 2, "fences-mu": 3}[device])
    for k in range(60):
        part = (random_convex if k % 2 else random_star)(rng, int(rng.integers(3, 9)))
        if device == "jaw":
            system = jaw_system(part)
        else:
            try:
                system = fence_system(part, FenceModel(friction=0.3 if device == "fences-mu"
                                                       else 0.0))
            except NoDesignExists:
                continue
        lengths = _all_lengths(system)
        assert len(set(lengths)) == 1, (part.vertices.tolist(), lengths)


def test_reduced_graph_shortest_path_is_the_plan_length() -> None:
    rng = np.random.default_rng(4)
    for _ in range(15):
        system = fence_system(random_star(rng, 7))
        g = reduced_graph(system)
        assert nx.shortest_path_length(g, SOURCE, SINK) - 1 == graph_plan(system).length
        # Lemma 3.4: at most one edge per (node, target mode, target start)
        for node in g.nodes:
            if node in (SOURCE, SINK):
                continue
            heads = [(v[0], v[1]) for v in g.successors(node) if v != SINK]
            assert len(heads) == len(set(heads))


def _with_angles(system, angles):  # type: ignore[no-untyped-def]
    trs = tuple(dataclasses.replace(t, angles=tuple(angles)) for t in system.transitions)
    return dataclasses.replace(system, transitions=trs)


def test_modular_transitions_are_honoured_by_every_planner() -> None:
    # a jaw that can only turn by a few fixed angles (spec 3.7 generalised)
    rng = np.random.default_rng(9)
    compared = 0
    for _ in range(40):
        system = _with_angles(jaw_system(random_star(rng, 7)), [0.9, -1.3, 2.2])
        lengths = _all_lengths(system)
        assert len(set(lengths)) == 1, lengths
        for f in (shortest_plan, graph_plan, output_sensitive_plan, cheapest_plan):
            try:
                p = f(system)
            except NoDesignExists:
                continue
            assert all(min(abs(a - b) for b in (0.9, -1.3, 2.2)) < 1e-12
                       for a in p.reorientations)
            compared += 1
    assert compared > 0


def test_no_plan_is_reported_by_every_planner() -> None:
    # the identity reorientation never merges two orientations
    system = _with_angles(jaw_system(rectangle()), [1e-3])
    for f in PLANNERS:
        with pytest.raises(NoDesignExists):
            f(system)


def test_run_limit_and_costs() -> None:
    system = fence_system(bracket())
    short = graph_plan(system)
    for k in (1, 2, 3):
        p = cheapest_plan(system, max_same_mode=k)
        modes = [s.mode for s in p.steps]
        runs = max(len(list(g)) for _, g in __import__("itertools").groupby(modes))
        assert runs <= k
        assert p.length >= short.length
        assert np.all(p.run() == p.final_state)
    with pytest.raises(InvalidInput):
        cheapest_plan(system, max_same_mode=0)
    with pytest.raises(InvalidInput, match=">= 0"):
        cheapest_plan(system, lambda s, t, lo, hi: -1.0)


def test_angle_dependent_cost_picks_cells_it_can_afford() -> None:
    # forbid (by a huge cost) reorientations in the upper half of each
    # transition; the cheapest plan keeps every reorientation in the lower half
    system = fence_system(bracket())
    half = {(t.source, t.target): 0.5 * (t.lo + t.hi) for t in system.transitions}

    def cost(s: str, t: str, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        return np.where(hi <= half[(s, t)], 1.0, 1e6)

    p = cheapest_plan(system, cost, recenter=False)
    assert all(st.reorientation <= half[(prev.mode, st.mode)]
               for prev, st in zip(p.steps, p.steps[1:], strict=False))
    assert np.all(p.run() == p.final_state)


def test_symmetric_parts_are_oriented_up_to_symmetry() -> None:
    for part in (square(), rectangle()):
        for system in (jaw_system(part), fence_system(part)):
            assert graph_plan(system).length == shortest_plan(system).length
            assert math.isclose(system.full_circle(), 2 * math.pi)


def test_explicit_transition_order_does_not_matter() -> None:
    system = fence_system(bracket())
    rev = dataclasses.replace(system, transitions=tuple(reversed(system.transitions)))
    assert graph_plan(rev).length == graph_plan(system).length
    assert Transition("left", "left", 0.0, 1.0).angles is None
