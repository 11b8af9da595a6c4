"""Rotations, quaternions and frames shared by the 3D code: polyhedral parts
(spec ch. 5), the plates' frames and the physics scenes.

Quaternions are ``(w, x, y, z)`` with ``w >= 0`` when written
(docs/formats.md: orientations of polyhedral parts); matrices rotate column
vectors (``R @ v``).  Following R.-P. Berretty, *Geometric design of part
feeders*, PhD thesis, Utrecht University, 2000, §5.1.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["rotation_about", "rot_z", "quaternion_from_matrix", "matrix_from_quaternion",
           "yaw_quaternion", "random_rotation", "plate_frame"]


def rotation_about(axis: ArrayLike, angle: float) -> NDArray[np.float64]:
    """Rotation matrix about a unit ``axis`` by ``angle`` (right-handed)."""
    k = np.asarray(axis, dtype=np.float64)
    k = k / math.sqrt(float(k @ k))
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


def quaternion_from_matrix(R: ArrayLike) -> list[float]:
    """Unit quaternion ``(w, x, y, z)`` of a rotation matrix, with ``w >= 0``
    (docs/formats.md: orientations of polyhedral parts).

    Examples
    --------
    >>> [round(x, 6) for x in quaternion_from_matrix(rotation_about([0, 0, 1], math.pi / 2))]
    [0.707107, 0.0, 0.0, 0.707107]
    """
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(np.asarray(R, dtype=np.float64)).as_quat()
    q = np.array([w, x, y, z])
    if q[0] < 0 or (q[0] == 0 and next(v for v in q if v != 0) < 0):
        q = -q
    return [float(v) + 0.0 for v in q]


def matrix_from_quaternion(q: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrix of a quaternion ``(w, x, y, z)`` (normalised first).

    Raises
    ------
    ValueError
        For a zero or non-finite quaternion.
    """
    from scipy.spatial.transform import Rotation

    w, x, y, z = (float(v) for v in np.asarray(q, dtype=np.float64).reshape(4))
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if not math.isfinite(n) or n == 0.0:
        raise ValueError("a quaternion must be finite and non-zero")
    return np.asarray(Rotation.from_quat([x / n, y / n, z / n, w / n]).as_matrix())


def rot_z(a: float) -> NDArray[np.float64]:
    """Rotation about the z axis by ``a`` (counter-clockwise seen from above).

    Examples
    --------
    >>> bool(np.allclose(rot_z(0.3), rotation_about([0, 0, 1], 0.3)))
    True
    """
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def yaw_quaternion(yaw: float) -> NDArray[np.float64]:
    """The quaternion ``(w, x, y, z)`` of :func:`rot_z` ``(yaw)``."""
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def random_rotation(rng: np.random.Generator) -> NDArray[np.float64]:
    """A rotation matrix uniform on SO(3), drawn from ``rng``."""
    from scipy.spatial.transform import Rotation

    return np.asarray(Rotation.random(random_state=rng).as_matrix())


def plate_frame(slope: float, heading: float) -> NDArray[np.float64]:
    """Plate frame ``F = [x_P y_P z_P]`` (columns, world coordinates).

    Examples
    --------
    >>> F = plate_frame(math.radians(30), 0.0)
    >>> [round(float(x), 6) for x in F[:, 2]]  # upward normal, tilted towards +x (downhill)
    [0.5, 0.0, 0.866025]
    >>> round(float(np.linalg.det(F)), 9)
    1.0
    """
    g = np.array([math.cos(heading), math.sin(heading), 0.0])
    ez = np.array([0.0, 0.0, 1.0])
    z = math.sin(slope) * g + math.cos(slope) * ez
    y = -math.cos(slope) * g + math.sin(slope) * ez
    x = np.cross(y, z)
    return np.stack([x, y, z], axis=1)
