"""Close calls of Mason's rule decided on the input polygon (spec 2.1.2,
2.2.3): cleaning and the meta-stable test agree with the part in the file."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from partfeeder.geometry import Part
from partfeeder.mechanics.push import (
    _scalar_sides,
    edge_classes,
    edge_contact_directions,
    edge_feet,
    push_function,
)
from partfeeder.mechanics.source import close_calls, decide_on_source
from partfeeder.simulation.exact import ExactPart
from partfeeder.simulation.push import PushSimulator, simulate_push
from partfeeder.tolerance import DEFAULT_TOLERANCE as TOL

TWO_PI = 2 * math.pi


def _split_part(n: int, k: int, gap: float, along: float, depth: float,
                seed: int) -> tuple[list[list[float]], list[float]]:
    """A convex ``n``-gon with corner ``k`` split sideways into two points
    ``gap`` of the size apart, and a centre of mass ``along`` of the size off
    the normal through the far end of the edge after the split corner."""
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, TWO_PI, n))
    v = np.c_[np.cos(t), np.sin(t)]
    b = v[k]
    d = rng.normal(size=2)
    d = d / np.linalg.norm(d) * gap / 2
    pts = np.concatenate([v[:k], [b + d, b - d], v[k + 1:]])
    a, c = v[k], v[(k + 1) % n]
    e = (c - a) / np.linalg.norm(c - a)
    nrm = np.array([-e[1], e[0]])
    com = c + nrm * depth - e * along
    return pts.tolist(), com.tolist()


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(n=st.integers(3, 8), k=st.integers(0, 7), seed=st.integers(0, 10**6),
       gap=st.floats(1e-13, 5e-10), along=st.floats(-3e-10, 3e-10),
       depth=st.floats(0.05, 1.0))
def test_pushes_end_where_the_input_polygon_ends(n: int, k: int, seed: int, gap: float,
                                                  along: float, depth: float) -> None:
    """Brute force: the cleaned part's push function, both push simulators
    and the exact input polygon end every push (away from the basin
    boundaries) on the same edge, with the centre of mass in the band where
    cleaning could decide Mason's rule."""
    k = k % n
    verts, com = _split_part(n, k, gap, along, depth, seed)
    poly = shapely.Polygon(verts)
    assume(poly.is_valid and poly.area > 0.05)
    assume(poly.contains(shapely.Point(com)) and poly.exterior.distance(shapely.Point(com)) > 1e-3)
    try:
        part = Part.from_vertices(verts, center_of_mass=com)
    except ValueError:
        assume(False)
    # the small-part scalar path decides the same close calls as the array path
    t, side = edge_feet(part)
    close = close_calls(part, t, TOL)
    arr = decide_on_source(part, side, close, edge_contact_directions(part)) if len(close) \
        else side
    assert _scalar_sides(part, 0.0, TOL).tolist() == arr.tolist()
    f = push_function(part)
    phis = np.linspace(0.0, TWO_PI, 720, endpoint=False)
    dist = np.min(np.abs(np.remainder(phis[:, None] - f.unstable[None, :] + math.pi, TWO_PI)
                         - math.pi), axis=1)
    phis = phis[dist > 1e-6]
    ex = ExactPart.of(verts, com)
    want = []
    for p in phis:
        e = ex.push((Fraction(math.cos(p)), Fraction(math.sin(p))))
        assert e is not None
        want.append(ex.edge_angle(e))
    got = PushSimulator(part)(phis)
    ref = np.array([simulate_push(part, float(p)) for p in phis])
    fn = np.array([f(float(p)) for p in phis])
    for x in (got, ref, fn):
        assert np.all(np.abs(np.remainder(x - np.array(want) + math.pi, TWO_PI) - math.pi)
                      < 1e-8), (n, k, seed, gap, along, depth)


def test_close_calls_are_the_edges_within_the_cleaning_band() -> None:
    """The band is what cleaning may move: a centre of mass 1e-12 of the size
    off a vertex's normal is a close call, one 1e-6 off is not."""
    from partfeeder.mechanics.push import edge_feet

    quad = [[0, 0], [1, 0], [2, 1], [0, 1]]
    for along, close in ((1e-12, True), (-1e-12, True), (1e-6, False), (-1e-6, False)):
        part = Part.from_vertices(quad, center_of_mass=[1 - along, 0.5])
        t, _ = edge_feet(part)
        assert (0 in close_calls(part, t, TOL).tolist()) is close


def test_an_unchanged_part_keeps_its_exact_decision() -> None:
    """Where cleaning changed nothing, the input's decision is the cleaned
    part's: a centre of mass 1e-13 inside the bottom edge keeps it stable,
    1e-13 outside or exactly above its end vertex it rolls on."""
    quad = [[0, 0], [1, 0], [2, 1], [0, 1]]
    for x, cls in ((1 - 1e-13, 0), (1 + 1e-13, 1), (1.0, 1)):
        part = Part.from_vertices(quad, center_of_mass=[x, 0.5])
        assert edge_classes(part).tolist()[0] == cls
        assert ExactPart.of(quad, [x, 0.5])._ints[2][0] == cls
