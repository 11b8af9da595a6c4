"""Seeded families of awkward part files, for fuzzing the whole pipeline.

Each family returns the JSON object of a part file (``{"vertices": ...}``,
optionally ``"center_of_mass"``), *not* a :class:`~partfeeder.geometry.Part`:
what is fuzzed is reading, cleaning and validating as much as planning.  The
families are the numerically hard cases of planar parts: near-degenerate
input that a careless tolerance turns into a different part, near-symmetric
parts whose push function is periodic up to rounding, and centres of mass in
the meta-stable band (spec 2.2.3).

* ``convex``: random convex polygons (points on a jittered ellipse);
* ``star``: star-shaped, usually non-convex polygons;
* ``lattice``: small integer coordinates (many exact symmetries and collinear
  vertices);
* ``collinear``: a polygon with extra vertices inserted along its edges, off
  the edge by up to ``1e-8`` of its size;
* ``sliver``: triangles and quadrilaterals of aspect ratio up to ``1:10**6``;
* ``split``: a polygon with one vertex split into two points ``1e-12`` to
  ``1e-7`` of its size apart;
* ``offset``: any of the above scaled by ``10**[-6, 6]`` and moved ``10**[0, 8]``
  sizes away from the origin;
* ``regular``: regular polygons, exact or with noise from ``1e-12`` to ``1e-5``
  (near-symmetric);
* ``com_edge``: a given centre of mass close to the boundary or to the
  meta-stable band of an edge (close to the normal through a vertex).

Examples
--------
>>> from partfeeder.geometry.fuzz import FAMILIES, fuzz_part
>>> sorted(FAMILIES)[:3]
['collinear', 'com_edge', 'convex']
>>> d = fuzz_part("regular", 3)
>>> len(d["vertices"]) >= 3
True
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from partfeeder.angles import TWO_PI
from partfeeder.tolerance import DEFAULT_TOLERANCE

__all__ = ["FAMILIES", "fuzz_part", "fuzz_parts"]

Rng = np.random.Generator


def _convex(rng: Rng, n: int | None = None) -> np.ndarray:
    n = n or int(rng.integers(3, 25))
    t = np.sort(rng.uniform(0, TWO_PI, n))
    a, b = 1.0, float(rng.uniform(0.2, 1.0))
    v = np.c_[a * np.cos(t), b * np.sin(t)]
    return _rotate(v, float(rng.uniform(0, TWO_PI)))


def _rotate(v: np.ndarray, a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return v @ np.array([[c, s], [-s, c]])


def _star(rng: Rng) -> np.ndarray:
    n = int(rng.integers(3, 30))
    t = np.sort(rng.uniform(0, TWO_PI, n))
    if np.max(np.diff(np.r_[t, t[0] + TWO_PI])) >= math.pi * 0.95:
        t = np.linspace(0, TWO_PI, n, endpoint=False) + rng.uniform(0, 0.1, n)
    r = rng.uniform(0.3, 1.0, n)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def _lattice(rng: Rng) -> np.ndarray:
    k = int(rng.integers(2, 7))
    if rng.random() < 0.5:  # a lattice rectangle, triangle or L with extra edge points
        shapes = [
            [[0, 0], [k, 0], [k, 1], [0, 1]],
            [[0, 0], [k, 0], [0, k]],
            [[0, 0], [k, 0], [k, 1], [1, 1], [1, k], [0, k]],
            [[0, 0], [2, 0], [2, 2], [0, 2]],
            [[0, 0], [1, 0], [2, 0], [2, 1], [2, 2], [1, 2], [0, 2], [0, 1]],
        ]
        return np.asarray(shapes[int(rng.integers(len(shapes)))], dtype=np.float64)
    pts = rng.integers(0, k + 1, size=(int(rng.integers(3, 12)), 2)).astype(np.float64)
    c = pts.mean(axis=0) + 1e-3
    ang = np.arctan2(pts[:, 1] - c[1], pts[:, 0] - c[0])
    pts = pts[np.argsort(ang)]
    keep = np.r_[True, np.any(np.diff(pts, axis=0) != 0, axis=1)]
    return pts[keep]


def _collinear(rng: Rng) -> np.ndarray:
    v = _convex(rng, int(rng.integers(3, 10)))
    out = []
    noise = 10.0 ** float(rng.uniform(-14, -8))
    for i in range(len(v)):
        a, b = v[i], v[(i + 1) % len(v)]
        out.append(a)
        nrm = np.array([-(b - a)[1], (b - a)[0]])
        nrm /= np.linalg.norm(nrm)
        for t in np.sort(rng.uniform(0, 1, int(rng.integers(1, 6)))):
            out.append(a + t * (b - a) + nrm * noise * float(rng.uniform(-1, 1)))
    return np.asarray(out)


def _sliver(rng: Rng) -> np.ndarray:
    ratio = 10.0 ** float(rng.uniform(1, 6))
    if rng.random() < 0.5:
        v = np.array([[0.0, 0.0], [1.0, 0.0], [float(rng.uniform(0, 1)), 1.0 / ratio]])
    else:
        v = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0 / ratio], [0.0, 1.0 / ratio]])
    return _rotate(v, float(rng.uniform(0, TWO_PI)))


def _split(rng: Rng) -> np.ndarray:
    v = _convex(rng, int(rng.integers(3, 9))) if rng.random() < 0.6 else _lattice(rng)
    k = int(rng.integers(len(v)))
    gap = 10.0 ** float(rng.uniform(-12, -7)) * float(np.max(np.ptp(v, axis=0)))
    a, b, c = v[k - 1], v[k], v[(k + 1) % len(v)]
    p1 = b + (a - b) / np.linalg.norm(a - b) * gap / 2
    p2 = b + (c - b) / np.linalg.norm(c - b) * gap / 2
    if rng.random() < 0.5:  # split sideways, as in a corner split by rounding
        d = np.array([1.0, -1.0]) * gap / (2 * math.sqrt(2))
        p1, p2 = b + d, b - d
    return np.concatenate([v[:k], [p1, p2], v[k + 1 :]])


def _regular(rng: Rng) -> np.ndarray:
    n = int(rng.integers(3, 13))
    t = TWO_PI * np.arange(n) / n + float(rng.uniform(0, TWO_PI))
    v = np.c_[np.cos(t), np.sin(t)]
    u = rng.random()
    if u < 0.2:
        return v
    noise = 10.0 ** float(rng.uniform(-12, -5))
    if u < 0.6:  # one vertex moved
        v[int(rng.integers(n))] += rng.normal(0, noise, 2)
        return v
    return v + rng.normal(0, noise, v.shape)


def _com_edge(rng: Rng) -> dict[str, Any]:
    v = _convex(rng, int(rng.integers(3, 10)))
    n = len(v)
    k = int(rng.integers(n))
    a, b = v[k], v[(k + 1) % n]
    d = b - a
    nrm = np.array([-d[1], d[0]]) / np.linalg.norm(d)  # inward (ccw polygon)
    size = float(np.max(np.ptp(v, axis=0)))
    centroid = v.mean(axis=0)
    if rng.random() < 0.5:
        # near the boundary: on the inward normal of an edge's midpoint
        c = a + 0.5 * d + nrm * size * 10.0 ** float(rng.uniform(-9, -3))
    else:
        # in the meta-stable band: nearly on the normal through vertex a
        depth = float(np.dot(centroid - a, nrm)) * float(rng.uniform(0.2, 0.9))
        along = 10.0 ** float(rng.uniform(-13, -6)) * float(rng.choice([-1.0, 1.0]))
        c = a + nrm * depth + d * along
        if not _inside(v, c):  # an acute corner: the normal leaves the part
            c = a + 0.5 * d + nrm * size * 10.0 ** float(rng.uniform(-8, -3))
    return {"vertices": v.tolist(), "center_of_mass": c.tolist()}


def _inside(v: np.ndarray, c: np.ndarray) -> bool:
    """Whether ``c`` lies inside the convex ccw polygon ``v`` (by a margin)."""
    d = np.roll(v, -1, axis=0) - v
    r = c - v
    cr = d[:, 0] * r[:, 1] - d[:, 1] * r[:, 0]
    size = float(np.max(np.ptp(v, axis=0)))
    return bool(np.all(cr > DEFAULT_TOLERANCE.coplanar * size * np.hypot(*d.T)))


def _offset(rng: Rng) -> dict[str, Any]:
    base = str(rng.choice(["convex", "star", "lattice", "collinear", "split", "regular"]))
    d = FAMILIES[base](rng)
    s = 10.0 ** float(rng.uniform(-6, 6))
    off = np.array([math.cos(x) for x in (0.3, 1.1)]) * s * 10.0 ** float(rng.uniform(0, 8))
    if rng.random() < 0.3:
        off = np.array([1.0, 1.0]) * 10.0 ** int(rng.integers(3, 8)) * s
    out: dict[str, Any] = {"vertices": (np.asarray(d["vertices"]) * s + off).tolist()}
    if "center_of_mass" in d:
        out["center_of_mass"] = (np.asarray(d["center_of_mass"]) * s + off).tolist()
    return out


def _wrap(f: Callable[[Rng], np.ndarray]) -> Callable[[Rng], dict[str, Any]]:
    def g(rng: Rng) -> dict[str, Any]:
        return {"vertices": np.asarray(f(rng), dtype=np.float64).tolist()}

    return g


FAMILIES: dict[str, Callable[[Rng], dict[str, Any]]] = {
    "convex": _wrap(_convex),
    "star": _wrap(_star),
    "lattice": _wrap(_lattice),
    "collinear": _wrap(_collinear),
    "sliver": _wrap(_sliver),
    "split": _wrap(_split),
    "offset": _offset,
    "regular": _wrap(_regular),
    "com_edge": _com_edge,
}


def fuzz_part(family: str, seed: int) -> dict[str, Any]:
    """The part file of ``family`` for ``seed`` (deterministic)."""
    rng = np.random.default_rng([seed, sorted(FAMILIES).index(family)])
    d = FAMILIES[family](rng)
    d["name"] = f"{family}-{seed}"
    return d


def fuzz_parts(n: int, seed: int = 0) -> list[tuple[str, dict[str, Any]]]:
    """``n`` part files cycling through the families, seeds from ``seed``."""
    names = sorted(FAMILIES)
    return [(names[i % len(names)], fuzz_part(names[i % len(names)], seed + i // len(names)))
            for i in range(n)]
