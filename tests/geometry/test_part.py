"""Validation and cleaning of planar parts at the boundary."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.parts import regular_polygon, square

from partfeeder.errors import InvalidPart
from partfeeder.geometry import Part, convex_hull
from partfeeder.mechanics.push import push_function


@pytest.mark.parametrize(
    ("vertices", "com", "message"),
    [
        ([[0, 0], [1, 0]], None, "has 2 vertices; a polygon needs at least 3"),
        ([], None, "vertices must be a list of"),
        ([[0, 0], [1, 0], [2, 0]], None, "zero area"),
        ([[0, 0], [1, 0], [2, 0], [3, 0]], None, "zero area"),
        ([[1, 1], [1, 1], [1, 1]], None, "zero area"),
        ([[0, 0], [1, 1], [1, 0], [0, 1]], None, "self-intersecting near"),
        ([[0, 0], [2, 0], [2, 2], [1, -1], [0, 2]], None, "self-intersecting"),
        ([[0, 0], [1, float("nan")], [0, 1]], None, "NaN or infinite coordinate"),
        ([[0, 0], [float("inf"), 0], [0, 1]], None, "NaN or infinite coordinate"),
        ([[0, 0], [1, 0], [0, 1]], [5, 5], "is not inside the part"),
        ([[0, 0], [1, 0], [0, 1]], [0.5, 0.0], "is not inside the part"),  # on the boundary
        ([[0, 0], [4, 0], [4, 1], [1, 1], [1, 4], [0, 4]], [3, 3], "is not inside"),
        ([[0, 0], [1, 0], [0, 1]], [float("nan"), 0.2], "NaN or infinite center_of_mass"),
        ([[0, 0], [1, 0], [0, 1]], [1, 2, 3], "center_of_mass must be"),
        ([["a", "b"], [1, 0], [0, 1]], None, "not a list of"),
    ],
)
def test_malformed_parts_name_the_problem(vertices, com, message) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InvalidPart, match=message) as info:
        Part.from_vertices(vertices, center_of_mass=com, name="p")
    assert "\n" not in str(info.value)


def test_duplicate_and_collinear_vertices_are_cleaned() -> None:
    raw = [[0, 0], [0, 0], [1, 0], [2, 0], [2, 0], [2, 1], [2, 2], [1, 2], [0, 2], [0, 1],
           [0, 0]]
    p = Part.from_vertices(raw)
    assert p.n == 4
    assert sorted(map(tuple, p.vertices.tolist())) == [(0, 0), (0, 2), (2, 0), (2, 2)]
    assert p.center_of_mass.tolist() == [1.0, 1.0]
    # nearly collinear within the tolerance, and nearly duplicate
    q = Part.from_vertices([[0, 0], [1, 1e-13], [2, 0], [2, 2], [2, 2 + 1e-13], [0, 2]])
    assert q.n == 4
    assert push_function(q).n_stable == 4


def test_orientation_is_made_counter_clockwise_and_com_is_the_area_centroid() -> None:
    cw = [[0, 0], [0, 3], [1, 3], [1, 1], [4, 1], [4, 0]]  # an L, clockwise
    p = Part.from_vertices(cw)
    assert p.area > 0
    # centroid of the L: (3*0.5*3 + 3*2.5*1... ) by decomposition into two rectangles
    a1, c1 = 3.0, np.array([0.5, 1.5])  # [0,1]x[0,3]
    a2, c2 = 3.0, np.array([2.5, 0.5])  # [1,4]x[0,1]
    assert np.allclose(p.center_of_mass, (a1 * c1 + a2 * c2) / (a1 + a2))
    assert not p.com_given


def test_convex_hull_keeps_fine_polygons_and_drops_collinear_points() -> None:
    n = 20000
    a = 2 * math.pi * np.arange(n) / n
    assert len(convex_hull(np.c_[np.cos(a), np.sin(a)])) == n
    assert convex_hull([[0, 0], [1, 0], [2, 0], [2, 1], [0, 1], [1, 1 + 1e-12]]).shape == (4, 2)
    assert len(regular_polygon(5000).hull) == 5000


def test_transformed_moves_the_centre_of_mass() -> None:
    p = square().transformed(0.3, (5.0, -2.0))
    assert np.allclose(p.center_of_mass, [5.0, -2.0])
    assert np.isclose(p.area, square().area)
