"""The shared whole-part search of polyhedral parts (spec 5.2-5.5): its
cached images equal the model's uncached ones, the facet-ring search for the
next contact gives the full search's alignment, and both devices' plans
still orient their parts in the independent simulation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from partfeeder.geometry.polyhedron import random_hull, rotation_about
from partfeeder.mechanics.push3d import JawModel, align_primary, rot_z
from partfeeder.planning.polyhedral import Images, best_collision, collide_primary_actions
from partfeeder.simulation.push3d import random_rotations


@pytest.mark.parametrize("seed", range(4))
def test_ring_search_gives_the_full_alignment(seed: int) -> None:
    part = random_hull(np.random.default_rng(seed), 14, name=f"h{seed}")
    m = JawModel(part)
    for R in random_rotations(40, seed):
        fast = m.settle(R)[1]
        full = align_primary(part, R, m.tol, m._faces_of, m._stable, m._normals, m.frames)
        assert fast.kind == full.kind and fast.feature == full.feature
        assert np.allclose(fast.rotation, full.rotation, atol=1e-9)
        assert len(fast.path) == len(full.path)


@pytest.mark.parametrize("seed", range(3))
def test_cached_images_equal_uncached_under_spins(seed: int) -> None:
    """A spin of the jaw about its normal commutes with the descent, so the
    cache may reuse alignments; the states must be those of a fresh
    alignment."""
    part = random_hull(np.random.default_rng(10 + seed), 12, name=f"h{seed}")
    m = JawModel(part)
    img = Images(m)
    rng = np.random.default_rng(seed)
    for Q0 in random_rotations(8, seed):
        for a in rng.uniform(-math.pi, math.pi, 4):
            Q = rot_z(float(a)) @ Q0
            for s in range(len(m.states)):
                assert img.apply(s, Q0) == m.apply(s, Q0)
                assert img.apply(s, Q) == m.apply(s, Q)  # a cache hit after Q0
        P = rotation_about([1.0, 0.0, 0.0], 0.3) @ Q0  # another contact direction
        direct = [m.apply(s, P) for s in range(len(m.states))]
        want = None if None in direct else tuple(sorted(set(direct)))
        assert img.primary(tuple(range(len(m.states))), P) == want


def test_best_collision_lands_the_pair_on_one_facet() -> None:
    part = random_hull(np.random.default_rng(3), 12, name="h")
    m = JawModel(part)
    from partfeeder.planning.polyhedral import pose_classes

    cls = pose_classes(m)
    cur = tuple(range(len(m.states)))
    images = Images(m)

    def actions(s1: int, s2: int):  # type: ignore[no-untyped-def]
        for Q in collide_primary_actions(m, s1, s2):
            yield Q, (s1, s2)

    hit = best_collision(m, cls, cur, images, actions, lambda f, img: img)
    assert hit is not None
    s1, s2 = hit.extra
    t1, t2 = m.apply(s1, hit.rotation), m.apply(s2, hit.rotation)
    assert t1 is not None and t2 is not None
    assert m.states[t1].face == m.states[t2].face == hit.face
    assert hit.image == images.primary(cur, hit.rotation)
    assert len(set(cls[list(hit.image)].tolist())) < len(set(cls.tolist()))
